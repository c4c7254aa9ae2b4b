#include "regrasp/mechanics/object_motion.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "regrasp/geometry/check.h"
#include "regrasp/mechanics/wrench.h"

namespace regrasp::mechanics {

std::string_view ToString(MotionStatus status) {
  switch (status) {
    case MotionStatus::kStable: return "stable";
    case MotionStatus::kLosesStability: return "loses_stability";
    case MotionStatus::kInadmissible: return "inadmissible";
    case MotionStatus::kFailed: return "failed";
  }
  return "?";
}

namespace {

// The laziest optimal motion: minimise |nu|_1 (theta weighted) s.t. W^T nu >= v and
// -g^T nu <= best + slack. Standard form with nu = p - m, slacks s (n) and t (1).
std::optional<Eigen::Vector3d> LaziestMotion(const Eigen::Matrix3Xd& W, const Eigen::Vector3d& g,
                                             const Eigen::VectorXd& v, double best, double length_scale,
                                             LpBackend backend) {
  const Eigen::Index n = W.cols();
  LinearProgram lp;
  lp.A_eq = Eigen::MatrixXd::Zero(n + 1, 6 + n + 1);
  lp.A_eq.block(0, 0, n, 3) = W.transpose();
  lp.A_eq.block(0, 3, n, 3) = -W.transpose();
  lp.A_eq.block(0, 6, n, n) = -Eigen::MatrixXd::Identity(n, n);
  lp.A_eq.block(n, 0, 1, 3) = -g.transpose();
  lp.A_eq.block(n, 3, 1, 3) = g.transpose();
  lp.A_eq(n, 6 + n) = 1.0;
  lp.b_eq.resize(n + 1);
  lp.b_eq.head(n) = v;
  lp.b_eq(n) = best + 1e-12 * (1.0 + std::abs(best));
  lp.cost = Eigen::VectorXd::Zero(6 + n + 1);
  lp.cost.head(6) << 1, 1, length_scale, 1, 1, length_scale;
  const LpResult r = SolveLp(lp, backend);
  if (r.status != LpStatus::kOptimal) return std::nullopt;
  return Eigen::Vector3d(r.x.head(3) - r.x.segment(3, 3));
}

}  // namespace

ObjectMotion SolveObjectMotion(const Eigen::Matrix3Xd& W, const geometry::Vec2& g_ext_W,
                               const Eigen::VectorXd& normal_velocity, LpBackend backend, double length_scale) {
  REGRASP_DEMAND(W.cols() == normal_velocity.size());
  REGRASP_DEMAND(length_scale > 0.0);
  ObjectMotion motion;
  if (W.cols() == 0) {  // nothing touches the object: it falls
    motion.status = MotionStatus::kLosesStability;
    motion.lp.status = LpStatus::kInfeasible;
    motion.lp.backend = backend;
    return motion;
  }
  LinearProgram lp;
  lp.cost = -normal_velocity;  // maximise sum (J_n qdot)_i c_i
  lp.A_eq = W;
  lp.b_eq = -ExternalWrench(g_ext_W);
  motion.lp = SolveLp(lp, backend);
  switch (motion.lp.status) {
    case LpStatus::kOptimal: {
      motion.c = motion.lp.x;
      // Strong duality: the least potential-energy rate -g^T nu equals the primal optimum.
      const double best = -motion.lp.objective;
      const auto nu = LaziestMotion(W, ExternalWrench(g_ext_W), normal_velocity, best, length_scale, backend);
      if (!nu) {
        motion.status = MotionStatus::kFailed;
        motion.lp.message = "no object motion attains the optimal rate (second LP failed)";
        break;
      }
      motion.status = MotionStatus::kStable;
      motion.nu = *nu;
      // Tight under nu, or carrying force (complementary slackness: c_i > 0 forces tightness).
      const Eigen::VectorXd slack = W.transpose() * motion.nu - normal_velocity;
      const double tol = 1e-8 * (1.0 + normal_velocity.cwiseAbs().maxCoeff() + motion.nu.norm());
      const double force_tol = 1e-9 * (1.0 + motion.c.cwiseAbs().maxCoeff());
      for (int i = 0; i < W.cols(); ++i)
        (slack(i) <= tol || motion.c(i) > force_tol ? motion.maintained : motion.broken).push_back(i);
      break;
    }
    case LpStatus::kInfeasible: motion.status = MotionStatus::kLosesStability; break;
    case LpStatus::kUnbounded: motion.status = MotionStatus::kInadmissible; break;
    case LpStatus::kFailed: motion.status = MotionStatus::kFailed; break;
  }
  return motion;
}

}  // namespace regrasp::mechanics
