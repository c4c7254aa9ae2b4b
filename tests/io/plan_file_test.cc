#include "regrasp/io/plan_file.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "regrasp/geometry/check.h"
#include "regrasp/geometry/pose2.h"

namespace regrasp::io {
namespace {

namespace fs = std::filesystem;
using contact::Contact;
using contact::ContactKind;

Contact MakeContact(int polygon, ContactKind kind, int object_feature, int hand_feature, geometry::Vec2 p,
                    geometry::Vec2 n) {
  Contact c;
  c.hand_polygon = polygon;
  c.kind = kind;
  c.object_feature = object_feature;
  c.hand_feature = hand_feature;
  c.p_WC = p;
  c.n_C_W = n;
  return c;
}

// Three samples; contacts of both kinds, one contact appearing only in the middle sample and
// listed out of column order, an object angle that needs wrapping and values that do not print
// exactly in few digits.
planner::Plan HandMadePlan() {
  planner::Plan plan;
  plan.scene = "hand-made";
  plan.status = planner::PlanStatus::kFound;
  plan.message = "found: trees met at start node 3, goal node 2";
  plan.stats = {41, 37, 2, 5321, 0.012};
  plan.path = {{"start", 0, "P0:ee(e1) | P1:ev(e3,v1)", "form_closure"},
               {"start", 3, "P0:ee(e1) | P2:ve(v5,e0)", "force_closure"},
               {"goal", 0, "P0:ee(e2) | P1:ev(e3,v1)", "form_closure"}};

  const Contact palm_a = MakeContact(0, ContactKind::kVertexEdge, 1, 2, {-11.0, 0.0}, {0.0, 1.0});
  const Contact palm_b = MakeContact(0, ContactKind::kVertexEdge, 2, 2, {0.1 + 0.2, 0.0}, {0.0, 1.0});
  const Contact right = MakeContact(1, ContactKind::kEdgeVertex, 3, 1, {20.5, 12.25}, {-0.6, -0.8});
  const Contact left = MakeContact(2, ContactKind::kVertexEdge, 5, 0, {-18.0, 9.5}, {0.8, 0.6});

  planner::TrajectorySample s0;
  s0.t_s = 0.0;
  s0.state.joints_rad = {2.5, 0.75};
  s0.state.X_WO = geometry::Pose2(geometry::Vec2{0.0, 19.75}, 0.5);
  s0.grasp = "form_closure";
  s0.contacts = {palm_a, palm_b, right};
  s0.forces = {0.25, 0.5, 0.125};

  planner::TrajectorySample s1 = s0;
  s1.t_s = 1.0 / 3.0;
  s1.state.joints_rad = {2.5 + 1.0 / 3.0, 0.75};
  s1.state.X_WO = geometry::Pose2(geometry::Vec2{0.5, 19.75}, 0.45 + 2 * geometry::kPi);
  s1.grasp = "force_closure";
  s1.contacts = {left, palm_b, palm_a};  // not in column order
  s1.forces = {0.375, 0.0, 1.0 / 3.0};

  planner::TrajectorySample s2 = s0;
  s2.t_s = 0.75;
  s2.state.X_WO = geometry::Pose2(geometry::Vec2{0.0, 19.75}, 1.5 * geometry::kPi);
  plan.trajectory = {s0, s1, s2};
  return plan;
}

std::string G17(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void WriteFile(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

std::set<std::string> Listing(const fs::path& dir) {
  std::set<std::string> names;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

std::vector<std::string> Keys(const nlohmann::ordered_json& j) {
  std::vector<std::string> keys;
  for (auto it = j.begin(); it != j.end(); ++it) keys.push_back(it.key());
  return keys;
}

// A fresh directory per test under the system temp dir, removed afterwards.
class PlanFileDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    root_ = fs::temp_directory_path() /
            ("regrasp_plan_file_test_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::permissions(root_ / "locked", fs::perms::owner_all, ec);
    fs::remove_all(root_, ec);
  }
  fs::path root_;
};

// plan.json has formats.md §3's keys in order, its values, wrapped angles and exact doubles.
TEST(PlanFileTest, JsonLayoutAndValues) {
  const std::string text = PlanJson(HandMadePlan());
  EXPECT_EQ(text.back(), '\n');
  EXPECT_EQ(text.substr(0, 4), "{\n  ") << "pretty-printed with 2 spaces";
  const auto j = nlohmann::ordered_json::parse(text);
  EXPECT_EQ(Keys(j), (std::vector<std::string>{"format", "scene", "status", "message", "stats", "path", "trajectory"}));
  EXPECT_EQ(j["format"], "regrasp.plan/1");
  EXPECT_EQ(j["scene"], "hand-made");
  EXPECT_EQ(j["status"], "found");
  EXPECT_EQ(j["message"], "found: trees met at start node 3, goal node 2");
  EXPECT_EQ(Keys(j["stats"]), (std::vector<std::string>{"nodes_start_tree", "nodes_goal_tree", "cf_transitions",
                                                         "steps", "wall_time_s"}));
  EXPECT_EQ(j["stats"]["nodes_start_tree"], 41);
  EXPECT_EQ(j["stats"]["nodes_goal_tree"], 37);
  EXPECT_EQ(j["stats"]["cf_transitions"], 2);
  EXPECT_EQ(j["stats"]["steps"], 5321);
  EXPECT_EQ(j["stats"]["wall_time_s"].get<double>(), 0.012);

  ASSERT_EQ(j["path"].size(), 3u);
  EXPECT_EQ(Keys(j["path"][0]), (std::vector<std::string>{"tree", "node", "cf", "grasp"}));
  EXPECT_EQ(j["path"][0]["tree"], "start");
  EXPECT_EQ(j["path"][1]["node"], 3);
  EXPECT_EQ(j["path"][1]["cf"], "P0:ee(e1) | P2:ve(v5,e0)");
  EXPECT_EQ(j["path"][1]["grasp"], "force_closure");
  EXPECT_EQ(j["path"][2]["tree"], "goal");

  ASSERT_EQ(j["trajectory"].size(), 3u);
  const auto& s1 = j["trajectory"][1];
  EXPECT_EQ(Keys(s1), (std::vector<std::string>{"t", "joints_rad", "object", "grasp", "contacts"}));
  EXPECT_EQ(s1["t"].get<double>(), 1.0 / 3.0);  // exact: doubles round-trip
  EXPECT_EQ(s1["joints_rad"], (std::vector<double>{2.5 + 1.0 / 3.0, 0.75}));
  EXPECT_EQ(Keys(s1["object"]), (std::vector<std::string>{"x", "y", "theta_rad"}));
  EXPECT_EQ(s1["object"]["x"].get<double>(), 0.5);
  EXPECT_EQ(s1["object"]["y"].get<double>(), 19.75);
  EXPECT_EQ(s1["object"]["theta_rad"].get<double>(), geometry::WrapAngle(0.45 + 2 * geometry::kPi));
  EXPECT_NEAR(s1["object"]["theta_rad"].get<double>(), 0.45, 1e-14);
  EXPECT_EQ(s1["grasp"], "force_closure");
  // 3 pi / 2 wraps to -pi / 2.
  EXPECT_NEAR(j["trajectory"][2]["object"]["theta_rad"].get<double>(), -0.5 * geometry::kPi, 1e-15);

  // Contacts in the sample's own order, CONTACT as in inspect, with force.
  ASSERT_EQ(s1["contacts"].size(), 3u);
  const auto& left = s1["contacts"][0];
  EXPECT_EQ(Keys(left), (std::vector<std::string>{"hand_polygon", "kind", "object_feature", "hand_feature", "point",
                                                   "normal", "force"}));
  EXPECT_EQ(left["hand_polygon"], 2);
  EXPECT_EQ(left["kind"], "vertex_edge");
  EXPECT_EQ(left["object_feature"], 5);
  EXPECT_EQ(left["hand_feature"], 0);
  EXPECT_EQ(left["point"], (std::vector<double>{-18.0, 9.5}));
  EXPECT_EQ(left["normal"], (std::vector<double>{0.8, 0.6}));
  EXPECT_EQ(left["force"].get<double>(), 0.375);
  EXPECT_EQ(s1["contacts"][1]["point"][0].get<double>(), 0.1 + 0.2);  // 0.30000000000000004
  EXPECT_EQ(s1["contacts"][2]["force"].get<double>(), 1.0 / 3.0);
  const auto& right = j["trajectory"][0]["contacts"][2];
  EXPECT_EQ(right["kind"], "edge_vertex");
  EXPECT_EQ(right["object_feature"], 3);
  EXPECT_EQ(right["hand_feature"], 1);
  EXPECT_EQ(right["normal"], (std::vector<double>{-0.6, -0.8}));
}

// The --json summary carries the header, the path's CF strings and the sample count.
TEST(PlanFileTest, SummaryJson) {
  const std::string text = PlanSummaryJson(HandMadePlan());
  EXPECT_EQ(text.back(), '\n');
  const auto j = nlohmann::ordered_json::parse(text);
  EXPECT_EQ(Keys(j), (std::vector<std::string>{"format", "scene", "status", "message", "stats", "path_cfs", "samples"}));
  EXPECT_EQ(j["format"], "regrasp.plan-summary/1");
  EXPECT_EQ(j["scene"], "hand-made");
  EXPECT_EQ(j["status"], "found");
  EXPECT_EQ(j["stats"]["steps"], 5321);
  EXPECT_EQ(j["path_cfs"], (std::vector<std::string>{"P0:ee(e1) | P1:ev(e3,v1)", "P0:ee(e1) | P2:ve(v5,e0)",
                                                      "P0:ee(e2) | P1:ev(e3,v1)"}));
  EXPECT_EQ(j["samples"], 3);
}

// The CSV header names joints and contact columns in sorted order; rows hold %.17g numbers and
// 0 where a contact is absent.
TEST(PlanFileTest, CsvHeaderAndRows) {
  const std::string csv = TrajectoryCsv(HandMadePlan());
  const std::string header = "t,q0_rad,q1_rad,x,y,theta_rad,f_P0_ve_v1_e2,f_P0_ve_v2_e2,f_P1_ev_e3_v1,f_P2_ve_v5_e0\n";
  const std::string row0 = "0,2.5,0.75,0,19.75,0.5,0.25,0.5,0.125,0\n";
  const std::string row1 = G17(1.0 / 3.0) + "," + G17(2.5 + 1.0 / 3.0) + ",0.75,0.5,19.75," +
                           G17(geometry::WrapAngle(0.45 + 2 * geometry::kPi)) + "," + G17(1.0 / 3.0) + ",0,0,0.375\n";
  const std::string row2 = "0.75,2.5,0.75,0,19.75," + G17(geometry::WrapAngle(1.5 * geometry::kPi)) +
                           ",0.25,0.5,0.125,0\n";
  EXPECT_EQ(csv, header + row0 + row1 + row2);
  EXPECT_EQ(G17(1.0 / 3.0), "0.33333333333333331");  // 17 significant digits
  // Every number parses back to the same double.
  EXPECT_EQ(std::stod(G17(1.0 / 3.0)), 1.0 / 3.0);
}

// Kinds sort vertex_edge before edge_vertex within one polygon, then by object and hand feature.
TEST(PlanFileTest, CsvColumnsSortByPolygonKindAndFeatures) {
  planner::Plan plan = HandMadePlan();
  plan.trajectory.resize(1);
  planner::TrajectorySample& s = plan.trajectory[0];
  s.contacts = {MakeContact(1, ContactKind::kEdgeVertex, 0, 0, {1, 2}, {0, 1}),
                MakeContact(1, ContactKind::kVertexEdge, 4, 1, {1, 2}, {0, 1}),
                MakeContact(1, ContactKind::kVertexEdge, 4, 0, {1, 2}, {0, 1}),
                MakeContact(0, ContactKind::kEdgeVertex, 10, 3, {1, 2}, {0, 1}),
                MakeContact(1, ContactKind::kVertexEdge, 2, 3, {1, 2}, {0, 1})};
  s.forces = {1, 2, 3, 4, 5};
  const std::string csv = TrajectoryCsv(plan);
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "t,q0_rad,q1_rad,x,y,theta_rad,f_P0_ev_e10_v3,f_P1_ve_v2_e3,f_P1_ve_v4_e0,f_P1_ve_v4_e1,f_P1_ev_e0_v0");
  EXPECT_EQ(csv.substr(csv.find('\n') + 1), "0,2.5,0.75,0,19.75,0.5,4,5,3,2,1\n");
}

// The same Plan gives the same bytes twice, in every writer.
TEST(PlanFileTest, Deterministic) {
  EXPECT_EQ(PlanJson(HandMadePlan()), PlanJson(HandMadePlan()));
  EXPECT_EQ(PlanSummaryJson(HandMadePlan()), PlanSummaryJson(HandMadePlan()));
  EXPECT_EQ(TrajectoryCsv(HandMadePlan()), TrajectoryCsv(HandMadePlan()));
}

// Exhausted and budget plans write their status and message with empty path and trajectory.
TEST(PlanFileTest, NotFoundPlansHaveEmptyArrays) {
  for (const auto& [status, name] : {std::pair{planner::PlanStatus::kExhausted, "exhausted"},
                                     std::pair{planner::PlanStatus::kBudget, "budget"}}) {
    planner::Plan plan;
    plan.scene = "hand-made";
    plan.status = status;
    plan.message = "budget: max_nodes 20000 reached in the start tree";
    plan.stats = {20000, 150, 0, 99, 1.5};
    const auto j = nlohmann::ordered_json::parse(PlanJson(plan));
    EXPECT_EQ(j["status"], name);
    EXPECT_EQ(j["message"], plan.message);
    ASSERT_TRUE(j["path"].is_array());
    EXPECT_TRUE(j["path"].empty());
    ASSERT_TRUE(j["trajectory"].is_array());
    EXPECT_TRUE(j["trajectory"].empty());
    const auto summary = nlohmann::ordered_json::parse(PlanSummaryJson(plan));
    EXPECT_EQ(summary["status"], name);
    EXPECT_TRUE(summary["path_cfs"].is_array() && summary["path_cfs"].empty());
    EXPECT_EQ(summary["samples"], 0);
    EXPECT_EQ(TrajectoryCsv(plan), "t,x,y,theta_rad\n");
  }
}

// A plan breaking its own invariants is a planner bug: InternalError, not a malformed file.
TEST(PlanFileTest, InconsistentPlanIsInternalError) {
  planner::Plan forces = HandMadePlan();
  forces.trajectory[1].forces.pop_back();
  EXPECT_THROW(PlanJson(forces), InternalError);
  EXPECT_THROW(TrajectoryCsv(forces), InternalError);
  planner::Plan joints = HandMadePlan();
  joints.trajectory[2].state.joints_rad.push_back(0.0);
  EXPECT_THROW(TrajectoryCsv(joints), InternalError);
  planner::Plan twice = HandMadePlan();
  twice.trajectory[0].contacts[1] = twice.trajectory[0].contacts[0];
  EXPECT_THROW(TrajectoryCsv(twice), InternalError);
  planner::Plan nan = HandMadePlan();
  nan.trajectory[0].forces[0] = std::nan("");
  EXPECT_THROW(PlanJson(nan), InternalError);
}

// WritePlanFiles creates missing parents and writes exactly the two files, nothing else.
TEST_F(PlanFileDirTest, CreatesNestedDirectories) {
  const fs::path out = root_ / "a" / "b" / "c";
  const planner::Plan plan = HandMadePlan();
  WritePlanFiles(plan, out);
  EXPECT_EQ(ReadFile(out / "plan.json"), PlanJson(plan));
  EXPECT_EQ(ReadFile(out / "trajectory.csv"), TrajectoryCsv(plan));
  EXPECT_EQ(Listing(out), (std::set<std::string>{"plan.json", "trajectory.csv"})) << "no temporary left behind";
}

// A second write replaces its own two files and leaves every other entry of the directory alone.
TEST_F(PlanFileDirTest, OverwritesOwnFilesOnly) {
  const fs::path out = root_ / "out";
  fs::create_directories(out / "sub");
  WriteFile(out / "notes.txt", "keep me\n");
  WriteFile(out / "sub" / "plan.json", "{}\n");
  WriteFile(out / "plan.json", "old plan, much longer than nothing at all ...........................\n");
  WritePlanFiles(HandMadePlan(), out);
  planner::Plan other;
  other.scene = "second";
  other.status = planner::PlanStatus::kBudget;
  WritePlanFiles(other, out);
  EXPECT_EQ(ReadFile(out / "plan.json"), PlanJson(other));
  EXPECT_EQ(ReadFile(out / "trajectory.csv"), "t,x,y,theta_rad\n");
  EXPECT_EQ(ReadFile(out / "notes.txt"), "keep me\n");
  EXPECT_EQ(ReadFile(out / "sub" / "plan.json"), "{}\n");
  EXPECT_EQ(Listing(out), (std::set<std::string>{"notes.txt", "plan.json", "sub", "trajectory.csv"}));
}

// A path that is a regular file is refused with an InputError naming it; the file is untouched.
TEST_F(PlanFileDirTest, RefusesRegularFile) {
  const fs::path file = root_ / "taken";
  WriteFile(file, "data\n");
  try {
    WritePlanFiles(HandMadePlan(), file);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "--out " + file.string() + ": exists and is not a directory");
  }
  EXPECT_EQ(ReadFile(file), "data\n");
  EXPECT_EQ(Listing(root_), (std::set<std::string>{"taken"}));
}

// A directory that cannot be created (its parent is a regular file) names the path and the reason.
TEST_F(PlanFileDirTest, RefusesDirectoryUnderAFile) {
  WriteFile(root_ / "taken", "data\n");
  const fs::path out = root_ / "taken" / "x";
  try {
    WritePlanFiles(HandMadePlan(), out);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "--out " + out.string() + ": cannot create directory: Not a directory");
  }
}

// An unwritable directory gives the OS reason and leaves no temporary behind.
TEST_F(PlanFileDirTest, RefusesUnwritableDirectory) {
  if (::geteuid() == 0) GTEST_SKIP() << "root ignores directory permissions";
  const fs::path locked = root_ / "locked";
  fs::create_directories(locked);
  fs::permissions(locked, fs::perms::owner_read | fs::perms::owner_exec);
  try {
    WritePlanFiles(HandMadePlan(), locked);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "--out " + locked.string() + ": cannot write plan.json: Permission denied");
  }
  try {
    WritePlanFiles(HandMadePlan(), locked / "sub");
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "--out " + (locked / "sub").string() + ": cannot create directory: Permission denied");
  }
  fs::permissions(locked, fs::perms::owner_all);
  EXPECT_TRUE(fs::is_empty(locked));
}

}  // namespace
}  // namespace regrasp::io
