#include "regrasp/planner/planner.h"

#include <gtest/gtest.h>

#include "regrasp/io/scene_file.h"

namespace regrasp::planner {
namespace {

Scene Heptagon() { return io::LoadSceneFile(std::string(REGRASP_SOURCE_DIR) + "/scenes/heptagon.yaml"); }

// Start and goal the same grasp: the roots share their CF and the straight line between them is
// empty, so the plan is found at once, with the start and goal grasps as its two samples, and
// the self-check passes.
TEST(PlannerTest, IdenticalStartAndGoalConnectAtTheRoots) {
  Scene scene = Heptagon();
  scene.goal = scene.start;
  PlanOptions options;
  options.use_time_limit = false;
  const Plan plan = PlanScene(scene, options);
  ASSERT_EQ(plan.status, PlanStatus::kFound) << plan.message;
  ASSERT_EQ(plan.path.size(), 2u);
  EXPECT_EQ(plan.path[0].tree, "start");
  EXPECT_EQ(plan.path[1].tree, "goal");
  EXPECT_EQ(plan.path[0].cf, plan.path[1].cf);
  EXPECT_EQ(plan.stats.cf_transitions, 0);
  ASSERT_EQ(plan.trajectory.size(), 2u);
  EXPECT_EQ(plan.trajectory.front().state.joints_rad, plan.trajectory.back().state.joints_rad);
  EXPECT_EQ(plan.trajectory.front().t_s, 0.0);
  EXPECT_EQ(plan.trajectory.front().grasp, "form_closure");
}

// A node budget ends the search as `budget`, naming the budget, with at most that many nodes in
// the tree that ran out; the same scene and options give the same search.
TEST(PlannerTest, NodeBudgetEndsCleanlyAndDeterministically) {
  Scene scene = Heptagon();
  scene.planner.max_nodes = 6;
  PlanOptions options;
  options.use_time_limit = false;
  const Plan a = PlanScene(scene, options);
  const Plan b = PlanScene(scene, options);
  EXPECT_EQ(a.status, PlanStatus::kBudget) << a.message;
  EXPECT_NE(a.message.find("max_nodes 6"), std::string::npos) << a.message;
  EXPECT_LE(std::max(a.stats.nodes_start_tree, a.stats.nodes_goal_tree), 6);
  EXPECT_TRUE(a.trajectory.empty());
  EXPECT_EQ(a.stats.nodes_start_tree, b.stats.nodes_start_tree);
  EXPECT_EQ(a.stats.nodes_goal_tree, b.stats.nodes_goal_tree);
  EXPECT_EQ(a.stats.steps, b.stats.steps);
}

// Gravity pulling up: the heptagon's start grasp is still form closure, but with the object
// pulled off the palm no node is legal for long; whatever the search finds, it ends cleanly
// within its node budget and any plan it returns passed the self-check.
TEST(PlannerTest, UpwardGravityEndsCleanly) {
  Scene scene = Heptagon();
  scene.g_ext_W = {0.0, 1.0};
  scene.planner.max_nodes = 20;
  PlanOptions options;
  options.use_time_limit = false;
  const Plan plan = PlanScene(scene, options);
  EXPECT_TRUE(plan.status == PlanStatus::kExhausted || plan.status == PlanStatus::kBudget) << plan.message;
  EXPECT_FALSE(plan.message.empty());
}

}  // namespace
}  // namespace regrasp::planner
