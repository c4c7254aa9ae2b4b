#include "regrasp/planner/replay.h"

#include <gtest/gtest.h>

#include <cmath>

#include "regrasp/formats/scene_file.h"
#include "regrasp/mechanics/quasi_static.h"
#include "regrasp/planner/planner.h"

namespace regrasp::planner {
namespace {

using geometry::DegToRad;

// A shipped scene (scenes/<name>.yaml), its hand and contact finder, and its start grasp.
struct Fixture {
  explicit Fixture(const std::string& name = "heptagon")
      : scene(formats::LoadSceneFile(std::string(REGRASP_SOURCE_DIR) + "/scenes/" + name +
                                     ".yaml")) {}
  Scene scene;
  geometry::Hand hand{scene.hand};
  contact::ContactFinder finder{geometry::ConvexPolygon(scene.object), hand.polygons(),
                                contact::ContactOptions{scene.planner.contact_epsilon}};
  mechanics::HandObjectState start = [this] {
    const auto placed =
        mechanics::PlaceGrasp(hand, finder.object(), scene.start, scene.planner.contact_epsilon);
    EXPECT_TRUE(placed.ok());
    return placed.state;
  }();
};

// Replaying states[k..] from a replay's final_state continues that replay exactly (replay.h;
// the planner replays a start-tree path move by move on this). The heptagon-contact plan (116
// samples) replayed whole, and replayed in three pieces — each piece starting from where the
// previous piece's replay ended — give the same outcome, the same final configuration bit for
// bit and the same number of increments.
TEST(ReplayTest, ContinuingFromTheFinalStateIsTheWholeReplay) {
  const Fixture f("heptagon-contact");
  PlanOptions options;
  options.use_time_limit = false;
  const Plan plan = PlanScene(f.scene, options);
  ASSERT_EQ(plan.status, PlanStatus::kFound) << plan.message;
  ASSERT_GE(plan.trajectory.size(), 30u);
  const ReplayResult whole = ReplayPlan(f.scene, plan);
  ASSERT_EQ(whole.status, ReplayStatus::kReplays) << whole.message;
  std::vector<mechanics::HandObjectState> states;
  for (const TrajectorySample& s : plan.trajectory) states.push_back(s.state);
  const std::size_t cuts[] = {0, states.size() / 3, 2 * states.size() / 3, states.size() - 1};
  mechanics::HandObjectState from = states.front();
  long long steps = 0;
  for (int piece = 0; piece < 3; ++piece) {
    std::vector<mechanics::HandObjectState> part = {from};
    part.insert(part.end(), states.begin() + static_cast<std::ptrdiff_t>(cuts[piece] + 1),
                states.begin() + static_cast<std::ptrdiff_t>(cuts[piece + 1] + 1));
    const ReplayResult r = ReplayStates(f.hand, f.finder, f.scene.g_ext_W, part);
    ASSERT_EQ(r.status, ReplayStatus::kReplays) << "piece " << piece << ": " << r.message;
    steps += r.steps;
    from = r.final_state;
  }
  EXPECT_EQ(steps, whole.steps);
  EXPECT_EQ(from.joints_rad, whole.final_state.joints_rad);
  EXPECT_EQ(from.X_WO.translation().x, whole.final_state.X_WO.translation().x);
  EXPECT_EQ(from.X_WO.translation().y, whole.final_state.X_WO.translation().y);
  EXPECT_EQ(from.X_WO.angle_rad(), whole.final_state.X_WO.angle_rad());
}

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
  opened.X_WO = geometry::Pose2(opened.X_WO.translation() + geometry::Vec2{0.5, 0.0},
                                opened.X_WO.angle_rad());
  const ReplayResult r =
      ReplayStates(f.hand, f.finder, f.scene.g_ext_W, {f.start, f.start, opened});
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
    moved.X_WO = geometry::Pose2(moved.X_WO.translation() + geometry::Vec2{shift, 0.0},
                                 moved.X_WO.angle_rad());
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
  const mechanics::MotionResult pushed =
      mechanics::MoveFingers(f.hand, f.finder, f.scene.g_ext_W, f.start, target);
  ASSERT_EQ(pushed.outcome, mechanics::MotionOutcome::kReached) << pushed.message;
  const double slide = pushed.state.X_WO.translation().x - f.start.X_WO.translation().x;
  ASSERT_GT(slide, 10.0 * f.scene.planner.contact_epsilon);
  // The left finger back to its start angle, the right one staying open.
  mechanics::HandObjectState back = f.start;
  back.joints_rad[0] = pushed.state.joints_rad[0];
  const ReplayResult forward =
      ReplayStates(f.hand, f.finder, f.scene.g_ext_W, {f.start, pushed.state});
  EXPECT_EQ(forward.status, ReplayStatus::kReplays) << forward.message;
  const ReplayResult reversed =
      ReplayStates(f.hand, f.finder, f.scene.g_ext_W, {pushed.state, back});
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
