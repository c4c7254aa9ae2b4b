#include "regrasp/mechanics/pose_solve.h"

#include <Eigen/Dense>
#include <cmath>
#include <sstream>

#include "regrasp/geometry/check.h"
#include "regrasp/mechanics/wrench.h"

namespace regrasp::mechanics {

using geometry::ConvexPolygon;
using geometry::Pose2;
using geometry::Vec2;

std::string_view ToString(PoseSolver solver) {
  switch (solver) {
    case PoseSolver::kNewton: return "newton";
    case PoseSolver::kIpopt: return "ipopt";
  }
  return "?";
}

std::string_view ToString(PoseStatus status) {
  switch (status) {
    case PoseStatus::kSolved: return "solved";
    case PoseStatus::kIllConditioned: return "ill_conditioned";
    case PoseStatus::kNoConvergence: return "no_convergence";
    case PoseStatus::kLostContact: return "lost_contact";
    case PoseStatus::kFailed: return "failed";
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

// Contacts with point and normal refreshed at the given poses; returns the gaps.
Eigen::Vector3d Gaps(const PoseProblem& p, const std::vector<Pose2>& X_WH, const Pose2& X_WO,
                     std::vector<contact::Contact>* refreshed) {
  Eigen::Vector3d gaps;
  for (int i = 0; i < 3; ++i) {
    contact::Contact c = p.maintained[i];
    const ContactGap g = EvaluateGap(c, *p.object, X_WO, p.hand->polygon(c.hand_polygon), X_WH[c.hand_polygon]);
    c.p_WC = g.p_WC;
    c.n_C_W = g.n_C_W;
    c.gap = g.gap;
    (*refreshed)[i] = c;
    gaps[i] = g.gap;
  }
  return gaps;
}

}  // namespace

PoseResult SolvePoseNewton(const PoseProblem& p) {
  REGRASP_DEMAND(p.hand != nullptr && p.object != nullptr);
  PoseResult r;
  r.solver = PoseSolver::kNewton;
  if (p.maintained.size() != 3) {
    r.status = PoseStatus::kFailed;
    r.message = "newton needs exactly 3 maintained contacts, got " + std::to_string(p.maintained.size());
    return r;
  }
  const std::vector<Pose2> X_WH = p.hand->PolygonPoses(p.joints_rad);
  const double scale = std::max(1.0, p.object->BoundingRadius());
  Vec2 xy = p.X_WO_guess.translation();
  double theta = p.X_WO_guess.angle_rad();
  std::vector<contact::Contact> contacts(3);
  Eigen::Vector3d gaps = Gaps(p, X_WH, Pose2(xy, theta), &contacts);
  for (int it = 0; it <= p.max_iterations; ++it) {
    r.iterations = it;
    r.residual = gaps.cwiseAbs().maxCoeff();
    if (r.residual <= p.residual_tol) {
      r.status = PoseStatus::kSolved;
      r.X_WO = Pose2(xy, theta);
      return r;
    }
    if (it == p.max_iterations) break;
    // d gap / d (x, y, theta) = W^T; scale theta so the system is unit-free.
    Eigen::Matrix3d J = WrenchMatrix(contacts, xy).transpose();
    J.col(2) /= scale;
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(J, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const double ratio = svd.singularValues()(2) / svd.singularValues()(0);
    if (!(ratio > 1e-10)) {
      std::ostringstream out;
      out << "wrench matrix of the maintained contacts is near-singular (sigma ratio " << ratio << ")";
      r.status = PoseStatus::kIllConditioned;
      r.message = out.str();
      r.X_WO = Pose2(xy, theta);
      return r;
    }
    const Eigen::Vector3d step = svd.solve(-gaps);
    // Backtracking on the residual keeps Newton from jumping to another root.
    double alpha = 1.0;
    for (int k = 0; k < 30; ++k) {
      const Vec2 xy_try = xy + alpha * Vec2{step[0], step[1]};
      const double theta_try = theta + alpha * step[2] / scale;
      std::vector<contact::Contact> tried(3);
      const Eigen::Vector3d g_try = Gaps(p, X_WH, Pose2(xy_try, theta_try), &tried);
      if (g_try.cwiseAbs().maxCoeff() < gaps.cwiseAbs().maxCoeff() || k == 29) {
        xy = xy_try;
        theta = theta_try;
        gaps = g_try;
        contacts = tried;
        break;
      }
      alpha *= 0.5;
    }
  }
  r.status = PoseStatus::kNoConvergence;
  std::ostringstream out;
  out << "newton did not converge in " << p.max_iterations << " iterations (residual " << r.residual << ")";
  r.message = out.str();
  r.X_WO = Pose2(xy, theta);
  return r;
}

PoseResult SolvePose(const PoseProblem& p) {
  std::string newton_reason;
  if (p.maintained.size() == 3) {
    PoseResult r = SolvePoseNewton(p);
    if (r.status == PoseStatus::kSolved) return r;
    newton_reason = "newton: " + r.message;
  } else {
    newton_reason = "newton skipped: " + std::to_string(p.maintained.size()) + " maintained contacts";
  }
  PoseResult r = SolvePoseIpopt(p);
  if (r.status != PoseStatus::kSolved)
    r.message = newton_reason + "; ipopt: " + r.message;
  return r;
}

}  // namespace regrasp::mechanics
