#include "regrasp/mechanics/object_motion.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include "regrasp/base/check.h"
#include "regrasp/mechanics/wrench.h"

namespace regrasp::mechanics {

std::string_view ToString(MotionStatus status) {
  switch (status) {
    case MotionStatus::kStable:
      return "stable";
    case MotionStatus::kLosesStability:
      return "loses_stability";
    case MotionStatus::kInadmissible:
      return "inadmissible";
    case MotionStatus::kFailed:
      return "failed";
  }
  return "?";
}

namespace {

// The laziest motion may give up this much (times 1 + |best|) of the optimal gravity work for a
// smaller motion. It sits a decade above the active-set solve's feasibility tolerance (1e-10
// times the data's scale, below) so that the projection is feasible whenever the LP's optimum
// is, however the problem is described (a tighter 1e-12 failed on a mirrored dodecagon's grasp).
constexpr double kLazyAllowance = 1e-9;

// The laziest optimal motion: the nu of least weighted norm |D nu|, D = diag(1, 1, L), among
// those with W^T nu >= v and -g^T nu <= best (+ a round-off allowance). With u = D nu this is
// the projection of the origin onto a polyhedron in R^3: its KKT point u = sum_S lambda_i a_i,
// lambda >= 0, over an active set S of at most three independent constraints, found here by
// enumerating the active sets (exact up to the 3x3 solves, and fast for the handful of
// contacts a grasp has).
std::optional<Eigen::Vector3d> LaziestMotion(const Eigen::Matrix3Xd& W, const Eigen::Vector3d& g,
                                             const Eigen::VectorXd& v, double best,
                                             double length_scale) {
  const int n = static_cast<int>(W.cols());
  const int m = n + 1;
  // Constraints a_i^T u >= b_i in the scaled variable u = D nu (rows of W^T, theta divided by L).
  Eigen::Matrix3Xd A(3, m);
  Eigen::VectorXd b(m);
  A.leftCols(n) = W;
  b.head(n) = v;
  A.col(n) = g;  // g^T nu >= -(best + allowance)
  b(n) = -(best + kLazyAllowance * (1.0 + std::abs(best)));
  A.row(2) /= length_scale;
  const double scale = 1.0 + b.cwiseAbs().maxCoeff();
  const double tol = 1e-10 * scale;
  auto feasible = [&](const Eigen::Vector3d& u) {
    return ((A.transpose() * u - b).array() >= -tol).all();
  };
  if (feasible(Eigen::Vector3d::Zero())) return Eigen::Vector3d::Zero();
  std::vector<int> S;
  std::optional<Eigen::Vector3d> found;
  // Active sets by size, in index order: the first KKT point found is the (unique) optimum.
  auto try_set = [&]() {
    // At most three columns: fixed-capacity matrices, no heap allocation per active set.
    using Cols = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, 3>;
    using Square = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 3, 3>;
    using Vec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3, 1>;
    const int k = static_cast<int>(S.size());
    Cols As(3, k);
    Vec bs(k);
    for (int j = 0; j < k; ++j) {
      As.col(j) = A.col(S[j]);
      bs(j) = b(S[j]);
    }
    const Square G = As.transpose() * As;
    const Eigen::FullPivLU<Square> lu(G);
    if (lu.rank() < k) return;
    const Vec lambda = lu.solve(bs);
    if ((lambda.array() < -1e-12 * (1.0 + lambda.cwiseAbs().maxCoeff())).any()) return;
    const Eigen::Vector3d u = As * lambda;
    if (feasible(u)) found = u;
  };
  for (int i = 0; i < m && !found; ++i) {
    S = {i};
    try_set();
  }
  for (int i = 0; i < m && !found; ++i)
    for (int j = i + 1; j < m && !found; ++j) {
      S = {i, j};
      try_set();
    }
  for (int i = 0; i < m && !found; ++i)
    for (int j = i + 1; j < m && !found; ++j)
      for (int k = j + 1; k < m && !found; ++k) {
        S = {i, j, k};
        try_set();
      }
  if (!found) return std::nullopt;
  Eigen::Vector3d nu = *found;
  nu(2) /= length_scale;
  return nu;
}

}  // namespace

ObjectMotion SolveObjectMotion(const Eigen::Matrix3Xd& W, const geometry::Vec2& g_ext_W,
                               const Eigen::VectorXd& normal_velocity, LpBackend backend,
                               double length_scale) {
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
      const auto nu =
          LaziestMotion(W, ExternalWrench(g_ext_W), normal_velocity, best, length_scale);
      if (!nu) {
        motion.status = MotionStatus::kFailed;
        motion.lp.message =
            "no object motion attains the optimal rate (least-motion projection failed)";
        break;
      }
      motion.status = MotionStatus::kStable;
      motion.nu = *nu;
      // Tight under nu, or carrying force (complementary slackness: c_i > 0 forces tightness).
      const Eigen::VectorXd slack = W.transpose() * motion.nu - normal_velocity;
      const double tol = 1e-8 * (1.0 + normal_velocity.cwiseAbs().maxCoeff() + motion.nu.norm());
      const double force_tol = 1e-9 * (1.0 + motion.c.cwiseAbs().maxCoeff());
      for (int i = 0; i < W.cols(); ++i)
        (slack(i) <= tol || motion.c(i) > force_tol ? motion.maintained : motion.broken)
            .push_back(i);
      break;
    }
    case LpStatus::kInfeasible:
      motion.status = MotionStatus::kLosesStability;
      break;
    case LpStatus::kUnbounded:
      motion.status = MotionStatus::kInadmissible;
      break;
    case LpStatus::kFailed:
      motion.status = MotionStatus::kFailed;
      break;
  }
  return motion;
}

}  // namespace regrasp::mechanics
