#include "regrasp/formats/report.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace regrasp::formats {
namespace {

planner::InspectReport HandMadeReport() {
  planner::InspectReport r;
  r.scene = "hand-made";
  planner::GraspReport g;
  g.state.joints_rad = {2.31, 0.83};
  g.state.X_WO = geometry::Pose2(geometry::Vec2{0.5, 19.8}, 0.45 + 2 * geometry::kPi);
  contact::Contact c;
  c.hand_polygon = 1;
  c.kind = contact::ContactKind::kEdgeVertex;
  c.object_feature = 4;
  c.hand_feature = 3;
  c.p_WC = {0.1 + 0.2, -7.25};  // 0.30000000000000004: must survive a round trip exactly
  c.n_C_W = {0.6, -0.8};
  g.contacts = {c};
  g.forces = {0.37};
  g.grasp = mechanics::GraspCondition::kForceClosure;
  g.cf = contact::ContactFormation::FromContacts(g.contacts, 7, std::vector<int>{4, 4, 4});
  r.start = g;
  r.goal = g;
  r.goal.grasp = mechanics::GraspCondition::kFormClosure;
  return r;
}

// The JSON has docs/formats.md §2's layout and values, angles wrapped to (-pi, pi] and doubles that
// parse back to the same bits.
TEST(ReportTest, InspectJsonLayoutAndValues) {
  const auto j = nlohmann::json::parse(InspectJson(HandMadeReport()));
  EXPECT_EQ(j["format"], "regrasp.inspect/1");
  EXPECT_EQ(j["scene"], "hand-made");
  const auto& s = j["grasps"]["start"];
  EXPECT_EQ(s["joints_rad"], (std::vector<double>{2.31, 0.83}));
  EXPECT_DOUBLE_EQ(s["object"]["x"].get<double>(), 0.5);
  EXPECT_NEAR(s["object"]["theta_rad"].get<double>(), 0.45, 1e-14);
  ASSERT_EQ(s["contacts"].size(), 1u);
  const auto& c = s["contacts"][0];
  EXPECT_EQ(c["hand_polygon"], 1);
  EXPECT_EQ(c["kind"], "edge_vertex");
  EXPECT_EQ(c["object_feature"], 4);
  EXPECT_EQ(c["hand_feature"], 3);
  EXPECT_EQ(c["point"][0].get<double>(), 0.1 + 0.2);
  EXPECT_EQ(c["normal"][1].get<double>(), -0.8);
  EXPECT_EQ(c["force"].get<double>(), 0.37);
  EXPECT_EQ(s["cf"], "P1:ev(e4,v3)");
  EXPECT_EQ(s["grasp"], "force_closure");
  EXPECT_EQ(j["grasps"]["goal"]["grasp"], "form_closure");
  // Key order is fixed, so the bytes are too.
  EXPECT_EQ(InspectJson(HandMadeReport()), InspectJson(HandMadeReport()));
  EXPECT_EQ(InspectJson(HandMadeReport()).back(), '\n');
}

// The text report shows degrees and each contact on its own line.
TEST(ReportTest, InspectTextShowsDegrees) {
  const std::string text = InspectText(HandMadeReport());
  EXPECT_NE(text.find("scene hand-made"), std::string::npos);
  EXPECT_NE(text.find("joints_deg:  132.3533, 47.5555"), std::string::npos) << text;
  EXPECT_NE(text.find("theta_deg 25.7831"), std::string::npos) << text;
  EXPECT_NE(text.find("P1  edge_vertex  object e4  hand v3"), std::string::npos) << text;
  EXPECT_NE(text.find("cf:          P1:ev(e4,v3)"), std::string::npos) << text;
}

// A found plan of `samples` samples (the replay report reads its scene, status and size only).
planner::Plan PlanOf(std::size_t samples) {
  planner::Plan plan;
  plan.scene = "hand-made";
  plan.status = samples > 0 ? planner::PlanStatus::kFound : planner::PlanStatus::kExhausted;
  plan.trajectory.resize(samples);
  return plan;
}

// The replay's one line: counts and errors when it replays (angles in degrees, 3 digits), the
// sample and what differed (without the replay's own "sample K: " prefix) when it does not.
TEST(ReportTest, ReplayText) {
  planner::ReplayResult ok;
  ok.steps = 400;
  ok.max_position_error = 1.23456e-7;
  ok.max_angle_error_rad = geometry::DegToRad(3e-6);
  EXPECT_EQ(ReplayText(PlanOf(41), ok),
            "replays: 41 samples, 400 increments, largest position error 1.23e-07, angle error "
            "3e-06 deg\n");
  ok.steps = 1;
  ok.max_position_error = 0.0;
  ok.max_angle_error_rad = 0.0;
  EXPECT_EQ(ReplayText(PlanOf(1), ok),
            "replays: 1 sample, 1 increment, largest position error 0, angle error 0 deg\n");

  planner::ReplayResult diverges;
  diverges.status = planner::ReplayStatus::kDiverges;
  diverges.sample = 5;
  diverges.message =
      "sample 5: the plan touches at object vertex 1 / hand polygon 0 edge 2, the replay does not";
  EXPECT_EQ(ReplayText(PlanOf(9), diverges),
            "diverges at sample 5: the plan touches at object vertex 1 / hand polygon 0 edge 2, "
            "the replay does not\n");
  planner::ReplayResult stalls = diverges;
  stalls.status = planner::ReplayStatus::kStalls;
  stalls.message = "the motion stops";  // no prefix: shown as it is
  EXPECT_EQ(ReplayText(PlanOf(9), stalls), "stalls at sample 5: the motion stops\n");

  EXPECT_EQ(ReplayText(PlanOf(0), planner::ReplayResult{}),
            "nothing to replay: the plan is exhausted (no trajectory)\n");
}

// regrasp.replay/1: keys in order, sample null when it replays, the angle error in degrees.
TEST(ReportTest, ReplayJson) {
  planner::ReplayResult r;
  r.status = planner::ReplayStatus::kDiverges;
  r.sample = 3;
  r.message = "sample 3: the replayed grasp is force_closure, the plan's form_closure";
  r.steps = 27;
  r.max_position_error = 0.1 + 0.2;
  r.max_angle_error_rad = 0.5;
  const std::string text = ReplayJson(PlanOf(4), r);
  EXPECT_EQ(text.back(), '\n');
  const auto j = nlohmann::ordered_json::parse(text);
  std::vector<std::string> keys;
  for (auto it = j.begin(); it != j.end(); ++it) keys.push_back(it.key());
  EXPECT_EQ(keys, (std::vector<std::string>{"format", "scene", "plan_status", "status", "sample",
                                            "message", "samples", "steps", "max_position_error",
                                            "max_angle_error_deg"}));
  EXPECT_EQ(j["format"], "regrasp.replay/1");
  EXPECT_EQ(j["scene"], "hand-made");
  EXPECT_EQ(j["plan_status"], "found");
  EXPECT_EQ(j["status"], "diverges");
  EXPECT_EQ(j["sample"], 3);
  EXPECT_EQ(j["message"], "the replayed grasp is force_closure, the plan's form_closure");
  EXPECT_EQ(j["samples"], 4);
  EXPECT_EQ(j["steps"], 27);
  EXPECT_EQ(j["max_position_error"].get<double>(), 0.1 + 0.2);
  EXPECT_EQ(j["max_angle_error_deg"].get<double>(), geometry::RadToDeg(0.5));

  const auto ok = nlohmann::ordered_json::parse(ReplayJson(PlanOf(4), planner::ReplayResult{}));
  EXPECT_EQ(ok["status"], "replays");
  EXPECT_TRUE(ok["sample"].is_null());
  EXPECT_EQ(ok["message"], "");
  const auto nothing =
      nlohmann::ordered_json::parse(ReplayJson(PlanOf(0), planner::ReplayResult{}));
  EXPECT_EQ(nothing["plan_status"], "exhausted");
  EXPECT_EQ(nothing["status"], "replays");
  EXPECT_EQ(nothing["samples"], 0);
  EXPECT_EQ(nothing["message"], "nothing to replay: the plan is exhausted (no trajectory)");
}

// The request summary is JSON whatever the request id holds: quotes, backslashes, a newline
// and bytes that are not UTF-8 (replaced by U+FFFD) — one line that parses back to the same
// fields, in the documented key order.
TEST(ReportTest, RequestSummaryJsonEscapesTheRequestId) {
  const std::string id = "a\"b\\c\nd";
  const std::string text = RequestSummaryJson({id, "found", 12, 7, 3, 19});
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n');
  EXPECT_EQ(text.find('\n'), text.size() - 1) << text;
  const nlohmann::ordered_json j = nlohmann::ordered_json::parse(text);
  EXPECT_EQ(j["format"], "regrasp.request-summary/1");
  EXPECT_EQ(j["request_id"], id);
  EXPECT_EQ(j["status"], "found");
  EXPECT_EQ(j["nodes_start_tree"], 12);
  EXPECT_EQ(j["nodes_goal_tree"], 7);
  EXPECT_EQ(j["cf_transitions"], 3);
  EXPECT_EQ(j["node_messages"], 19);
  std::vector<std::string> keys;
  for (const auto& [k, v] : j.items()) keys.push_back(k);
  EXPECT_EQ(keys, (std::vector<std::string>{"format", "request_id", "status", "nodes_start_tree",
                                            "nodes_goal_tree", "cf_transitions", "node_messages"}));
  const nlohmann::json bad =
      nlohmann::json::parse(RequestSummaryJson({"x\xff", "error", 0, 0, 0, 0}));
  EXPECT_EQ(bad["request_id"], "x\xef\xbf\xbd");
}

}  // namespace
}  // namespace regrasp::formats
