#include "regrasp/mechanics/grasp.h"

#include <gtest/gtest.h>

#include <cmath>

namespace regrasp::mechanics {
namespace {

using geometry::ConvexPolygon;
using geometry::Hand;
using geometry::kPi;
using geometry::Pose2;
using geometry::Vec2;

constexpr double kEps = 0.05;

// The square of half-side a, vertex 0 at (a, a) (a regular 4-gon rotated 45 deg).
ConvexPolygon Square(double a) { return ConvexPolygon({{a, a}, {-a, a}, {-a, -a}, {a, -a}}); }

double FingerSeparation(const Hand& hand, const ConvexPolygon& object, const HandObjectState& s,
                        int h) {
  const auto X_WH = hand.PolygonPoses(s.joints_rad);
  return geometry::Separation(object.Transformed(s.X_WO), hand.polygon(h).Transformed(X_WH[h]));
}

// Square on edge 0 with the thesis hand: object pose and both finger angles by hand.
// The right finger's leading (+y, half-width 3) face meets the top-right corner (a, 2a):
// (35 - a) sin(t) + 2a cos(t) = 3, so t = pi - asin(3 / R) - atan2(2a, 35 - a) with
// R = hypot(35 - a, 2a). The left finger mirrors it: 180 deg - t.
TEST(PlaceGraspTest, SquareOnThesisHandByHand) {
  const double a = 10.0;
  const Hand hand(geometry::ThesisHand());
  const ConvexPolygon square = Square(a);
  const PlacementResult r = PlaceGrasp(hand, square, GraspDef{0, 0.0}, kEps);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_NEAR(r.state.X_WO.translation().x, 0.0, 1e-12);
  EXPECT_NEAR(r.state.X_WO.translation().y, a, 1e-12);
  EXPECT_NEAR(std::abs(geometry::WrapAngle(r.state.X_WO.angle_rad())), kPi, 1e-12);
  const double R = std::hypot(35.0 - a, 2.0 * a);
  const double t = kPi - std::asin(3.0 / R) - std::atan2(2.0 * a, 35.0 - a);
  ASSERT_EQ(r.state.joints_rad.size(), 2u);
  EXPECT_NEAR(r.state.joints_rad[0], t, 1e-9);
  EXPECT_NEAR(r.state.joints_rad[1], kPi - t, 1e-9);
  // Touching, not overlapping: separation in [0, 1e-9].
  for (int h : {1, 2}) {
    const double sep = FingerSeparation(hand, square, r.state, h);
    EXPECT_GE(sep, 0.0);
    EXPECT_LE(sep, 1e-9);
  }
}

// Moving and rotating the palm moves the whole grasp rigidly: same joints, X_WO = X_WP * X_PO.
TEST(PlaceGraspTest, MovedPalmMovesGraspRigidly) {
  const ConvexPolygon square = Square(12.0);
  const Hand still(geometry::ThesisHand());
  geometry::HandDef moved_def = geometry::ThesisHand();
  moved_def.palm.X_WP = Pose2(Vec2{200, -40}, 0.7);
  const Hand moved(moved_def);
  const PlacementResult a = PlaceGrasp(still, square, GraspDef{2, 3.0}, kEps);
  const PlacementResult b = PlaceGrasp(moved, square, GraspDef{2, 3.0}, kEps);
  ASSERT_TRUE(a.ok() && b.ok());
  for (int k = 0; k < 2; ++k) EXPECT_NEAR(a.state.joints_rad[k], b.state.joints_rad[k], 1e-9);
  const Pose2 expected = moved_def.palm.X_WP * a.state.X_WO;
  EXPECT_NEAR(b.state.X_WO.translation().x, expected.translation().x, 1e-9);
  EXPECT_NEAR(b.state.X_WO.translation().y, expected.translation().y, 1e-9);
  EXPECT_NEAR(geometry::WrapAngle(b.state.X_WO.angle_rad() - expected.angle_rad()), 0.0, 1e-12);
}

// The chosen edge rests on the palm: both its end points at y = 0 and x centred on `x`.
TEST(PlaceGraspTest, EdgeMidpointAtRequestedX) {
  const ConvexPolygon tri({{-12, -6}, {14, -5}, {2, 15}});
  const Hand hand(geometry::ThesisHand());
  for (int edge = 0; edge < 3; ++edge) {
    const PlacementResult r = PlaceGrasp(hand, tri, GraspDef{edge, -4.0}, kEps);
    ASSERT_TRUE(r.ok()) << r.message;
    const Vec2 p = r.state.X_WO * tri.vertex(edge);
    const Vec2 q = r.state.X_WO * tri.vertex(edge + 1);
    EXPECT_NEAR(p.y, 0.0, 1e-12);
    EXPECT_NEAR(q.y, 0.0, 1e-12);
    EXPECT_NEAR(0.5 * (p.x + q.x), -4.0, 1e-12);
    EXPECT_LT(p.x, q.x);  // edge runs along +x: the object lies above it (CCW)
  }
}

// A finger too short to reach gives kFingerCannotReach naming it.
TEST(PlaceGraspTest, ShortFingerCannotReach) {
  geometry::HandDef def = geometry::ThesisHand();
  def.fingers[1].links[0].length = 10;
  def.fingers[1].links[0].polygon = {{0, -3}, {10, -3}, {10, 3}, {0, 3}};
  const PlacementResult r = PlaceGrasp(Hand(def), Square(10), GraspDef{0, 0}, kEps);
  EXPECT_EQ(r.status, PlacementStatus::kFingerCannotReach);
  EXPECT_EQ(r.finger, 1);
  EXPECT_NE(r.message.find("finger 'left' cannot reach the object"), std::string::npos)
      << r.message;
}

// A finger whose base sits under the object overlaps it before closing.
TEST(PlaceGraspTest, FingerOverlappingAtOpenLimit) {
  geometry::HandDef def = geometry::ThesisHand();
  def.fingers[0].p_PoJ_P = {2, 0};
  const PlacementResult r = PlaceGrasp(Hand(def), Square(10), GraspDef{0, 0}, kEps);
  EXPECT_EQ(r.status, PlacementStatus::kFingerOverlapsAtOpen);
  EXPECT_EQ(r.finger, 0);
}

// An edge that would hang over the palm's end is refused.
TEST(PlaceGraspTest, EdgeOffPalm) {
  const PlacementResult r =
      PlaceGrasp(Hand(geometry::ThesisHand()), Square(10), GraspDef{0, 45}, kEps);
  EXPECT_EQ(r.status, PlacementStatus::kEdgeOffPalm);
  EXPECT_NE(r.message.find("off the palm's top face -50..50"), std::string::npos) << r.message;
}

// A palm without a horizontal top face cannot hold a grasp.
TEST(PlaceGraspTest, PalmWithoutTopFace) {
  geometry::HandDef def = geometry::ThesisHand();
  def.palm.polygon = {{-50, -10}, {50, -10}, {0, 5}};
  const Hand hand(def);
  EXPECT_EQ(PalmTopEdge(hand.polygon(0)), -1);
  EXPECT_EQ(PlaceGrasp(hand, Square(10), GraspDef{0, 0}, kEps).status,
            PlacementStatus::kNoPalmTopFace);
  EXPECT_EQ(PalmTopEdge(Hand(geometry::ThesisHand()).polygon(0)), 2);
}

// Two-link fingers: link 1 holds its rest angle and the finger still ends touching.
TEST(PlaceGraspTest, MultiLinkFingerHoldsRestAngle) {
  geometry::HandDef def = geometry::ThesisHand();
  for (auto& f : def.fingers) {
    geometry::LinkDef l0, l1;
    l0.length = 35;
    l0.polygon = {{0, -3}, {35, -3}, {35, 3}, {0, 3}};
    l1.length = 30;
    l1.polygon = {{0, -2.5}, {30, -2.5}, {30, 2.5}, {0, 2.5}};
    l1.lower_rad = -kPi / 2;
    l1.upper_rad = kPi / 2;
    l1.rest_rad = (&f == &def.fingers[0]) ? 0.5 : -0.5;
    f.links = {l0, l1};
  }
  const Hand hand(def);
  const ConvexPolygon square = Square(14.85);
  const PlacementResult r = PlaceGrasp(hand, square, GraspDef{0, 0}, kEps);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_DOUBLE_EQ(r.state.joints_rad[1], 0.5);
  EXPECT_DOUBLE_EQ(r.state.joints_rad[3], -0.5);
  EXPECT_TRUE(hand.WithinLimits(r.state.joints_rad));
  for (int f = 0; f < 2; ++f) {
    double sep = 1e300;
    for (int j = 0; j < 2; ++j)
      sep = std::min(sep, FingerSeparation(hand, square, r.state, hand.PolygonIndex(f, j)));
    EXPECT_GE(sep, 0.0);
    EXPECT_LE(sep, 1e-9);
  }
}

// Re-closing a finger that already touches (the planner's compliant edge search does this):
// from the placed angle, and from angles 1e-13 rad to either side of it (separations of order
// 1e-12 of either sign), CloseFinger answers kTouched at the angle it started from; 1e-3 rad
// into the object (an overlap of about 0.06, far beyond the 1e-9-relative touching tolerance)
// is kOverlapsAtOpen.
TEST(CloseFingerTest, AlreadyTouchingIsTouchedOnEitherSide) {
  const double a = 10.0;
  const Hand hand(geometry::ThesisHand());
  const ConvexPolygon square = Square(a);
  const PlacementResult placed = PlaceGrasp(hand, square, GraspDef{0, 0.0}, kEps);
  ASSERT_TRUE(placed.ok()) << placed.message;
  const double q = placed.state.joints_rad[0];
  const double closing =
      hand.def().fingers[0].upper_rad;  // the right finger closes toward its upper limit
  for (double d : {0.0, -1e-13, 1e-13}) {
    const CloseResult r =
        CloseFinger(hand, square, placed.state.X_WO, placed.state.joints_rad, 0, q + d, closing);
    ASSERT_EQ(r.status, CloseStatus::kTouched) << "offset " << d;
    EXPECT_EQ(r.angle_rad, q + d);
  }
  const CloseResult deep =
      CloseFinger(hand, square, placed.state.X_WO, placed.state.joints_rad, 0, q + 1e-3, closing);
  EXPECT_EQ(deep.status, CloseStatus::kOverlapsAtOpen);
}
}  // namespace
}  // namespace regrasp::mechanics
