#include "regrasp/mechanics/quasi_static.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "regrasp/mechanics/wrench.h"

namespace regrasp::mechanics {
namespace {

using geometry::DegToRad;
using geometry::Vec2;

struct Heptagon {
  geometry::Hand hand{geometry::ThesisHand()};
  geometry::ConvexPolygon object{[] {
    std::vector<Vec2> v;
    for (int k = 0; k < 7; ++k)
      v.push_back(
          {22 * std::cos(2 * geometry::kPi * k / 7), 22 * std::sin(2 * geometry::kPi * k / 7)});
    return v;
  }()};
  contact::ContactFinder finder{object, hand.polygons(), contact::ContactOptions{0.05}};
  HandObjectState start = [this] {
    const PlacementResult r = PlaceGrasp(hand, object, GraspDef{1, 0.0}, 0.05);
    EXPECT_TRUE(r.ok());
    return r.state;
  }();
};

// Opening the right finger of the thesis start grasp: the palm and the still left finger hold
// the object, which therefore does not move (pose unchanged to 1e-9); the right contact breaks.
TEST(MoveFingersTest, OpeningOneFingerLeavesObjectInPlace) {
  Heptagon h;
  const std::vector<double> target = {DegToRad(100.0), h.start.joints_rad[1]};
  const MotionResult r = MoveFingers(h.hand, h.finder, {0, -1}, h.start, target);
  ASSERT_EQ(r.outcome, MotionOutcome::kReached) << r.message;
  EXPECT_NEAR(r.state.joints_rad[0], target[0], 1e-15);
  EXPECT_NEAR(r.state.X_WO.translation().x, h.start.X_WO.translation().x, 1e-9);
  EXPECT_NEAR(r.state.X_WO.translation().y, h.start.X_WO.translation().y, 1e-9);
  EXPECT_NEAR(r.state.X_WO.angle_rad(), h.start.X_WO.angle_rad(), 1e-9);
  const auto contacts = h.finder.Find(r.state.X_WO, h.hand.PolygonPoses(r.state.joints_rad));
  for (const auto& c : contacts) EXPECT_NE(c.hand_polygon, 1);
  EXPECT_GT(r.steps, 100);
  EXPECT_LT(r.max_residual, 1e-9);
}

// The left finger pushes while the right one retreats faster: the object slides right along
// the palm (frictionless): y and theta unchanged, x > 0, and the left finger's face still
// touches the object vertex it pushes (distance from that vertex to the face's line < 1e-9,
// computed here from the link pose, not from the engine's contact).
TEST(MoveFingersTest, PushSlidesObjectAlongPalm) {
  Heptagon h;
  const std::vector<double> target = {DegToRad(105.0), DegToRad(63.0)};
  const MotionResult r = MoveFingers(h.hand, h.finder, {0, -1}, h.start, target);
  ASSERT_EQ(r.outcome, MotionOutcome::kReached) << r.message;
  EXPECT_GT(r.state.X_WO.translation().x, 1.0);
  EXPECT_NEAR(r.state.X_WO.translation().y, h.start.X_WO.translation().y, 1e-9);
  EXPECT_NEAR(r.state.X_WO.angle_rad(), h.start.X_WO.angle_rad(), 1e-9);
  // The left link's +x axis from (-35, 0) at angle q1; its face e0 is the line y_L = -3.
  const double q1 = r.state.joints_rad[1];
  const Vec2 axis{std::cos(q1), std::sin(q1)};
  const Vec2 face_normal{std::sin(q1), -std::cos(q1)};  // outward normal of e0, W
  double closest = 1e9;
  for (const Vec2& v : h.object.Transformed(r.state.X_WO))
    closest = std::min(closest, std::abs(geometry::Dot(v - Vec2{-35, 0}, face_normal) - 3.0) +
                                    (geometry::Dot(v - Vec2{-35, 0}, axis) > 60 ? 1e9 : 0.0));
  EXPECT_LT(closest, 1e-9);
}

// The pose solves are accurate to ~1e-11, so a contact epsilon of 1e-6 (the thesis could not go
// below 1e-4) still finds every contact along the push: the same motion as with 0.05.
TEST(MoveFingersTest, TinyContactEpsilonStillFindsContacts) {
  Heptagon h;
  const contact::ContactFinder fine(h.object, h.hand.polygons(), contact::ContactOptions{1e-6});
  const std::vector<double> target = {DegToRad(105.0), DegToRad(63.0)};
  const MotionResult coarse = MoveFingers(h.hand, h.finder, {0, -1}, h.start, target);
  const MotionResult r = MoveFingers(h.hand, fine, {0, -1}, h.start, target);
  ASSERT_EQ(r.outcome, MotionOutcome::kReached) << r.message;
  EXPECT_LT(r.max_residual, 1e-9);
  EXPECT_NEAR(r.state.X_WO.translation().x, coarse.state.X_WO.translation().x, 1e-9);
  const auto contacts = fine.Find(r.state.X_WO, h.hand.PolygonPoses(r.state.joints_rad));
  int palm = 0, left = 0;
  for (const auto& c : contacts) {
    palm += c.hand_polygon == 0;
    left += c.hand_polygon == 2;
    EXPECT_LT(std::abs(c.gap), 1e-9);
  }
  EXPECT_EQ(palm, 2);
  EXPECT_EQ(left, 1);
}

// Both fingers closing on a form-closure grasp: the first increment is inadmissible and the
// state stays the start.
TEST(MoveFingersTest, SqueezingIsInadmissible) {
  Heptagon h;
  const std::vector<double> target = {DegToRad(116.0), DegToRad(63.0)};
  const MotionResult r = MoveFingers(h.hand, h.finder, {0, -1}, h.start, target);
  EXPECT_EQ(r.outcome, MotionOutcome::kInadmissible);
  EXPECT_EQ(r.steps, 0);
  EXPECT_EQ(r.state.joints_rad, h.start.joints_rad);
  EXPECT_NE(r.message.find("penetrate"), std::string::npos);
}

// Gravity pulling up (0, +1): only the fingers hold the object; as one opens the object follows
// it off the palm for a little while, then nothing balances the pull any more.
TEST(MoveFingersTest, UpwardPullLosesStabilityWhenAFingerOpens) {
  Heptagon h;
  const std::vector<double> target = {DegToRad(100.0), h.start.joints_rad[1]};
  const MotionResult r = MoveFingers(h.hand, h.finder, {0, 1}, h.start, target);
  EXPECT_EQ(r.outcome, MotionOutcome::kLostStability) << r.message;
  EXPECT_LT(r.steps, 20);
  // Until then the object was lifted, never pushed into the palm.
  EXPECT_GE(r.state.X_WO.translation().y, h.start.X_WO.translation().y - 1e-9);
}

// A target outside the joint limits is refused before moving.
TEST(MoveFingersTest, TargetOutsideLimits) {
  Heptagon h;
  const MotionResult r =
      MoveFingers(h.hand, h.finder, {0, -1}, h.start, std::vector<double>{DegToRad(175.0), 1.0});
  EXPECT_EQ(r.outcome, MotionOutcome::kJointLimit);
}

// Both LP backends drive the same motion to the same final pose.
TEST(MoveFingersTest, BackendsGiveSameMotion) {
  Heptagon h;
  const std::vector<double> target = {DegToRad(105.0), DegToRad(63.0)};
  MotionOptions clp, enumeration;
  enumeration.lp_backend = LpBackend::kEnumeration;
  const MotionResult a = MoveFingers(h.hand, h.finder, {0, -1}, h.start, target, clp);
  const MotionResult b = MoveFingers(h.hand, h.finder, {0, -1}, h.start, target, enumeration);
  ASSERT_EQ(a.outcome, MotionOutcome::kReached);
  ASSERT_EQ(b.outcome, MotionOutcome::kReached);
  EXPECT_NEAR(a.state.X_WO.translation().x, b.state.X_WO.translation().x, 1e-9);
  EXPECT_NEAR(a.state.X_WO.angle_rad(), b.state.X_WO.angle_rad(), 1e-12);
}

// The outcome names are stable strings (used in regrasp.step/1).
TEST(MoveFingersTest, OutcomeNames) {
  EXPECT_EQ(ToString(MotionOutcome::kReached), "reached");
  EXPECT_EQ(ToString(MotionOutcome::kLostStability), "lost_stability");
  EXPECT_EQ(ToString(MotionOutcome::kInadmissible), "inadmissible");
  EXPECT_EQ(ToString(MotionOutcome::kPoseFailed), "pose_failed");
  EXPECT_EQ(ToString(MotionOutcome::kJointLimit), "joint_limit");
}

// Continuity across a balance point. A configuration taken from an earlier heptagon plan: the
// object pivots on palm vertex 2 with the right finger lying flat on its edge (object vertices 4
// and 5 on the link's face) and the left finger on vertex 0. The joint change to the next
// sample is 0.16 deg; that plan's step turned the object by 5.04 deg, across the angle where
// gravity passes through the pivot. Quasi-statically the object cannot jump: the step is either
// refused or turns the object by at most 1 deg (the bound of 1 deg per 0.1 deg of joint motion,
// scaled to 0.16 deg).
TEST(QuasiStaticStepTest, DoesNotJumpAcrossABalancePoint) {
  Heptagon h;
  HandObjectState from;
  from.joints_rad = {2.2990166287546545, 1.7597997745620344};
  from.X_WO = geometry::Pose2({-15.181401517659955, 21.96813232775438}, 2.971024031913097);
  const std::vector<double> q_next = {2.2961825672480387, 1.761436020735779};
  const StepResult r = QuasiStaticStep(h.hand, h.finder, {0, -1}, from, q_next);
  if (r.outcome == MotionOutcome::kReached) {
    EXPECT_LE(std::abs(geometry::WrapAngle(r.state.X_WO.angle_rad() - from.X_WO.angle_rad())),
              DegToRad(1.6));
  } else {
    EXPECT_FALSE(r.message.empty());
  }
}

// A true step passes the continuity check: 0.1 deg of the push of PushSlidesObjectAlongPalm is
// accepted and moves the object by the LP's first-order motion (the slide along x) to 1e-6.
TEST(QuasiStaticStepTest, AcceptsASmallPush) {
  Heptagon h;
  const MotionResult warm = MoveFingers(h.hand, h.finder, {0, -1}, h.start,
                                        std::vector<double>{DegToRad(105.0), DegToRad(64.0)});
  ASSERT_EQ(warm.outcome, MotionOutcome::kReached) << warm.message;
  std::vector<double> q = warm.state.joints_rad;
  q[1] -= DegToRad(0.1);
  const StepResult r = QuasiStaticStep(h.hand, h.finder, {0, -1}, warm.state, q);
  ASSERT_EQ(r.outcome, MotionOutcome::kReached) << r.message;
  EXPECT_GT(r.state.X_WO.translation().x, warm.state.X_WO.translation().x);
  EXPECT_NEAR(r.state.X_WO.angle_rad(), warm.state.X_WO.angle_rad(), 1e-9);
}

// The octagon of the thesis hand (R 22) resting on vertex 1 with the right finger on vertex 4
// and the left on vertex 6, a quarter degree either side of the balance angle (-135 deg, the
// centre above vertex 1): A at (-135.25 deg, x 0.5), B at (-134.75 deg, x -0.5), each finger
// closed onto the object. Both are stable, and their joint angles are 1.3 deg apart; but the
// wrench matrices' determinants have opposite signs, so between them the three normals pass
// through one point (a fold: W singular, the object free to first order). Driving the fingers
// from A to B's joints does not carry the object to B: the motion stops (the object is not held
// beyond the fold) or ends elsewhere, and the last state it reached is on A's side of the fold
// (determinant of A's sign, past the balance angle), more than 0.3 deg of rotation from B.
TEST(MoveFingersTest, ThreeContactsDoNotCrossAFoldAtTheBalanceAngle) {
  geometry::Hand hand{geometry::ThesisHand()};
  std::vector<Vec2> v;
  for (int k = 0; k < 8; ++k) {
    const double a = 2 * geometry::kPi * k / 8;
    v.push_back({22 * std::cos(a), 22 * std::sin(a)});
  }
  const geometry::ConvexPolygon object(v);
  const contact::ContactFinder finder(object, hand.polygons(), contact::ContactOptions{0.05});
  auto place = [&](double theta_deg, double x) {
    HandObjectState s;
    const double th = DegToRad(theta_deg);
    const double y =
        -(std::sin(th) * v[1].x + std::cos(th) * v[1].y);  // vertex 1 on the palm's top face
    s.X_WO = geometry::Pose2({x, y}, th);
    s.joints_rad = {DegToRad(20.0), DegToRad(160.0)};  // each finger's open limit
    for (int f = 0; f < 2; ++f) {
      const geometry::FingerDef& def = hand.def().fingers[f];
      const CloseResult c = CloseFinger(hand, object, s.X_WO, s.joints_rad, f, s.joints_rad[f],
                                        f == 0 ? def.upper_rad : def.lower_rad);
      EXPECT_EQ(c.status, CloseStatus::kTouched);
      s.joints_rad[f] = c.angle_rad;
    }
    return s;
  };
  auto det = [&](const HandObjectState& s) {
    std::vector<contact::Contact> touching;
    for (const auto& c : finder.Find(s.X_WO, hand.PolygonPoses(s.joints_rad)))
      if (contact::Touching(c, object.BoundingRadius())) touching.push_back(c);
    EXPECT_EQ(touching.size(), 3u);
    const Eigen::Matrix3Xd W = WrenchMatrix(touching, s.X_WO.translation());
    return W.cols() == 3 ? Eigen::Matrix3d(W).determinant() : 0.0;
  };
  const HandObjectState a = place(-135.25, 0.5);
  const HandObjectState b = place(-134.75, -0.5);
  ASSERT_LT(det(a) * det(b), 0.0);
  for (int f = 0; f < 2; ++f)
    EXPECT_NEAR(b.joints_rad[f] - a.joints_rad[f], DegToRad(1.34), DegToRad(0.05));
  MotionOptions options;
  options.max_increment_rad = DegToRad(0.25);
  const MotionResult r = MoveFingers(hand, finder, {0, -1}, a, b.joints_rad, options);
  // Stopped (the object is not held beyond the fold) or reached elsewhere: either way the last
  // state the motion got to is on A's side.
  if (r.outcome != MotionOutcome::kReached) {
    EXPECT_FALSE(r.message.empty());
  }
  EXPECT_GT(det(r.state) * det(a), 0.0);
  EXPECT_LT(r.state.X_WO.angle_rad(), DegToRad(-135.0));
  EXPECT_GT(std::abs(r.state.X_WO.angle_rad() - b.X_WO.angle_rad()), DegToRad(0.3));
}

// An irregular pentagon (a seeded random scene's object) in the thesis hand, resting on the palm
// at vertex 0, the right finger on vertex 1 and the left finger's face (edge 0) on vertex 3,
// 0.009 from the finger's corner; the finger's face and the object's edge 3 are 4.6 deg apart.
// Turning the left finger 0.047 deg further slides vertex 3 past the corner: the contact goes on
// as the finger's corner (vertex 1) on the object's edge 3. The step keeps it there: the corner
// lies on edge 3's line and vertex 3 is past the end of the finger's face, nothing penetrates,
// and the pose is the one tests/tools/plan_replay.py (an independent SQP replay, ten
// sub-increments) reaches from the same state: (11.359063757919358, 25.45014691097728,
// -2.488241040769887), to 1e-6.
TEST(QuasiStaticStepTest, AContactGoesOnRoundAFingersCorner) {
  const geometry::Hand hand{geometry::ThesisHand()};
  const geometry::ConvexPolygon object(
      std::vector<Vec2>{{11.290379179961993, 23.408165489259858},
                        {-4.100964409197825, 27.12720615844877},
                        {-15.360156803816281, -4.401499186962368},
                        {-4.523589291385206, -27.679083307176718},
                        {11.229266786214156, -19.755897547310234}});
  const contact::ContactFinder finder(object, hand.polygons(), contact::ContactOptions{0.05});
  HandObjectState from;
  from.joints_rad = {1.7055191417394389, 1.0379673110373646};
  from.X_WO = geometry::Pose2({11.327643123557852, 25.442241167125303}, -2.486744473773273);
  const std::vector<double> q_next = {1.7055191417394389, 1.0371491879504924};
  const StepResult r = QuasiStaticStep(hand, finder, {0, -1}, from, q_next);
  ASSERT_EQ(r.outcome, MotionOutcome::kReached) << r.message;
  const double R = object.BoundingRadius();
  const geometry::Pose2 X_WF = hand.PolygonPoses(q_next)[2];
  const geometry::ConvexPolygon& finger = hand.polygons()[2];
  const Vec2 corner = X_WF * finger.vertex(1);
  const Vec2 a = r.state.X_WO * object.vertex(3), b = r.state.X_WO * object.vertex(4);
  const Vec2 along = geometry::Normalized(b - a);
  EXPECT_NEAR(along.x * (corner.y - a.y) - along.y * (corner.x - a.x), 0.0,
              1e-9 * R);  // on edge 3's line
  const Vec2 f0 = X_WF * finger.vertex(0), f1 = X_WF * finger.vertex(1);
  EXPECT_GT(geometry::Dot(a - f0, f1 - f0) / geometry::Dot(f1 - f0, f1 - f0),
            1.0);  // vertex 3 past the face
  EXPECT_LE(
      contact::MaxPenetration(object, r.state.X_WO, hand.polygons(), hand.PolygonPoses(q_next)),
      1e-9 * R);
  EXPECT_NEAR(r.state.X_WO.translation().x, 11.359063757919358, 1e-6);
  EXPECT_NEAR(r.state.X_WO.translation().y, 25.45014691097728, 1e-6);
  EXPECT_NEAR(r.state.X_WO.angle_rad(), -2.488241040769887, 1e-6);
  const bool listed =
      std::any_of(r.contacts.begin(), r.contacts.end(), [](const contact::Contact& c) {
        return c.hand_polygon == 2 && c.kind == contact::ContactKind::kEdgeVertex &&
               c.object_feature == 3 && c.hand_feature == 1;
      });
  EXPECT_TRUE(listed);
}

TEST(MoveFingersTest, DiscontinuousOutcomeName) {
  EXPECT_EQ(ToString(MotionOutcome::kDiscontinuous), "discontinuous");
}
}  // namespace
}  // namespace regrasp::mechanics
