#include "regrasp/geometry/hand.h"

#include <gtest/gtest.h>

#include <cmath>

#include "regrasp/base/check.h"

namespace regrasp::geometry {
namespace {

constexpr double kTol = 1e-12;

// The thesis hand: palm 0, right finger 1, left finger 2; two joints.
TEST(HandTest, ThesisHandNumbering) {
  const Hand hand(ThesisHand());
  EXPECT_EQ(hand.num_fingers(), 2);
  EXPECT_EQ(hand.num_joints(), 2);
  EXPECT_EQ(hand.num_polygons(), 3);
  EXPECT_EQ(hand.PolygonIndex(0, 0), 1);
  EXPECT_EQ(hand.PolygonIndex(1, 0), 2);
  EXPECT_EQ(hand.FingerOfPolygon(0), -1);
  EXPECT_EQ(hand.FingerOfPolygon(2), 1);
  EXPECT_NEAR(hand.limits(0).lower_rad, DegToRad(20), kTol);
  EXPECT_NEAR(hand.limits(1).upper_rad, DegToRad(160), kTol);
}

// Single-link finger at 90 deg: its tip (60, 0) in L lands at (35, 60) in W.
TEST(HandTest, SingleLinkPoseByHand) {
  const Hand hand(ThesisHand());
  const std::vector<double> q = {kPi / 2, kPi};
  const auto X_WH = hand.PolygonPoses(q);
  ASSERT_EQ(X_WH.size(), 3u);
  const Vec2 tip_right = X_WH[1] * Vec2{60, 0};
  EXPECT_NEAR(tip_right.x, 35.0, kTol);
  EXPECT_NEAR(tip_right.y, 60.0, kTol);
  const Vec2 tip_left = X_WH[2] * Vec2{60, 0};  // pointing along -x from (-35, 0)
  EXPECT_NEAR(tip_left.x, -95.0, kTol);
  EXPECT_NEAR(tip_left.y, 0.0, 1e-12);
}

// Three fingers, two and three links, on a rotated and shifted palm: every joint position and
// link angle against planar Denavit-Hartenberg worked by hand.
TEST(HandTest, MultiLinkChainOnMovedPalm) {
  HandDef def = ThesisHand();
  def.palm.X_WP = Pose2(Vec2{100, 50}, kPi / 2);  // palm +x points along world +y
  LinkDef a;
  a.length = 10;
  a.polygon = {{0, -1}, {10, -1}, {10, 1}, {0, 1}};
  LinkDef b = a;
  b.length = 5;
  b.polygon = {{0, -1}, {5, -1}, {5, 1}, {0, 1}};
  def.fingers[0].links = {a, b};
  def.fingers[1].links = {a, b, b};
  FingerDef third;
  third.name = "third";
  third.p_PoJ_P = {0, 0};
  third.links = {a};
  def.fingers.push_back(third);
  const Hand hand(def);
  EXPECT_EQ(hand.num_joints(), 6);
  EXPECT_EQ(hand.num_polygons(), 7);
  EXPECT_EQ(hand.PolygonIndex(1, 2), 5);
  EXPECT_EQ(hand.PolygonIndex(2, 0), 6);
  EXPECT_EQ(hand.FingerOfPolygon(5), 1);
  EXPECT_EQ(hand.FingerOfPolygon(6), 2);
  // Finger 0: joint 0 at 0 rad, joint 1 at +90 deg.
  const std::vector<double> q = {0.0, kPi / 2, kPi / 2, -kPi / 2, -kPi / 2, 0.3};
  const auto X = hand.PolygonPoses(q);
  // Finger 0 base at P (35, 0) -> W (100, 85); link 0 along W +y; link 1 joint 10 further.
  EXPECT_NEAR(X[1].translation().x, 100.0, kTol);
  EXPECT_NEAR(X[1].translation().y, 85.0, kTol);
  EXPECT_NEAR(X[2].translation().x, 100.0, kTol);
  EXPECT_NEAR(X[2].translation().y, 95.0, kTol);
  EXPECT_NEAR(X[2].angle_rad(), kPi, kTol);  // palm 90 + joint 0 + joint 90
  // Finger 1: base P (-35, 0) -> W (100, 15). q = 90, -90, -90 deg.
  // link0 direction W angle 180 -> joint1 at (90, 15); link1 angle 90 -> joint2 at (90, 20).
  EXPECT_NEAR(X[4].translation().x, 90.0, kTol);
  EXPECT_NEAR(X[4].translation().y, 15.0, kTol);
  EXPECT_NEAR(X[5].translation().x, 90.0, kTol);
  EXPECT_NEAR(X[5].translation().y, 20.0, kTol);
  EXPECT_NEAR(X[5].angle_rad(), 0.0, kTol);
  const Vec2 tip = X[5] * Vec2{5, 0};
  EXPECT_NEAR(tip.x, 95.0, kTol);
  EXPECT_NEAR(tip.y, 20.0, kTol);
  // Third finger at the palm origin.
  EXPECT_NEAR(X[6].translation().x, 100.0, kTol);
  EXPECT_NEAR(X[6].translation().y, 50.0, kTol);
  EXPECT_NEAR(X[6].angle_rad(), kPi / 2 + 0.3, kTol);
}

// Joint limits: finger joint 0 from FingerDef, links j >= 1 from LinkDef.
TEST(HandTest, WithinLimits) {
  HandDef def = ThesisHand();
  LinkDef second;
  second.lower_rad = -0.5;
  second.upper_rad = 0.5;
  def.fingers[0].links.push_back(second);
  const Hand hand(def);
  EXPECT_TRUE(hand.WithinLimits(std::vector<double>{1.0, 0.4, 1.0}));
  EXPECT_FALSE(hand.WithinLimits(std::vector<double>{1.0, 0.6, 1.0}));
  EXPECT_FALSE(hand.WithinLimits(std::vector<double>{0.1, 0.0, 1.0}));  // 0.1 rad < 20 deg
}

// A bad link polygon is bad input; a finger without links is a bug in the caller.
TEST(HandTest, BadDefinitions) {
  HandDef def = ThesisHand();
  def.fingers[0].links[0].polygon = {{0, 0}, {0, 1}, {1, 1}};  // clockwise
  EXPECT_THROW(Hand{def}, base::InputError);
  def = ThesisHand();
  def.fingers[1].links.clear();
  EXPECT_THROW(Hand{def}, base::InternalError);
}

}  // namespace
}  // namespace regrasp::geometry
