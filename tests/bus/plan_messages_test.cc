#include "regrasp/bus/plan_messages.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "regrasp/formats/plan_file.h"
#include "regrasp/plan_node_t.hpp"
#include "regrasp/plan_request_t.hpp"
#include "regrasp/plan_status_t.hpp"
#include "regrasp/trajectory_t.hpp"

namespace regrasp::bus {
namespace {

template <class T>
T Decode(const InMemoryBus::Message& m) {
  T out;
  EXPECT_EQ(out.decode(m.bytes.data(), 0, static_cast<int>(m.bytes.size())),
            static_cast<int>(m.bytes.size()));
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
  s.grasp = mechanics::GraspCondition::kFormClosure;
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
  plan.path = {
      {planner::SceneEnd::kStart, 0, "P0:ee(e1)", mechanics::GraspCondition::kFormClosure},
      {planner::SceneEnd::kGoal, 3, "P0:ee(e1)", mechanics::GraspCondition::kForceClosure}};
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
  EXPECT_EQ(Decode<::regrasp::plan_status_t>(bus.messages()[0]).state,
            ::regrasp::plan_status_t::STATE_BUDGET);
  plan.status = planner::PlanStatus::kExhausted;
  pub.Finish(plan);
  EXPECT_EQ(Decode<::regrasp::plan_status_t>(bus.messages()[1]).state,
            ::regrasp::plan_status_t::STATE_EXHAUSTED);
}

// ---- PlanAssembler ------------------------------------------------------------------------

template <class T>
std::vector<std::uint8_t> EncodeMessage(const T& msg) {
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(msg.getEncodedSize()));
  EXPECT_EQ(msg.encode(bytes.data(), 0, static_cast<int>(bytes.size())),
            static_cast<int>(bytes.size()));
  return bytes;
}

contact::Contact MakeContact(int polygon, contact::ContactKind kind, int object_feature,
                             int hand_feature, geometry::Vec2 p, geometry::Vec2 n, double gap) {
  contact::Contact c;
  c.hand_polygon = polygon;
  c.kind = kind;
  c.object_feature = object_feature;
  c.hand_feature = hand_feature;
  c.p_WC = p;
  c.n_C_W = n;
  c.gap = gap;  // does not travel; plan.json does not show it either
  return c;
}

// A found plan with both contact kinds, a contact only in the middle sample, an object angle
// that needs wrapping, numbers that do not print exactly in few digits and a path from both trees.
planner::Plan FoundPlan(const std::string& scene) {
  using contact::ContactKind;
  planner::Plan plan;
  plan.scene = scene;
  plan.status = planner::PlanStatus::kFound;
  plan.message = "found: trees met at start node 3, goal node 2";
  plan.stats = {41, 37, 2, 5321, 0.012345678901234567};
  plan.path = {{planner::SceneEnd::kStart, 0, "P0:ee(e1) | P1:ev(e3,v1)",
                mechanics::GraspCondition::kFormClosure},
               {planner::SceneEnd::kStart, 3, "P0:ee(e1) | P2:ve(v5,e0)",
                mechanics::GraspCondition::kForceClosure},
               {planner::SceneEnd::kGoal, 0, "P0:ee(e2) | P1:ev(e3,v1)",
                mechanics::GraspCondition::kFormClosure}};
  const contact::Contact a =
      MakeContact(0, ContactKind::kVertexEdge, 1, 2, {-11.0, 0.0}, {0.0, 1.0}, 1e-9);
  const contact::Contact b =
      MakeContact(1, ContactKind::kEdgeVertex, 3, 1, {20.5, 0.1 + 0.2}, {-0.6, -0.8}, -2e-10);
  const contact::Contact c =
      MakeContact(2, ContactKind::kVertexEdge, 5, 0, {-18.0, 9.5}, {0.8, 0.6}, 0.0);
  for (int i = 0; i < 3; ++i) {
    planner::TrajectorySample s;
    s.t_s = 0.1 * i;
    s.grasp =
        i == 1 ? mechanics::GraspCondition::kForceClosure : mechanics::GraspCondition::kFormClosure;
    s.state.joints_rad = {2.5 + i / 3.0, 0.75, -1.0 / 7.0};
    s.state.X_WO =
        geometry::Pose2(geometry::Vec2{0.1 * i, 19.75 + 1.0 / 3.0}, 0.5 + 2 * geometry::kPi * i);
    s.contacts = {b, a};
    s.forces = {0.25 + i, 1.0 / 3.0};
    if (i == 1) {
      s.contacts.push_back(c);
      s.forces.push_back(0.0);
    }
    plan.trajectory.push_back(s);
  }
  // The planner's stats.joint_path_rad: the Euclidean norms of the joint changes, summed in order.
  for (std::size_t i = 1; i < plan.trajectory.size(); ++i) {
    double sq = 0.0;
    for (std::size_t k = 0; k < 3; ++k) {
      const double d =
          plan.trajectory[i].state.joints_rad[k] - plan.trajectory[i - 1].state.joints_rad[k];
      sq += d * d;
    }
    plan.stats.joint_path_rad += std::sqrt(sq);
  }
  plan.stats.method = "thesis";
  return plan;
}

// `plan` as the broadcast carries it: plan_status_t has no method, so it comes back "".
planner::Plan OverLcm(planner::Plan plan) {
  plan.stats.method.clear();
  return plan;
}

planner::CfNode MakeNode(int id, int parent) {
  planner::CfNode node;
  node.id = id;
  node.parent = parent;
  node.row = parent < 0 ? 0 : 1;
  node.grasp = mechanics::GraspCondition::kFormClosure;
  node.move = parent < 0 ? "root" : "spoke 1";
  node.state.joints_rad = {1.0, 2.0, 3.0};
  return node;
}

// Publishes `start` + `goal` nodes and then `plan` under `request_id`, as `regrasp plan` does.
void PublishPlan(MessageBus& bus, const Channels& channels, const std::string& request_id,
                 const planner::Plan& plan, int start_nodes, int goal_nodes) {
  PlanPublisher pub(bus, channels, request_id);
  for (int i = 0; i < start_nodes; ++i) pub.Node(0, MakeNode(i, i - 1));
  for (int i = 0; i < goal_nodes; ++i) pub.Node(1, MakeNode(i, i - 1));
  pub.Finish(plan);
}

PlanAssembler FeedAll(const InMemoryBus& bus, const Channels& channels = {}) {
  PlanAssembler assembler(channels);
  for (const BusMessage& m : bus.messages()) EXPECT_TRUE(assembler.Add(m)) << m.channel;
  return assembler;
}

// A found plan sent by PlanPublisher comes back whole: PlanJson and TrajectoryCsv of the
// assembled plan equal those of the original, byte for byte (wall_time_s included, as elapsed_s;
// joint_path_rad recomputed from the samples, the same double), apart from stats.method, which
// the messages do not carry: it comes back "".
TEST(PlanAssemblerTest, FoundPlanRoundTrip) {
  InMemoryBus bus;
  const Channels channels{"lab"};
  const planner::Plan original = FoundPlan("heptagon-1-to-2");
  PublishPlan(bus, channels, "heptagon-1-to-2", original, 4, 3);
  const PlanAssembler assembler = FeedAll(bus, channels);
  EXPECT_EQ(assembler.RequestIds(), std::vector<std::string>{"heptagon-1-to-2"});
  EXPECT_TRUE(assembler.Finished("heptagon-1-to-2"));
  const auto plan = assembler.AssembledPlan("heptagon-1-to-2");
  ASSERT_TRUE(plan.has_value());
  EXPECT_EQ(formats::PlanJson(*plan), formats::PlanJson(OverLcm(original)));
  EXPECT_EQ(formats::TrajectoryCsv(*plan), formats::TrajectoryCsv(original));
  EXPECT_NE(formats::PlanJson(original).find("\"wall_time_s\": 0.012345678901234567"),
            std::string::npos);
  EXPECT_GT(original.stats.joint_path_rad, 0.0);
  EXPECT_EQ(plan->stats.joint_path_rad, original.stats.joint_path_rad);
  EXPECT_EQ(plan->stats.method, "");
  const auto progress = assembler.Progress("heptagon-1-to-2");
  ASSERT_TRUE(progress.has_value());
  EXPECT_EQ(progress->nodes_start_tree, 4);
  EXPECT_EQ(progress->nodes_goal_tree, 3);
  EXPECT_TRUE(progress->trajectory);
  EXPECT_EQ(progress->state, RequestState::kFound);
  EXPECT_EQ(progress->missing(), 41 - 4 + 37 - 3);  // the stats claim more nodes than were sent
  EXPECT_EQ(assembler.undecodable(), 0);
}

// Exhausted and budget plans come back without path or trajectory; the scene name is the
// request id unless the request's scene_yaml named it.
TEST(PlanAssemblerTest, UnfoundPlansRoundTrip) {
  for (const planner::PlanStatus status :
       {planner::PlanStatus::kExhausted, planner::PlanStatus::kBudget}) {
    planner::Plan original;
    original.scene = "square";
    original.status = status;
    original.message = "budget: max_nodes 20 reached in the start tree";
    original.stats = {20, 5, 0, 77, 1.5};
    InMemoryBus bus;
    PublishPlan(bus, {}, "square", original, 20, 5);
    const PlanAssembler assembler = FeedAll(bus);
    const auto plan = assembler.AssembledPlan("square");
    ASSERT_TRUE(plan.has_value());
    EXPECT_EQ(formats::PlanJson(*plan), formats::PlanJson(OverLcm(original)));
    EXPECT_EQ(assembler.Progress("square")->missing(), 0);

    InMemoryBus daemon_bus;
    ::regrasp::plan_request_t request{};
    request.request_id = "job-7";
    request.scene_yaml = "format: regrasp.scene/1\nname: square\nhand: {}\n";
    daemon_bus.Publish(Channels{}.PlanRequest(), EncodeMessage(request), 1);
    PublishPlan(daemon_bus, {}, "job-7", original, 20, 5);
    const auto from_daemon = FeedAll(daemon_bus).AssembledPlan("job-7");
    ASSERT_TRUE(from_daemon.has_value());
    EXPECT_EQ(formats::PlanJson(*from_daemon), formats::PlanJson(OverLcm(original)));
  }
}

// Error and cancelled requests are finished but have no plan; Progress keeps state and message.
// Queued and running are not final.
TEST(PlanAssemblerTest, ErrorAndCancelledHaveNoPlan) {
  InMemoryBus bus;
  const auto status = [&bus](const std::string& id, std::int8_t state, const std::string& message) {
    ::regrasp::plan_status_t st{};
    st.request_id = id;
    st.state = state;
    st.message = message;
    bus.Publish(Channels{}.PlanStatus(), EncodeMessage(st), 5);
  };
  status("a", ::regrasp::plan_status_t::STATE_QUEUED, "queued");
  status("a", ::regrasp::plan_status_t::STATE_RUNNING, "running");
  status("b", ::regrasp::plan_status_t::STATE_QUEUED, "queued");
  PlanAssembler assembler = FeedAll(bus);
  EXPECT_FALSE(assembler.Finished("a"));
  EXPECT_EQ(assembler.Progress("a")->state, RequestState::kRunning);
  EXPECT_FALSE(assembler.AssembledPlan("a").has_value());
  EXPECT_TRUE(assembler.TakeNewlyFinished().empty());
  status("a", ::regrasp::plan_status_t::STATE_ERROR, "scene_yaml:3:1: hand: missing key");
  status("b", ::regrasp::plan_status_t::STATE_CANCELLED, "cancelled");
  for (std::size_t i = 3; i < bus.messages().size(); ++i)
    EXPECT_TRUE(assembler.Add(bus.messages()[i]));
  EXPECT_TRUE(assembler.Finished("a"));
  EXPECT_TRUE(assembler.Finished("b"));
  EXPECT_FALSE(assembler.AssembledPlan("a").has_value());
  EXPECT_FALSE(assembler.AssembledPlan("b").has_value());
  EXPECT_EQ(assembler.Progress("a")->state, RequestState::kError);
  EXPECT_EQ(assembler.Progress("a")->message, "scene_yaml:3:1: hand: missing key");
  EXPECT_EQ(assembler.Progress("b")->state, RequestState::kCancelled);
  EXPECT_EQ(assembler.TakeNewlyFinished(), (std::vector<std::string>{"a", "b"}));
  EXPECT_TRUE(assembler.TakeNewlyFinished().empty());
  EXPECT_FALSE(assembler.Finished("nobody"));
  EXPECT_FALSE(assembler.Progress("nobody").has_value());
  EXPECT_EQ(ToString(RequestState::kCancelled), "cancelled");
}

// plan_status_t.state values map to RequestState by the STATE_* constants (checked one by one
// against the generated type), and values outside them to nothing.
TEST(RequestStateTest, FromTheLcmStateConstants) {
  using S = ::regrasp::plan_status_t;
  const std::pair<std::int8_t, RequestState> expected[] = {
      {S::STATE_QUEUED, RequestState::kQueued},
      {S::STATE_RUNNING, RequestState::kRunning},
      {S::STATE_FOUND, RequestState::kFound},
      {S::STATE_EXHAUSTED, RequestState::kExhausted},
      {S::STATE_BUDGET, RequestState::kBudget},
      {S::STATE_ERROR, RequestState::kError},
      {S::STATE_CANCELLED, RequestState::kCancelled},
      {S::STATE_REFUSED_DUPLICATE, RequestState::kRefusedDuplicate}};
  for (const auto& [lcm, state] : expected) EXPECT_EQ(RequestStateOf(lcm), state) << int(lcm);
  EXPECT_FALSE(RequestStateOf(static_cast<std::int8_t>(S::STATE_QUEUED - 1)).has_value());
  EXPECT_FALSE(
      RequestStateOf(static_cast<std::int8_t>(S::STATE_REFUSED_DUPLICATE + 1)).has_value());
  EXPECT_EQ(S::STATE_REFUSED_DUPLICATE, 7);
  EXPECT_EQ(ToString(RequestState::kRefusedDuplicate), "refused_duplicate");
  EXPECT_FALSE(IsFinal(RequestState::kRefusedDuplicate));
}

// A refused_duplicate status answers someone else's second request with the id: the logger's
// assembler keeps the first request open (state running, not finished, not newly finished) and
// files it at its own final status with its plan's counts. (Before, the duplicate's `error`
// closed the request and its later messages were counted late.)
TEST(PlanAssemblerTest, ARefusedDuplicateLeavesTheRequestOpen) {
  InMemoryBus bus;
  const auto status = [&bus](std::int8_t state, const std::string& message, int nodes) {
    ::regrasp::plan_status_t st{};
    st.request_id = "a";
    st.state = state;
    st.message = message;
    st.nodes_start_tree = nodes;
    bus.Publish(Channels{}.PlanStatus(), EncodeMessage(st), 5);
  };
  status(::regrasp::plan_status_t::STATE_QUEUED, "queued", 0);
  status(::regrasp::plan_status_t::STATE_RUNNING, "running", 0);
  status(::regrasp::plan_status_t::STATE_REFUSED_DUPLICATE, "refused: ...", 0);
  PlanAssembler assembler = FeedAll(bus);
  EXPECT_FALSE(assembler.Finished("a"));
  EXPECT_EQ(assembler.Progress("a")->state, RequestState::kRunning);
  EXPECT_EQ(assembler.Progress("a")->message, "running");
  EXPECT_TRUE(assembler.TakeNewlyFinished().empty());
  status(::regrasp::plan_status_t::STATE_EXHAUSTED, "neither tree can grow", 4);
  EXPECT_TRUE(assembler.Add(bus.messages().back()));
  EXPECT_EQ(assembler.TakeNewlyFinished(), (std::vector<std::string>{"a"}));
  EXPECT_EQ(assembler.Progress("a")->state, RequestState::kExhausted);
  ASSERT_TRUE(assembler.AssembledPlan("a").has_value());
  EXPECT_EQ(assembler.AssembledPlan("a")->stats.nodes_start_tree, 4);
  EXPECT_EQ(assembler.late(), 0);
}

// The client's rule: a first status of refused_duplicate is its own refusal; after any other
// first status, refused_duplicate is someone else's and the answer is the final status.
TEST(RequestFollowerTest, AFirstRefusedDuplicateIsTheAnswer) {
  RequestFollower sender;
  EXPECT_TRUE(sender.Add(RequestState::kRefusedDuplicate));
  EXPECT_EQ(sender.answer(), RequestState::kRefusedDuplicate);
  EXPECT_TRUE(sender.Add(RequestState::kFound));  // the first request's: not this client's
  EXPECT_EQ(sender.answer(), RequestState::kRefusedDuplicate);

  RequestFollower original;
  EXPECT_FALSE(original.Add(RequestState::kQueued));
  EXPECT_FALSE(original.Add(RequestState::kRefusedDuplicate));
  EXPECT_FALSE(original.Add(RequestState::kRunning));
  EXPECT_FALSE(original.Add(RequestState::kRefusedDuplicate));
  EXPECT_FALSE(original.answer().has_value());
  EXPECT_TRUE(original.Add(RequestState::kExhausted));
  EXPECT_EQ(original.answer(), RequestState::kExhausted);
  EXPECT_TRUE(original.Add(RequestState::kError));  // later statuses change nothing
  EXPECT_EQ(original.answer(), RequestState::kExhausted);

  RequestFollower refused;  // an error (bad request) as the first status is the answer too
  EXPECT_TRUE(refused.Add(RequestState::kError));
  EXPECT_EQ(refused.answer(), RequestState::kError);
}

// Bytes on a plan channel that do not decode (garbage, truncated, another type's bytes, a huge
// array count, trailing bytes, values a plan cannot hold) are counted and dropped, never thrown.
TEST(PlanAssemblerTest, UndecodableBytesAreCounted) {
  const Channels ch;
  InMemoryBus bus;
  PublishPlan(bus, ch, "r", FoundPlan("r"), 1, 1);
  const std::vector<std::uint8_t> node = bus.messages()[0].bytes;
  const std::vector<std::uint8_t> trajectory = bus.messages()[2].bytes;
  const std::vector<std::uint8_t> status = bus.messages()[3].bytes;
  ASSERT_EQ(bus.messages()[2].channel, ch.PlanTrajectory());

  std::vector<std::vector<std::uint8_t>> bad_nodes = {{}, {1, 2, 3}, status};
  bad_nodes.push_back(std::vector<std::uint8_t>(node.begin(), node.end() - 1));  // truncated
  std::vector<std::uint8_t> trailing = node;
  trailing.push_back(0);
  bad_nodes.push_back(trailing);
  {
    // num_joints sits just before the 3 joints and the pose (6 doubles): make it 2^31 - 1.
    std::vector<std::uint8_t> huge = node;
    const std::size_t at = huge.size() - 6 * 8 - 4;
    ASSERT_EQ(huge[at + 3], 3);
    huge[at] = 0x7f, huge[at + 1] = 0xff, huge[at + 2] = 0xff, huge[at + 3] = 0xff;
    bad_nodes.push_back(huge);
    huge[at] = 0xff;  // negative
    bad_nodes.push_back(huge);
  }
  {
    ::regrasp::plan_node_t m{};
    m.request_id = "r";
    m.tree = 7;  // no such tree
    bad_nodes.push_back(EncodeMessage(m));
  }
  PlanAssembler assembler(ch);
  for (const auto& bytes : bad_nodes) EXPECT_FALSE(assembler.Add({ch.PlanNode(), bytes, 1}));
  EXPECT_EQ(assembler.undecodable(), static_cast<long long>(bad_nodes.size()));

  // A trajectory with a NaN force, one with a contact listed twice, one cut short.
  ::regrasp::trajectory_t t;
  ASSERT_EQ(t.decode(trajectory.data(), 0, static_cast<int>(trajectory.size())),
            static_cast<int>(trajectory.size()));
  ::regrasp::trajectory_t nan = t;
  nan.samples[1].contacts[0].force = std::numeric_limits<double>::quiet_NaN();
  ::regrasp::trajectory_t twice = t;
  twice.samples[0].contacts[1] = twice.samples[0].contacts[0];
  // Finite joints whose path is infinite (a fuzz finding: the assembled plan's joint_path_rad
  // was inf, and writing its plan.json an internal error).
  ::regrasp::trajectory_t far = t;
  far.samples[0].joints_rad[0] = 1e308;
  far.samples[1].joints_rad[0] = -1e308;
  const long long before = assembler.undecodable();
  EXPECT_FALSE(assembler.Add({ch.PlanTrajectory(), EncodeMessage(nan), 1}));
  EXPECT_FALSE(assembler.Add({ch.PlanTrajectory(), EncodeMessage(twice), 1}));
  EXPECT_FALSE(assembler.Add({ch.PlanTrajectory(), EncodeMessage(far), 1}));
  const std::vector<std::uint8_t> cut(trajectory.begin(), trajectory.begin() + 40);
  EXPECT_FALSE(assembler.Add({ch.PlanTrajectory(), cut, 1}));
  ::regrasp::plan_status_t st;
  ASSERT_GT(st.decode(status.data(), 0, static_cast<int>(status.size())), 0);
  st.state = 42;
  EXPECT_FALSE(assembler.Add({ch.PlanStatus(), EncodeMessage(st), 1}));
  EXPECT_FALSE(assembler.Add({ch.PlanRequest(), {0xff, 0xff}, 1}));
  EXPECT_EQ(assembler.undecodable(), before + 6);
  EXPECT_TRUE(assembler.RequestIds().empty());

  // The good messages still assemble afterwards.
  for (const BusMessage& m : bus.messages()) EXPECT_TRUE(assembler.Add(m));
  ASSERT_TRUE(assembler.AssembledPlan("r").has_value());
  EXPECT_EQ(formats::PlanJson(*assembler.AssembledPlan("r")),
            formats::PlanJson(OverLcm(FoundPlan("r"))));
}

// Messages on other channels (cancel, heartbeat, another suffix, anything else) are ignored:
// not counted as undecodable, no request appears.
TEST(PlanAssemblerTest, UnknownChannelsAreIgnored) {
  InMemoryBus bus;
  PublishPlan(bus, Channels{"other"}, "r", FoundPlan("r"), 2, 2);
  PlanAssembler assembler(Channels{"mine"});
  for (const BusMessage& m : bus.messages()) EXPECT_FALSE(assembler.Add(m));
  EXPECT_FALSE(assembler.Add({"REGRASP_PLAN_NODE", bus.messages()[0].bytes, 1}));  // no suffix
  EXPECT_FALSE(assembler.Add({Channels{"mine"}.Heartbeat(), {1, 2, 3}, 1}));
  EXPECT_FALSE(assembler.Add({Channels{"mine"}.PlanCancel(), {1, 2, 3}, 1}));
  EXPECT_FALSE(assembler.Add({"SOMETHING_ELSE", {}, 1}));
  EXPECT_EQ(assembler.undecodable(), 0);
  EXPECT_TRUE(assembler.RequestIds().empty());
}

// Two requests whose messages interleave are kept apart, and listed in first-seen order.
TEST(PlanAssemblerTest, InterleavedRequestsKeptApart) {
  InMemoryBus bus;
  const Channels ch;
  PlanPublisher p1(bus, ch, "one");
  PlanPublisher p2(bus, ch, "two");
  planner::Plan plan1 = FoundPlan("scene-one");
  plan1.stats.nodes_start_tree = 3, plan1.stats.nodes_goal_tree = 1;
  planner::Plan plan2;
  plan2.scene = "two";
  plan2.status = planner::PlanStatus::kExhausted;
  plan2.message = "exhausted: both trees stopped growing";
  plan2.stats = {2, 2, 0, 10, 0.25};
  p2.Node(0, MakeNode(0, -1));
  p1.Node(0, MakeNode(0, -1));
  p1.Node(1, MakeNode(0, -1));
  p2.Node(1, MakeNode(0, -1));
  p1.Node(0, MakeNode(1, 0));
  p2.Node(0, MakeNode(1, 0));
  p1.Node(0, MakeNode(2, 1));
  p2.Node(1, MakeNode(1, 0));
  p2.Finish(plan2);
  p1.Finish(plan1);
  PlanAssembler assembler = FeedAll(bus);
  EXPECT_EQ(assembler.RequestIds(), (std::vector<std::string>{"two", "one"}));
  EXPECT_EQ(assembler.TakeNewlyFinished(), (std::vector<std::string>{"two", "one"}));
  EXPECT_EQ(formats::PlanJson(*assembler.AssembledPlan("one")), formats::PlanJson(OverLcm(plan1)));
  EXPECT_EQ(formats::PlanJson(*assembler.AssembledPlan("two")), formats::PlanJson(OverLcm(plan2)));
  EXPECT_EQ(assembler.Progress("one")->nodes_start_tree, 3);
  EXPECT_EQ(assembler.Progress("one")->nodes_goal_tree, 1);
  EXPECT_EQ(assembler.Progress("two")->nodes_start_tree, 2);
  EXPECT_EQ(assembler.Progress("two")->nodes_goal_tree, 2);
  EXPECT_EQ(assembler.Progress("one")->missing(), 0);
  EXPECT_EQ(assembler.Progress("two")->missing(), 0);
  assembler.Forget("two");
  EXPECT_EQ(assembler.RequestIds(), std::vector<std::string>{"one"});
  EXPECT_FALSE(assembler.Progress("two").has_value());
}

// The first final status closes a request: a later status (e.g. a daemon's "duplicate request
// id" error) and later nodes are counted as late and change nothing.
TEST(PlanAssemblerTest, LateMessagesAreIgnored) {
  InMemoryBus bus;
  const planner::Plan original = FoundPlan("r");
  PublishPlan(bus, {}, "r", original, 1, 0);
  ::regrasp::plan_status_t error{};
  error.request_id = "r";
  error.state = ::regrasp::plan_status_t::STATE_ERROR;
  error.message = "duplicate request id";
  bus.Publish(Channels{}.PlanStatus(), EncodeMessage(error), 9);
  PlanPublisher(bus, {}, "r").Node(0, MakeNode(5, 0));
  PlanAssembler assembler = FeedAll(bus);
  EXPECT_EQ(assembler.late(), 2);
  EXPECT_EQ(assembler.Progress("r")->state, RequestState::kFound);
  EXPECT_EQ(assembler.Progress("r")->nodes_start_tree, 1);
  EXPECT_EQ(formats::PlanJson(*assembler.AssembledPlan("r")), formats::PlanJson(OverLcm(original)));
  EXPECT_EQ(assembler.TakeNewlyFinished(), std::vector<std::string>{"r"});
}

// A found status whose trajectory never arrived gives no plan, and counts it as missing.
TEST(PlanAssemblerTest, FoundWithoutTrajectoryIsIncomplete) {
  InMemoryBus bus;
  planner::Plan original = FoundPlan("r");
  original.stats.nodes_start_tree = 2, original.stats.nodes_goal_tree = 1;
  PublishPlan(bus, {}, "r", original, 2, 1);
  PlanAssembler assembler;
  for (const BusMessage& m : bus.messages()) {
    if (m.channel == Channels{}.PlanTrajectory()) continue;
    EXPECT_TRUE(assembler.Add(m));
  }
  EXPECT_TRUE(assembler.Finished("r"));
  EXPECT_FALSE(assembler.AssembledPlan("r").has_value());
  EXPECT_FALSE(assembler.Progress("r")->trajectory);
  EXPECT_EQ(assembler.Progress("r")->missing(), 1);
}

}  // namespace
}  // namespace regrasp::bus
