#include "regrasp/planner/scene.h"

#include <gtest/gtest.h>

namespace regrasp::planner {
namespace {

// PlannerOptions defaults are the thesis program's constants (SPOKES 12, 1.5 deg increment,
// LDIFF 0.005 deg, EPSILON 0.05) and docs/formats.md §1's budget defaults.
TEST(SceneTest, PlannerDefaultsAreThesisConstants) {
  const PlannerOptions o;
  EXPECT_EQ(o.spokes, 12);
  EXPECT_DOUBLE_EQ(o.contact_epsilon, 0.05);
  EXPECT_NEAR(o.step_rad, 1.5 * geometry::kPi / 180.0, 1e-15);
  EXPECT_NEAR(o.min_step_rad, 0.005 * geometry::kPi / 180.0, 1e-18);
  EXPECT_EQ(o.max_nodes, 20000);
  EXPECT_DOUBLE_EQ(o.time_limit_s, 30.0);
  EXPECT_NEAR(o.joint_speed_rad_s, 10.0 * geometry::kPi / 180.0, 1e-15);
}

// A default scene is the thesis set-up: unit gravity down, the thesis hand, edge 1 to edge 2.
TEST(SceneTest, DefaultSceneIsThesisSetup) {
  const Scene s;
  EXPECT_EQ(s.g_ext_W, (geometry::Vec2{0.0, -1.0}));
  ASSERT_EQ(s.hand.fingers.size(), 2u);
  EXPECT_EQ(s.hand.fingers[0].name, "right");
  EXPECT_EQ(s.hand.fingers[0].p_PoJ_P, (geometry::Vec2{35, 0}));
  EXPECT_EQ(s.hand.fingers[1].p_PoJ_P, (geometry::Vec2{-35, 0}));
  EXPECT_DOUBLE_EQ(s.hand.fingers[0].links[0].length, 60.0);
  EXPECT_EQ(s.start.palm_edge, 1);
  EXPECT_EQ(s.goal.palm_edge, 2);
}

// The two ends: their names (docs/formats.md), read back exactly, and the grasp each one is.
TEST(SceneTest, SceneEndsNameTheirGrasps) {
  EXPECT_EQ(ToString(SceneEnd::kStart), "start");
  EXPECT_EQ(ToString(SceneEnd::kGoal), "goal");
  EXPECT_EQ(ParseSceneEnd("start"), SceneEnd::kStart);
  EXPECT_EQ(ParseSceneEnd("goal"), SceneEnd::kGoal);
  EXPECT_EQ(ParseSceneEnd("Start"), std::nullopt);
  EXPECT_EQ(ParseSceneEnd("middle"), std::nullopt);
  Scene s;
  s.start = {3, 1.5};
  s.goal = {4, -2.0};
  EXPECT_EQ(&GraspAt(s, SceneEnd::kStart), &s.start);
  EXPECT_EQ(&GraspAt(s, SceneEnd::kGoal), &s.goal);
}

}  // namespace
}  // namespace regrasp::planner
