#include "regrasp/mechanics/pose_solve.h"

#include <Eigen/Dense>
#include <cmath>
#include <sstream>

#include "regrasp/base/check.h"
#include "regrasp/contact/contact_finder.h"
#include "regrasp/mechanics/wrench.h"

namespace regrasp::mechanics {

using geometry::ConvexPolygon;
using geometry::Pose2;
using geometry::Vec2;

std::string_view ToString(PoseSolver solver) {
  switch (solver) {
    case PoseSolver::kNewton:
      return "newton";
    case PoseSolver::kIpopt:
      return "ipopt";
  }
  return "?";
}

std::string_view ToString(PoseStatus status) {
  switch (status) {
    case PoseStatus::kSolved:
      return "solved";
    case PoseStatus::kIllConditioned:
      return "ill_conditioned";
    case PoseStatus::kNoConvergence:
      return "no_convergence";
    case PoseStatus::kLostContact:
      return "lost_contact";
    case PoseStatus::kFailed:
      return "failed";
  }
  return "?";
}

ContactGap EvaluateGap(const contact::Contact& f, const ConvexPolygon& object, const Pose2& X_WO,
                       const ConvexPolygon& hand_polygon, const Pose2& X_WH) {
  ContactGap g;
  if (f.kind == contact::ContactKind::kVertexEdge) {
    const Vec2 v = X_WO * object.vertex(f.object_feature);
    const Vec2 a = X_WH * hand_polygon.vertex(f.hand_feature);
    const Vec2 b = X_WH * hand_polygon.vertex(f.hand_feature + 1);
    g.p_WC = v;
    g.n_C_W = X_WH.RotateVector(hand_polygon.OutwardNormal(f.hand_feature));
    g.gap = geometry::SignedDistanceToLine(v, a, b);
  } else {
    const Vec2 h = X_WH * hand_polygon.vertex(f.hand_feature);
    const Vec2 a = X_WO * object.vertex(f.object_feature);
    const Vec2 b = X_WO * object.vertex(f.object_feature + 1);
    g.p_WC = h;
    g.n_C_W = -X_WO.RotateVector(object.OutwardNormal(f.object_feature));
    g.gap = geometry::SignedDistanceToLine(h, a, b);
  }
  return g;
}

namespace {

// Gaps of the maintained contacts at the given poses, with their point and normal refreshed.
Eigen::VectorXd Gaps(const PoseProblem& p, const std::vector<Pose2>& X_WH, const Pose2& X_WO,
                     std::vector<contact::Contact>* refreshed) {
  const std::size_t m = p.maintained.size();
  Eigen::VectorXd gaps(static_cast<Eigen::Index>(m));
  refreshed->resize(m);
  for (std::size_t i = 0; i < m; ++i) {
    contact::Contact c = p.maintained[i];
    const ContactGap g =
        EvaluateGap(c, *p.object, X_WO, p.hand->polygon(c.hand_polygon), X_WH[c.hand_polygon]);
    c.p_WC = g.p_WC;
    c.n_C_W = g.n_C_W;
    c.gap = g.gap;
    (*refreshed)[i] = c;
    gaps(static_cast<Eigen::Index>(i)) = g.gap;
  }
  return gaps;
}

// Newton's answer may penetrate by this much (relative to the object's size) before SolvePose
// hands the problem to Ipopt.
constexpr double kPenetrationTol = 1e-9;

// Singular values below this fraction of the largest are neutral directions (no correction).
constexpr double kNeutralRatio = 1e-9;

// One Newton iterate: the object pose (x, y, theta) and its contacts' gaps.
struct Iterate {
  Vec2 xy;
  double theta = 0.0;
  Eigen::VectorXd gaps;
  std::vector<contact::Contact> contacts;
};

// The least-squares Newton step of smallest norm that closes at.gaps: d gap / d (x, y, theta)
// = W^T (one row per contact), theta scaled by `scale` so the system is unit-free. Directions
// whose singular value is below kNeutralRatio of the largest are neutral and stay put; with three
// or more maintained contacts they make the system `degenerate`. `worst_ratio` keeps the
// smallest singular value ratio seen.
Eigen::Vector3d SmallestNormStep(const Iterate& at, double scale, bool three_or_more,
                                 bool& degenerate, double& worst_ratio) {
  Eigen::MatrixXd J = WrenchMatrix(at.contacts, at.xy).transpose();
  J.col(2) /= scale;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd sv = svd.singularValues();
  Eigen::Vector3d step = Eigen::Vector3d::Zero();
  const Eigen::VectorXd rhs = svd.matrixU().transpose() * (-at.gaps);
  for (Eigen::Index k = 0; k < sv.size(); ++k) {
    const double ratio = sv(0) > 0.0 ? sv(k) / sv(0) : 0.0;
    worst_ratio = std::min(worst_ratio, ratio);
    if (ratio < kNeutralRatio) {
      degenerate = degenerate || three_or_more;
      continue;
    }
    step += svd.matrixV().col(k) * (rhs(k) / sv(k));
  }
  return step;
}

// Backtracking on the residual (halving the step up to 30 times) keeps Newton from jumping to
// another root: moves `at` to the first trial with a smaller residual; false when none has.
bool Backtrack(const PoseProblem& p, const std::vector<Pose2>& X_WH, double scale,
               const Eigen::Vector3d& step, Iterate& at) {
  double alpha = 1.0;
  for (int k = 0; k < 30; ++k, alpha *= 0.5) {
    const Vec2 xy_try = at.xy + alpha * Vec2{step[0], step[1]};
    const double theta_try = at.theta + alpha * step[2] / scale;
    std::vector<contact::Contact> tried;
    const Eigen::VectorXd g_try = Gaps(p, X_WH, Pose2(xy_try, theta_try), &tried);
    if (g_try.cwiseAbs().maxCoeff() < at.gaps.cwiseAbs().maxCoeff()) {
      at = {xy_try, theta_try, g_try, std::move(tried)};
      return true;
    }
  }
  return false;
}

}  // namespace

PoseResult SolvePoseNewton(const PoseProblem& p) {
  REGRASP_DEMAND(p.hand != nullptr && p.object != nullptr);
  PoseResult r;
  r.solver = PoseSolver::kNewton;
  if (p.maintained.empty()) {
    r.status = PoseStatus::kFailed;
    r.message = "no maintained contacts to solve for";
    r.X_WO = p.X_WO_guess;
    return r;
  }
  const std::vector<Pose2> X_WH = p.hand->PolygonPoses(p.joints_rad);
  const double scale = std::max(1.0, p.object->BoundingRadius());
  Iterate at{p.X_WO_guess.translation(), p.X_WO_guess.angle_rad(), {}, {}};
  at.gaps = Gaps(p, X_WH, Pose2(at.xy, at.theta), &at.contacts);
  bool degenerate = false;
  double worst_ratio = 1.0;
  for (int it = 0; it <= p.max_iterations; ++it) {
    degenerate = false;  // judged on the last iteration's Jacobian
    r.iterations = it;
    r.residual = at.gaps.cwiseAbs().maxCoeff();
    if (r.residual <= p.residual_tol) {
      r.status = PoseStatus::kSolved;
      r.X_WO = Pose2(at.xy, at.theta);
      return r;
    }
    if (it == p.max_iterations) break;
    const Eigen::Vector3d step =
        SmallestNormStep(at, scale, p.maintained.size() >= 3, degenerate, worst_ratio);
    if (!Backtrack(p, X_WH, scale, step, at)) break;  // the maintained gaps cannot all close
  }
  r.residual = at.gaps.cwiseAbs().maxCoeff();
  r.X_WO = Pose2(at.xy, at.theta);
  std::ostringstream out;
  if (degenerate) {
    r.status = PoseStatus::kIllConditioned;
    out << "the maintained contacts' wrench matrix is near-singular (sigma ratio " << worst_ratio
        << "); residual " << r.residual;
  } else {
    r.status = PoseStatus::kNoConvergence;
    out << "newton stopped after " << r.iterations << " iterations with residual " << r.residual
        << " (the maintained contacts cannot all be kept)";
  }
  r.message = out.str();
  return r;
}

namespace {

// Newton on the maintained set less one contact, for each contact in turn: the poses where the
// dropped contact separates (gap >= -tolerance) and nothing penetrates. Of those, the one
// nearest the guess (the first-order motion the caller predicted; |dx, dy| + R |dtheta|): the
// motion continues on its branch. kNoConvergence when none qualifies.
PoseResult SolveOnSubset(const PoseProblem& p) {
  const std::vector<Pose2> X_WH = p.hand->PolygonPoses(p.joints_rad);
  const double tol = kPenetrationTol * std::max(1.0, p.object->BoundingRadius());
  PoseResult best;
  best.status = PoseStatus::kNoConvergence;
  double best_off = 0.0;
  for (std::size_t drop = 0; drop < p.maintained.size(); ++drop) {
    PoseProblem sub = p;
    sub.maintained.erase(sub.maintained.begin() + static_cast<std::ptrdiff_t>(drop));
    PoseResult r = SolvePoseNewton(sub);
    if (r.status != PoseStatus::kSolved) continue;
    const contact::Contact& d = p.maintained[drop];
    if (EvaluateGap(d, *p.object, r.X_WO, p.hand->polygon(d.hand_polygon), X_WH[d.hand_polygon])
            .gap < -tol)
      continue;
    if (contact::MaxPenetration(*p.object, r.X_WO, p.hand->polygons(), X_WH) > tol) continue;
    const double off =
        geometry::Distance(r.X_WO.translation(), p.X_WO_guess.translation()) +
        std::max(1.0, p.object->BoundingRadius()) *
            std::abs(geometry::WrapAngle(r.X_WO.angle_rad() - p.X_WO_guess.angle_rad()));
    if (best.status != PoseStatus::kSolved || off < best_off) {
      best = r;
      best_off = off;
    }
  }
  if (best.status != PoseStatus::kSolved)
    best.message = "no subset of the maintained contacts less one can be kept";
  return best;
}

}  // namespace

PoseResult SolvePose(const PoseProblem& p) {
  std::string newton_reason;
  {
    PoseResult r = SolvePoseNewton(p);
    if (r.status != PoseStatus::kSolved && p.maintained.size() >= 4) {
      // Four or more contacts that cannot all be kept (a finger flat on an object edge moved off
      // the one-dimensional family that keeps it flat): one of them separates.
      PoseResult sub = SolveOnSubset(p);
      if (sub.status == PoseStatus::kSolved) return sub;
    }
    if (r.status == PoseStatus::kSolved) {
      // Newton keeps only the maintained contacts; anything else it pushes into hands it over.
      const std::vector<Pose2> X_WH = p.hand->PolygonPoses(p.joints_rad);
      const double penetration =
          contact::MaxPenetration(*p.object, r.X_WO, p.hand->polygons(), X_WH);
      if (penetration <= kPenetrationTol * std::max(1.0, p.object->BoundingRadius())) return r;
      std::ostringstream out;
      out << "newton's pose penetrates a feature it does not keep by " << penetration;
      newton_reason = "newton: " + out.str();
      if (!p.fallback_on_penetration) {
        r.status = PoseStatus::kFailed;
        r.message = newton_reason;
        return r;
      }
    } else {
      newton_reason = "newton: " + r.message;
    }
    if (!p.allow_ipopt) {
      r.status = r.status == PoseStatus::kSolved ? PoseStatus::kFailed : r.status;
      r.message = newton_reason;
      return r;
    }
  }
  PoseResult r = SolvePoseIpopt(p);
  if (r.status != PoseStatus::kSolved) r.message = newton_reason + "; ipopt: " + r.message;
  return r;
}

}  // namespace regrasp::mechanics
