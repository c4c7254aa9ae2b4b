#include "regrasp/io/report.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace regrasp::io {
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
  g.grasp = "force_closure";
  g.cf = contact::ContactFormation::FromContacts(g.contacts, 7, std::vector<int>{4, 4, 4});
  r.start = g;
  r.goal = g;
  r.goal.grasp = "form_closure";
  return r;
}

// The JSON has formats.md §2's layout and values, angles wrapped to (-pi, pi] and doubles that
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

}  // namespace
}  // namespace regrasp::io
