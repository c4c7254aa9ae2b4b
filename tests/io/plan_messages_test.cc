#include "regrasp/io/plan_messages.h"

#include <gtest/gtest.h>

#include "regrasp/plan_node_t.hpp"
#include "regrasp/plan_status_t.hpp"
#include "regrasp/trajectory_t.hpp"

namespace regrasp::io {
namespace {

template <class T>
T Decode(const InMemoryBus::Message& m) {
  T out;
  EXPECT_EQ(out.decode(m.bytes.data(), 0, static_cast<int>(m.bytes.size())), static_cast<int>(m.bytes.size()));
  return out;
}

// A node becomes a plan_node_t with every field as given (decoded back from the bytes).
TEST(PlanMessagesTest, NodeFields) {
  InMemoryBus bus;
  PlanPublisher pub(bus, Channels{"x"}, "req-1");
  planner::CfNode node;
  node.id = 4;
  node.parent = 2;
  node.row = 3;
  node.grasp = mechanics::GraspCondition::kForceClosure;
  node.move = "spoke 7";
  node.state.joints_rad = {1.25, -0.5};
  node.state.X_WO = geometry::Pose2(geometry::Vec2{1.5, 20.0}, 0.25 + 2 * geometry::kPi);
  pub.Node(1, node);
  ASSERT_EQ(bus.messages().size(), 1u);
  EXPECT_EQ(bus.messages()[0].channel, "REGRASP_PLAN_NODE_x");
  const auto m = Decode<::regrasp::plan_node_t>(bus.messages()[0]);
  EXPECT_EQ(m.request_id, "req-1");
  EXPECT_EQ(m.tree, ::regrasp::plan_node_t::TREE_GOAL);
  EXPECT_EQ(m.node_id, 4);
  EXPECT_EQ(m.parent_id, 2);
  EXPECT_EQ(m.row, 3);
  EXPECT_EQ(m.cf, "none");
  EXPECT_EQ(m.grasp, ::regrasp::plan_node_t::GRASP_FORCE_CLOSURE);
  EXPECT_EQ(m.move, "spoke 7");
  EXPECT_EQ(m.joints_rad, (std::vector<double>{1.25, -0.5}));
  EXPECT_DOUBLE_EQ(m.X_WO.x, 1.5);
  EXPECT_NEAR(m.X_WO.theta_rad, 0.25, 1e-14);
  EXPECT_GT(m.utime, 1'600'000'000'000'000LL);  // microseconds since the epoch, after 2020
  EXPECT_EQ(pub.nodes_published(), 1);
}

// A found plan gives its trajectory (samples, contacts, forces) and then a final status.
TEST(PlanMessagesTest, FinishFound) {
  InMemoryBus bus;
  PlanPublisher pub(bus, Channels{}, "r");
  planner::Plan plan;
  plan.status = planner::PlanStatus::kFound;
  plan.message = "found: here";
  plan.stats = {3, 4, 2, 99, 0.5};
  planner::TrajectorySample s;
  s.t_s = 0.75;
  s.grasp = "form_closure";
  s.state.joints_rad = {1.0, 2.0};
  contact::Contact c;
  c.hand_polygon = 2;
  c.kind = contact::ContactKind::kEdgeVertex;
  c.object_feature = 5;
  c.hand_feature = 1;
  c.p_WC = {3, 4};
  c.n_C_W = {0, 1};
  s.contacts = {c};
  s.forces = {0.3};
  plan.trajectory = {s, s};
  plan.scene = "sc";
  plan.path = {{"start", 0, "P0:ee(e1)", "form_closure"}, {"goal", 3, "P0:ee(e1)", "force_closure"}};
  pub.Finish(plan);
  ASSERT_EQ(bus.messages().size(), 2u);
  EXPECT_EQ(bus.messages()[0].channel, "REGRASP_PLAN_TRAJECTORY");
  const auto t = Decode<::regrasp::trajectory_t>(bus.messages()[0]);
  EXPECT_EQ(t.scene, "sc");
  ASSERT_EQ(t.num_path, 2);
  EXPECT_EQ(t.path[1].tree, ::regrasp::plan_node_t::TREE_GOAL);
  EXPECT_EQ(t.path[1].node_id, 3);
  EXPECT_EQ(t.path[1].grasp, ::regrasp::plan_node_t::GRASP_FORCE_CLOSURE);
  EXPECT_EQ(t.path[0].cf, "P0:ee(e1)");
  ASSERT_EQ(t.num_samples, 2);
  EXPECT_DOUBLE_EQ(t.samples[1].t_s, 0.75);
  EXPECT_EQ(t.samples[0].grasp, ::regrasp::plan_node_t::GRASP_FORM_CLOSURE);
  ASSERT_EQ(t.samples[0].num_contacts, 1);
  EXPECT_EQ(t.samples[0].contacts[0].kind, ::regrasp::contact_t::KIND_EDGE_VERTEX);
  EXPECT_EQ(t.samples[0].contacts[0].object_feature, 5);
  EXPECT_DOUBLE_EQ(t.samples[0].contacts[0].force, 0.3);
  EXPECT_DOUBLE_EQ(t.samples[0].contacts[0].p_WC[1], 4.0);
  const auto st = Decode<::regrasp::plan_status_t>(bus.messages()[1]);
  EXPECT_EQ(st.state, ::regrasp::plan_status_t::STATE_FOUND);
  EXPECT_EQ(st.message, "found: here");
  EXPECT_EQ(st.nodes_goal_tree, 4);
  EXPECT_EQ(st.steps, 99);
}

// A plan that ends without a trajectory sends only its status, with the matching state.
TEST(PlanMessagesTest, FinishBudgetSendsStatusOnly) {
  InMemoryBus bus;
  PlanPublisher pub(bus, Channels{}, "r");
  planner::Plan plan;
  plan.status = planner::PlanStatus::kBudget;
  pub.Finish(plan);
  ASSERT_EQ(bus.messages().size(), 1u);
  EXPECT_EQ(Decode<::regrasp::plan_status_t>(bus.messages()[0]).state, ::regrasp::plan_status_t::STATE_BUDGET);
  plan.status = planner::PlanStatus::kExhausted;
  pub.Finish(plan);
  EXPECT_EQ(Decode<::regrasp::plan_status_t>(bus.messages()[1]).state, ::regrasp::plan_status_t::STATE_EXHAUSTED);
}

}  // namespace
}  // namespace regrasp::io
