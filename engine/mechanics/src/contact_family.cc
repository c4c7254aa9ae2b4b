#include "regrasp/mechanics/contact_family.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "regrasp/base/check.h"
#include "regrasp/mechanics/pose_solve.h"
#include "regrasp/mechanics/wrench.h"

namespace regrasp::mechanics {

namespace {

constexpr double kDifferenceStep = 1e-7;
constexpr int kMaxNewton = 30;

}  // namespace

ContactFamily::ContactFamily(const geometry::Hand& hand, const geometry::ConvexPolygon& object,
                             FamilyDef def)
    : hand_(&hand),
      object_(&object),
      def_(std::move(def)),
      scale_(std::max(1.0, object.BoundingRadius())) {
  for (const Pin& p : def_.pins) {
    if (p.kind == PinKind::kJoint) REGRASP_DEMAND(p.index >= 0 && p.index < hand.num_joints());
    if (p.kind == PinKind::kVertexPalmX) REGRASP_DEMAND(p.index >= 0 && p.index < object.size());
  }
}

Eigen::VectorXd ContactFamily::ToZ(const HandObjectState& s) const {
  Eigen::VectorXd z(size());
  z(0) = s.X_WO.translation().x / scale_;
  z(1) = s.X_WO.translation().y / scale_;
  z(2) = s.X_WO.angle_rad();
  for (int k = 0; k < hand_->num_joints(); ++k) z(3 + k) = s.joints_rad[k];
  return z;
}

HandObjectState ContactFamily::FromZ(const Eigen::VectorXd& z) const {
  HandObjectState s;
  s.X_WO = geometry::Pose2({z(0) * scale_, z(1) * scale_}, z(2));
  s.joints_rad.resize(static_cast<std::size_t>(hand_->num_joints()));
  for (int k = 0; k < hand_->num_joints(); ++k) s.joints_rad[k] = z(3 + k);
  return s;
}

double ContactFamily::Gap(const Eigen::VectorXd& z, const contact::Contact& c) const {
  const HandObjectState s = FromZ(z);
  const std::vector<geometry::Pose2> X_WH = hand_->PolygonPoses(s.joints_rad);
  return EvaluateGap(c, *object_, s.X_WO, hand_->polygon(c.hand_polygon), X_WH[c.hand_polygon]).gap;
}

Eigen::VectorXd ContactFamily::Residual(const Eigen::VectorXd& z) const {
  const HandObjectState s = FromZ(z);
  const std::vector<geometry::Pose2> X_WH = hand_->PolygonPoses(s.joints_rad);
  Eigen::VectorXd r(static_cast<Eigen::Index>(def_.kept.size() + def_.pins.size()));
  Eigen::Index i = 0;
  for (const contact::Contact& c : def_.kept)
    r(i++) =
        EvaluateGap(c, *object_, s.X_WO, hand_->polygon(c.hand_polygon), X_WH[c.hand_polygon]).gap /
        scale_;
  const geometry::Pose2 X_PW = hand_->def().palm.X_WP.Inverse();
  for (const Pin& p : def_.pins) {
    switch (p.kind) {
      case PinKind::kJoint:
        r(i++) = z(3 + p.index) - p.value;
        break;
      case PinKind::kObjectAngle:
        r(i++) = geometry::WrapAngle(z(2) - p.value);
        break;
      case PinKind::kVertexPalmX:
        r(i++) = ((X_PW * (s.X_WO * object_->vertex(p.index))).x - p.value) / scale_;
        break;
    }
  }
  return r;
}

Eigen::MatrixXd ContactFamily::Jacobian(const Eigen::VectorXd& z) const {
  // Analytic: a kept contact's gap has gradient W_i^T in the object pose (wrench.h) and -J_n in
  // the joints (the hand's material point at the contact approaching along the normal closes the
  // gap); the pins are linear but for the palm-x of a vertex.
  const HandObjectState s = FromZ(z);
  const std::vector<geometry::Pose2> X_WH = hand_->PolygonPoses(s.joints_rad);
  std::vector<contact::Contact> at = def_.kept;
  for (contact::Contact& c : at) {
    const ContactGap g =
        EvaluateGap(c, *object_, s.X_WO, hand_->polygon(c.hand_polygon), X_WH[c.hand_polygon]);
    c.p_WC = g.p_WC;
    c.n_C_W = g.n_C_W;
    c.gap = g.gap;
  }
  const Eigen::Index m = static_cast<Eigen::Index>(def_.kept.size() + def_.pins.size());
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(m, size());
  if (!at.empty()) {
    const Eigen::Matrix3Xd W = WrenchMatrix(at, s.X_WO.translation());
    const Eigen::MatrixXd Jn = NormalJacobian(*hand_, s.joints_rad, at);
    for (Eigen::Index i = 0; i < static_cast<Eigen::Index>(at.size()); ++i) {
      J(i, 0) = W(0, i);
      J(i, 1) = W(1, i);
      J(i, 2) = W(2, i) / scale_;
      for (int k = 0; k < hand_->num_joints(); ++k) J(i, 3 + k) = -Jn(i, k) / scale_;
    }
  }
  const geometry::Pose2 X_PW = hand_->def().palm.X_WP.Inverse();
  Eigen::Index i = static_cast<Eigen::Index>(at.size());
  for (const Pin& p : def_.pins) {
    switch (p.kind) {
      case PinKind::kJoint:
        J(i, 3 + p.index) = 1.0;
        break;
      case PinKind::kObjectAngle:
        J(i, 2) = 1.0;
        break;
      case PinKind::kVertexPalmX: {
        // palm x = ((X_PW * (t + R(theta) v)).x: d/dt = first row of R_PW, d/dtheta = that row
        // applied to perp(R v).
        const geometry::Vec2 rv = s.X_WO.RotateVector(object_->vertex(p.index));
        const geometry::Vec2 dx_dt = {X_PW.RotateVector({1.0, 0.0}).x,
                                      X_PW.RotateVector({0.0, 1.0}).x};
        J(i, 0) = dx_dt.x;
        J(i, 1) = dx_dt.y;
        J(i, 2) = (dx_dt.x * -rv.y + dx_dt.y * rv.x) / scale_;
        break;
      }
    }
    ++i;
  }
  return J;
}

Eigen::MatrixXd ContactFamily::NumericJacobian(const Eigen::VectorXd& z) const {
  const Eigen::Index m = static_cast<Eigen::Index>(def_.kept.size() + def_.pins.size());
  Eigen::MatrixXd J(m, size());
  for (int k = 0; k < size(); ++k) {
    Eigen::VectorXd up = z, down = z;
    up(k) += kDifferenceStep;
    down(k) -= kDifferenceStep;
    J.col(k) = (Residual(up) - Residual(down)) / (2.0 * kDifferenceStep);
  }
  return J;
}

int ContactFamily::Dimension(const Eigen::VectorXd& z) const {
  const Eigen::MatrixXd J = Jacobian(z);
  if (J.rows() == 0) return size();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J);
  const Eigen::VectorXd sv = svd.singularValues();
  int rank = 0;
  for (Eigen::Index k = 0; k < sv.size(); ++k)
    if (sv(k) > kFamilyRankRatio * sv(0)) ++rank;
  return size() - rank;
}

std::optional<Eigen::VectorXd> ContactFamily::Tangent(const Eigen::VectorXd& z,
                                                      const Eigen::VectorXd* previous,
                                                      double sign) const {
  const Eigen::MatrixXd J = Jacobian(z);
  if (J.rows() < size() - 1) return std::nullopt;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeFullV);
  const Eigen::VectorXd sv = svd.singularValues();
  // Rank must be exactly size() - 1: the (size()-1)-th singular value clear of zero, any further
  // one (more rows than that) zero.
  const Eigen::Index r = size() - 1;
  if (sv.size() < r || !(sv(r - 1) > kFamilyRankRatio * sv(0))) return std::nullopt;
  if (sv.size() > r && sv(r) > kFamilyRankRatio * sv(0)) return std::nullopt;
  Eigen::VectorXd t = svd.matrixV().col(size() - 1);
  t.normalize();
  if (previous != nullptr) {
    if (t.dot(*previous) < 0.0) t = -t;
    return t;
  }
  // Canonical orientation: theta, then x, then the joints; components below 1e-3 are skipped so
  // the label never hangs on a round-off sign.
  const int order_first[] = {2, 0};
  int pick = -1;
  for (int k : order_first)
    if (pick < 0 && std::abs(t(k)) >= 1e-3) pick = k;
  for (int k = 3; pick < 0 && k < size(); ++k)
    if (std::abs(t(k)) >= 1e-3) pick = k;
  if (pick >= 0 && t(pick) < 0.0) t = -t;
  return sign * t;
}

std::optional<Eigen::VectorXd> ContactFamily::Correct(Eigen::VectorXd z,
                                                      const Eigen::VectorXd* plane_normal,
                                                      const Eigen::VectorXd* plane_point,
                                                      const contact::Contact* extra) const {
  for (int it = 0; it <= kMaxNewton; ++it) {
    Eigen::VectorXd r = Residual(z);
    Eigen::MatrixXd J = Jacobian(z);
    const Eigen::Index m = r.size();
    const Eigen::Index extra_rows = (plane_normal != nullptr ? 1 : 0) + (extra != nullptr ? 1 : 0);
    r.conservativeResize(m + extra_rows);
    J.conservativeResize(m + extra_rows, Eigen::NoChange);
    Eigen::Index row = m;
    if (plane_normal != nullptr) {
      r(row) = plane_normal->dot(z - *plane_point);
      J.row(row) = plane_normal->transpose();
      ++row;
    }
    if (extra != nullptr) {
      r(row) = Gap(z, *extra) / scale_;
      for (int k = 0; k < size(); ++k) {
        Eigen::VectorXd up = z, down = z;
        up(k) += kDifferenceStep;
        down(k) -= kDifferenceStep;
        J(row, k) = (Gap(up, *extra) - Gap(down, *extra)) / (2.0 * kDifferenceStep * scale_);
      }
    }
    if (r.cwiseAbs().maxCoeff() <= kFamilyResidualTol) return z;
    if (it == kMaxNewton) break;
    const Eigen::VectorXd dz = J.completeOrthogonalDecomposition().solve(-r);
    if (!dz.allFinite()) return std::nullopt;
    z += dz;
  }
  return std::nullopt;
}

std::optional<Eigen::VectorXd> ContactFamily::Step(const Eigen::VectorXd& z,
                                                   const Eigen::VectorXd& t, double h) const {
  const Eigen::VectorXd predicted = z + h * t;
  return Correct(predicted, &t, &predicted, nullptr);
}

std::optional<Eigen::VectorXd> ContactFamily::Land(const Eigen::VectorXd& guess,
                                                   const contact::Contact& extra) const {
  return Correct(guess, nullptr, nullptr, &extra);
}

}  // namespace regrasp::mechanics
