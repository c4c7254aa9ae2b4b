#include "regrasp/mechanics/wrench.h"

#include "regrasp/base/check.h"

namespace regrasp::mechanics {

using geometry::Vec2;

Eigen::Matrix3Xd WrenchMatrix(std::span<const contact::Contact> contacts, const Vec2& p_WOo) {
  Eigen::Matrix3Xd W(3, static_cast<Eigen::Index>(contacts.size()));
  for (std::size_t i = 0; i < contacts.size(); ++i) {
    const Vec2& n = contacts[i].n_C_W;
    const Vec2 r = contacts[i].p_WC - p_WOo;
    W.col(static_cast<Eigen::Index>(i)) << n.x, n.y, geometry::Cross(r, n);
  }
  return W;
}

Eigen::Vector3d ExternalWrench(const Vec2& g_ext_W) { return {g_ext_W.x, g_ext_W.y, 0.0}; }

Eigen::MatrixXd NormalJacobian(const geometry::Hand& hand, std::span<const double> joints_rad,
                               std::span<const contact::Contact> contacts) {
  REGRASP_DEMAND(static_cast<int>(joints_rad.size()) == hand.num_joints());
  const std::vector<geometry::Pose2> X_WH = hand.PolygonPoses(joints_rad);
  Eigen::MatrixXd J =
      Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(contacts.size()), hand.num_joints());
  for (std::size_t i = 0; i < contacts.size(); ++i) {
    const int h = contacts[i].hand_polygon;
    REGRASP_DEMAND(0 <= h && h < hand.num_polygons());
    const int finger = hand.FingerOfPolygon(h);
    if (finger < 0) continue;  // the palm does not move
    // Joint k drives hand polygon k + 1; the links of this finger up to h move with it.
    for (int k = hand.FirstJoint(finger); k + 1 <= h; ++k) {
      const Vec2 joint_W = X_WH[k + 1].translation();
      const Vec2 v = geometry::Perp(contacts[i].p_WC - joint_W);  // velocity per unit joint rate
      J(static_cast<Eigen::Index>(i), k) = geometry::Dot(contacts[i].n_C_W, v);
    }
  }
  return J;
}

}  // namespace regrasp::mechanics
