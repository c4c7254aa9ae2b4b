#include "regrasp/planner/replay.h"

#include <gtest/gtest.h>

#include <cmath>

#include "regrasp/io/scene_file.h"
#include "regrasp/mechanics/quasi_static.h"

namespace regrasp::planner {
namespace {

using geometry::DegToRad;

struct Fixture {
  Scene scene = io::LoadSceneFile(std::string(REGRASP_SOURCE_DIR) + "/scenes/heptagon.yaml");
  geometry::Hand hand{scene.hand};
  contact::ContactFinder finder{geometry::ConvexPolygon(scene.object), hand.polygons(),
                                contact::ContactOptions{scene.planner.contact_epsilon}};
  mechanics::HandObjectState start = [this] {
    const auto placed = mechanics::PlaceGrasp(hand, finder.object(), scene.start, scene.planner.contact_epsilon);
    EXPECT_TRUE(placed.ok());
    return placed.state;
  }();
};

// Opening the right finger by 3 deg leaves the object where it is (palm and left finger hold it;
// nothing pushes): the two-sample plan [start, opened with the same pose] replays, with a
// position error below 1e-9.
TEST(ReplayTest, FingerOpeningThatLeavesTheObjectReplays) {
  Fixture f;
  mechanics::HandObjectState opened = f.start;
  opened.joints_rad[0] -= DegToRad(3.0);
  const ReplayResult r = ReplayStates(f.hand, f.finder, f.scene.g_ext_W, {f.start, opened});
  EXPECT_EQ(r.status, ReplayStatus::kReplays) << r.message;
  EXPECT_EQ(r.sample, -1);
  EXPECT_LT(r.max_position_error, 1e-9);
  EXPECT_LT(r.max_angle_error_rad, 1e-9);
  EXPECT_EQ(r.steps, 10);  // one interval in ten increments
}

// The same plan claiming the object moved 0.5 along x (ten contact epsilons) diverges at
// sample 1, and the message says where the object really is.
TEST(ReplayTest, ShiftedPoseDiverges) {
  Fixture f;
  mechanics::HandObjectState opened = f.start;
  opened.joints_rad[0] -= DegToRad(3.0);
  opened.X_WO = geometry::Pose2(opened.X_WO.translation() + geometry::Vec2{0.5, 0.0}, opened.X_WO.angle_rad());
  const ReplayResult r = ReplayStates(f.hand, f.finder, f.scene.g_ext_W, {f.start, f.start, opened});
  EXPECT_EQ(r.status, ReplayStatus::kDiverges);
  EXPECT_EQ(r.sample, 2);
  EXPECT_NEAR(r.max_position_error, 0.5, 1e-9);
  EXPECT_NE(r.message.find("sample 2"), std::string::npos) << r.message;
}

// The pose tolerance is kReplayTolerance x R (R = 22 here: 2.2e-3). A plan pose off by twice it
// diverges on the pose; off by half of it the pose passes — and the plan is then refused for what
// the shift does to it: the shifted object no longer touches its fingers, so the plan's own grasp
// is not the replayed one.
TEST(ReplayTest, PositionToleranceIsRelativeToTheObject) {
  Fixture f;
  const double tol = kReplayTolerance * f.finder.object().BoundingRadius();
  for (const double shift : {0.5 * tol, 2.0 * tol}) {
    mechanics::HandObjectState moved = f.start;
    moved.X_WO = geometry::Pose2(moved.X_WO.translation() + geometry::Vec2{shift, 0.0}, moved.X_WO.angle_rad());
    const ReplayResult r = ReplayStates(f.hand, f.finder, f.scene.g_ext_W, {f.start, moved});
    EXPECT_EQ(r.status, ReplayStatus::kDiverges) << r.message;
    EXPECT_NEAR(r.max_position_error, shift, 1e-9);
    const bool on_pose = r.message.find("the object reaches") != std::string::npos;
    EXPECT_EQ(on_pose, shift > tol) << "shift " << shift << ": " << r.message;
  }
}

// A push is not reversible on a frictionless horizontal palm: the left finger pushes the object
// to the right (the right finger opening ahead of it); reversed — the left finger retreating —
// nothing pulls the object back, so the reversed two-sample plan, which says the object
// returns, diverges, while the forward one replays.
TEST(ReplayTest, PushReversedIntoARetreatDiverges) {
  Fixture f;
  const std::vector<double> target = {DegToRad(100.0), DegToRad(63.0)};
  const mechanics::MotionResult pushed = mechanics::MoveFingers(f.hand, f.finder, f.scene.g_ext_W, f.start, target);
  ASSERT_EQ(pushed.outcome, mechanics::MotionOutcome::kReached) << pushed.message;
  const double slide = pushed.state.X_WO.translation().x - f.start.X_WO.translation().x;
  ASSERT_GT(slide, 10.0 * f.scene.planner.contact_epsilon);
  // The left finger back to its start angle, the right one staying open.
  mechanics::HandObjectState back = f.start;
  back.joints_rad[0] = pushed.state.joints_rad[0];
  const ReplayResult forward = ReplayStates(f.hand, f.finder, f.scene.g_ext_W, {f.start, pushed.state});
  EXPECT_EQ(forward.status, ReplayStatus::kReplays) << forward.message;
  const ReplayResult reversed = ReplayStates(f.hand, f.finder, f.scene.g_ext_W, {pushed.state, back});
  EXPECT_EQ(reversed.status, ReplayStatus::kDiverges) << reversed.message;
  EXPECT_EQ(reversed.sample, 1);
  EXPECT_NEAR(reversed.max_position_error, slide, 1e-6);
}

// With gravity pulling the object up off the palm, opening the right finger loses the object:
// the replay stalls on the way to sample 1.
TEST(ReplayTest, LostStabilityStalls) {
  Fixture f;
  mechanics::HandObjectState opened = f.start;
  opened.joints_rad[0] -= DegToRad(3.0);
  const ReplayResult r = ReplayStates(f.hand, f.finder, {0.0, 1.0}, {f.start, opened});
  EXPECT_EQ(r.status, ReplayStatus::kStalls) << r.message;
  EXPECT_EQ(r.sample, 1);
}

// A plan without a trajectory replays trivially; the status names.
TEST(ReplayTest, EmptyPlanAndNames) {
  Fixture f;
  Plan plan;
  plan.status = PlanStatus::kExhausted;
  const ReplayResult r = ReplayPlan(f.scene, plan);
  EXPECT_EQ(r.status, ReplayStatus::kReplays);
  EXPECT_EQ(r.steps, 0);
  EXPECT_EQ(ToString(ReplayStatus::kReplays), "replays");
  EXPECT_EQ(ToString(ReplayStatus::kDiverges), "diverges");
  EXPECT_EQ(ToString(ReplayStatus::kStalls), "stalls");
}

}  // namespace
}  // namespace regrasp::planner
