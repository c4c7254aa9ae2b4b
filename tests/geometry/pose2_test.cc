#include "regrasp/geometry/pose2.h"

#include <gtest/gtest.h>

namespace regrasp::geometry {
namespace {

constexpr double kTol = 1e-12;

// A 90-degree rotation and a translation map (1, 0) to the hand-computed point.
TEST(Pose2Test, TransformsPointByHand) {
  const Pose2 X_AB(Vec2{10, 5}, kPi / 2);
  const Vec2 p_A = X_AB * Vec2{1, 0};
  EXPECT_NEAR(p_A.x, 10.0, kTol);
  EXPECT_NEAR(p_A.y, 6.0, kTol);
}

// X_AC = X_AB * X_BC applied to a point equals applying X_BC then X_AB.
TEST(Pose2Test, CompositionFollowsMonogramRule) {
  const Pose2 X_AB(Vec2{1, 2}, 0.3);
  const Pose2 X_BC(Vec2{-4, 0.5}, -1.1);
  const Vec2 p_C{2.5, -3};
  const Vec2 direct = X_AB * (X_BC * p_C);
  const Vec2 composed = (X_AB * X_BC) * p_C;
  EXPECT_NEAR(direct.x, composed.x, kTol);
  EXPECT_NEAR(direct.y, composed.y, kTol);
  EXPECT_NEAR((X_AB * X_BC).angle_rad(), 0.3 - 1.1, kTol);
}

// X_AB * X_BA is the identity.
TEST(Pose2Test, InverseUndoesPose) {
  const Pose2 X_AB(Vec2{7, -3}, 2.0);
  const Pose2 I = X_AB * X_AB.Inverse();
  EXPECT_NEAR(I.translation().x, 0.0, kTol);
  EXPECT_NEAR(I.translation().y, 0.0, kTol);
  EXPECT_NEAR(I.rotation().cos(), 1.0, kTol);
  EXPECT_NEAR(I.rotation().sin(), 0.0, kTol);
}

// Rotating a free vector ignores the translation.
TEST(Pose2Test, RotateVectorIgnoresTranslation) {
  const Pose2 X_AB(Vec2{100, 100}, kPi);
  const Vec2 v = X_AB.RotateVector(Vec2{1, 2});
  EXPECT_NEAR(v.x, -1.0, kTol);
  EXPECT_NEAR(v.y, -2.0, kTol);
}

// Angles wrap into (-pi, pi]; pi stays pi and -pi becomes pi.
TEST(Pose2Test, WrapAngleRange) {
  EXPECT_NEAR(WrapAngle(3 * kPi / 2), -kPi / 2, kTol);
  EXPECT_NEAR(WrapAngle(-3 * kPi / 2), kPi / 2, kTol);
  EXPECT_DOUBLE_EQ(WrapAngle(kPi), kPi);
  EXPECT_DOUBLE_EQ(WrapAngle(-kPi), kPi);
  EXPECT_NEAR(WrapAngle(0.25 + 20 * kPi), 0.25, 1e-12);
  EXPECT_NEAR(DegToRad(180.0), kPi, 1e-15);
  EXPECT_NEAR(RadToDeg(kPi / 2), 90.0, 1e-13);
}

}  // namespace
}  // namespace regrasp::geometry
