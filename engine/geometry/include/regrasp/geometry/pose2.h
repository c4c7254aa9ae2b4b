// Planar rigid transforms. Pose2 X_AB is the pose of frame B in frame A: it maps a point
// expressed in B to the same point expressed in A, p_AoQ_A = X_AB * p_BoQ_B. Composition follows
// the monogram rule X_AC = X_AB * X_BC. Angles are radians, counter-clockwise positive.
#pragma once

#include <cmath>

#include "regrasp/geometry/vec2.h"

namespace regrasp::geometry {

/// A rotation kept as its cosine and sine (as Box2D does) plus the angle it was made from, so
/// that angles round-trip exactly. Invariant: cos^2 + sin^2 = 1 to round-off.
class Rotation2 {
 public:
  constexpr Rotation2() = default;
  explicit Rotation2(double angle_rad)
      : angle_rad_(angle_rad), c_(std::cos(angle_rad)), s_(std::sin(angle_rad)) {}

  /// The angle this rotation was built from, radians (not normalised).
  double angle_rad() const { return angle_rad_; }
  double cos() const { return c_; }
  double sin() const { return s_; }

  Vec2 operator*(const Vec2& v) const { return {c_ * v.x - s_ * v.y, s_ * v.x + c_ * v.y}; }
  Rotation2 operator*(const Rotation2& o) const { return Rotation2(angle_rad_ + o.angle_rad_); }
  Rotation2 Inverse() const { return Rotation2(-angle_rad_); }
  /// R^T v: rotates v by -angle.
  Vec2 InverseRotate(const Vec2& v) const { return {c_ * v.x + s_ * v.y, -s_ * v.x + c_ * v.y}; }

 private:
  double angle_rad_ = 0.0;
  double c_ = 1.0;
  double s_ = 0.0;
};

/// X_AB: pose of frame B in frame A (translation p_AoBo_A, rotation R_AB).
class Pose2 {
 public:
  constexpr Pose2() = default;
  Pose2(const Vec2& p_AoBo_A, double theta_AB_rad) : p_(p_AoBo_A), R_(theta_AB_rad) {}
  Pose2(const Vec2& p_AoBo_A, const Rotation2& R_AB) : p_(p_AoBo_A), R_(R_AB) {}

  const Vec2& translation() const { return p_; }
  const Rotation2& rotation() const { return R_; }
  /// The rotation angle in radians, as built (not normalised).
  double angle_rad() const { return R_.angle_rad(); }

  /// p_A = X_AB * p_B.
  Vec2 operator*(const Vec2& p_B) const { return p_ + R_ * p_B; }
  /// X_AC = X_AB * X_BC.
  Pose2 operator*(const Pose2& X_BC) const { return Pose2(p_ + R_ * X_BC.p_, R_ * X_BC.R_); }
  /// X_BA.
  Pose2 Inverse() const { return Pose2(-R_.InverseRotate(p_), R_.Inverse()); }
  /// Rotates a free vector (a direction) from B to A, ignoring translation.
  Vec2 RotateVector(const Vec2& v_B) const { return R_ * v_B; }

 private:
  Vec2 p_;
  Rotation2 R_;
};

/// Wraps an angle to (-pi, pi].
double WrapAngle(double angle_rad);

constexpr double kPi = 3.14159265358979323846;
constexpr double DegToRad(double deg) { return deg * kPi / 180.0; }
constexpr double RadToDeg(double rad) { return rad * 180.0 / kPi; }

}  // namespace regrasp::geometry
