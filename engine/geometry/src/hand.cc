#include "regrasp/geometry/hand.h"

#include "regrasp/base/check.h"

namespace regrasp::geometry {

HandDef ThesisHand() {
  HandDef hand;
  FingerDef right;
  right.name = "right";
  right.p_PoJ_P = {35.0, 0.0};
  right.lower_rad = DegToRad(20.0);
  right.upper_rad = DegToRad(170.0);
  FingerDef left;
  left.name = "left";
  left.p_PoJ_P = {-35.0, 0.0};
  left.lower_rad = DegToRad(10.0);
  left.upper_rad = DegToRad(160.0);
  hand.fingers = {right, left};
  return hand;
}

Hand::Hand(HandDef def) : def_(std::move(def)) {
  polygons_.emplace_back(def_.palm.polygon);
  for (const FingerDef& finger : def_.fingers) {
    REGRASP_DEMAND_MSG(!finger.links.empty(), "finger '" + finger.name + "' has no links");
    REGRASP_DEMAND(finger.lower_rad < finger.upper_rad);
    first_joint_.push_back(num_joints_);
    for (std::size_t j = 0; j < finger.links.size(); ++j) {
      const LinkDef& link = finger.links[j];
      REGRASP_DEMAND(link.length > 0.0);
      polygons_.emplace_back(link.polygon);
      if (j == 0) {
        limits_.push_back({finger.lower_rad, finger.upper_rad});
      } else {
        REGRASP_DEMAND(link.lower_rad < link.upper_rad);
        limits_.push_back({link.lower_rad, link.upper_rad});
      }
      ++num_joints_;
    }
  }
}

int Hand::PolygonIndex(int finger, int link) const {
  REGRASP_DEMAND(0 <= finger && finger < num_fingers());
  REGRASP_DEMAND(0 <= link && link < static_cast<int>(def_.fingers[finger].links.size()));
  return 1 + first_joint_[finger] + link;
}

int Hand::FingerOfPolygon(int hand_polygon) const {
  REGRASP_DEMAND(0 <= hand_polygon && hand_polygon < num_polygons());
  if (hand_polygon == 0) return -1;
  const int joint = hand_polygon - 1;
  int finger = 0;
  while (finger + 1 < num_fingers() && first_joint_[finger + 1] <= joint) ++finger;
  return finger;
}

bool Hand::WithinLimits(std::span<const double> joints_rad) const {
  REGRASP_DEMAND(static_cast<int>(joints_rad.size()) == num_joints_);
  for (int k = 0; k < num_joints_; ++k)
    if (!limits_[k].Contains(joints_rad[k])) return false;
  return true;
}

std::vector<Pose2> Hand::PolygonPoses(std::span<const double> joints_rad) const {
  REGRASP_DEMAND(static_cast<int>(joints_rad.size()) == num_joints_);
  std::vector<Pose2> poses;
  poses.reserve(num_polygons());
  const Pose2& X_WP = def_.palm.X_WP;
  poses.push_back(X_WP);
  for (int f = 0; f < num_fingers(); ++f) {
    const FingerDef& finger = def_.fingers[f];
    Pose2 X_WL = X_WP * Pose2(finger.p_PoJ_P, joints_rad[first_joint_[f]]);
    poses.push_back(X_WL);
    for (std::size_t j = 1; j < finger.links.size(); ++j) {
      X_WL = X_WL * Pose2(Vec2{finger.links[j - 1].length, 0.0}, joints_rad[first_joint_[f] + j]);
      poses.push_back(X_WL);
    }
  }
  return poses;
}

}  // namespace regrasp::geometry
