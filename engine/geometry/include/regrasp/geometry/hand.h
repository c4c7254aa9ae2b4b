// The hand: a palm and any number of fingers, each a chain of links (thesis §2.2-2.3, planar
// Denavit-Hartenberg). Definition structs below double as the scene schema (docs/formats.md §1);
// their angles are radians, the scene file's degrees are converted where the file is read.
//
// Hand polygon numbering (thesis): palm = 0, finger 0's links = 1..n0, finger 1's links =
// n0+1..n0+n1, and so on. Joint numbering: finger by finger, link by link (0-based); joint k
// belongs to hand polygon k + 1.
//
// Kinematics: X_WP is the palm pose. Joint 0 of a finger sits at `base` (P frame) and its angle
// is measured from the palm +x axis; the joint of link j > 0 sits at (length of link j-1, 0) in
// link j-1's frame and its angle is measured from link j-1's +x axis.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "regrasp/geometry/polygon.h"
#include "regrasp/geometry/pose2.h"
#include "regrasp/geometry/vec2.h"

namespace regrasp::geometry {

/// One finger link. Defaults: the thesis finger (length 60, half-width 3).
struct LinkDef {
  /// Joint-to-next-joint distance along the link's +x axis (scene length unit).
  double length = 60.0;
  /// Outline in the link frame L (origin at the link's joint, +x along the link), CCW, convex.
  std::vector<Vec2> polygon = {{0, -3}, {60, -3}, {60, 3}, {0, 3}};
  /// Range of this link's joint, radians from the previous link's +x axis. Used for links j >= 1
  /// only; joint 0's range is FingerDef::lower_rad/upper_rad.
  double lower_rad = -kPi;
  double upper_rad = kPi;
  /// Angle this joint holds while a grasp closes the finger (links j >= 1 only), radians.
  double rest_rad = 0.0;
};

struct FingerDef {
  std::string name = "finger";
  /// Joint 0 position in the palm frame P.
  Vec2 p_PoJ_P{0.0, 0.0};
  /// Range of joint 0, radians from the palm +x axis; lower_rad < upper_rad.
  double lower_rad = DegToRad(20.0);
  double upper_rad = DegToRad(170.0);
  std::vector<LinkDef> links = {LinkDef{}};
};

struct PalmDef {
  /// Pose of the palm in the world.
  Pose2 X_WP;
  /// Outline in the palm frame P, CCW, convex. Its top face (an edge with outward normal +y)
  /// is where grasps rest the object. Default: the thesis palm, top face at y = 0.
  std::vector<Vec2> polygon = {{-50, -10}, {50, -10}, {50, 0}, {-50, 0}};
};

struct HandDef {
  PalmDef palm;
  std::vector<FingerDef> fingers;
};

/// The thesis hand: the default palm and two single-link fingers, "right" at x = +35
/// (limits 20..170 deg) and "left" at x = -35 (limits 10..160 deg).
HandDef ThesisHand();

struct JointRange {
  double lower_rad = 0.0;
  double upper_rad = 0.0;
  bool Contains(double angle_rad) const { return lower_rad <= angle_rad && angle_rad <= upper_rad; }
};

/// A validated hand with its kinematics. Copyable value; construction checks the definition
/// (throws InputError on a bad polygon, REGRASP_DEMAND on impossible structure such as a
/// finger without links).
class Hand {
 public:
  explicit Hand(HandDef def);

  const HandDef& def() const { return def_; }
  int num_fingers() const { return static_cast<int>(def_.fingers.size()); }
  int num_joints() const { return num_joints_; }
  /// 1 (the palm) + every link.
  int num_polygons() const { return num_joints_ + 1; }
  /// Hand polygon number of link `link` of finger `finger`.
  int PolygonIndex(int finger, int link) const;
  /// Index of joint 0 of `finger` in the joint vector.
  int FirstJoint(int finger) const { return first_joint_[finger]; }
  /// The finger a hand polygon belongs to, or -1 for the palm.
  int FingerOfPolygon(int hand_polygon) const;
  /// Outline of a hand polygon in its own frame (P for 0, L otherwise).
  const ConvexPolygon& polygon(int hand_polygon) const { return polygons_[hand_polygon]; }
  const std::vector<ConvexPolygon>& polygons() const { return polygons_; }
  JointRange limits(int joint) const { return limits_[joint]; }
  bool WithinLimits(std::span<const double> joints_rad) const;

  /// X_WH for every hand polygon H (index = hand polygon number), given all joint angles
  /// (radians, size num_joints()).
  std::vector<Pose2> PolygonPoses(std::span<const double> joints_rad) const;

 private:
  HandDef def_;
  int num_joints_ = 0;
  std::vector<int> first_joint_;
  std::vector<ConvexPolygon> polygons_;
  std::vector<JointRange> limits_;
};

}  // namespace regrasp::geometry
