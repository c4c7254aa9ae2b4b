#include "regrasp/formats/plan_file.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "regrasp/base/check.h"
#include "regrasp/formats/scene_file.h"
#include "regrasp/geometry/pose2.h"
#include "regrasp/planner/inspect.h"

namespace regrasp::formats {
namespace {

namespace fs = std::filesystem;
using contact::Contact;
using contact::ContactKind;

Contact MakeContact(int polygon, ContactKind kind, int object_feature, int hand_feature,
                    geometry::Vec2 p, geometry::Vec2 n) {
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
  plan.stats = {41, 37, 2, 5321, 0.012, 2.0 / 3.0, "thesis"};
  plan.path = {{planner::SceneEnd::kStart, 0, "P0:ee(e1) | P1:ev(e3,v1)",
                mechanics::GraspCondition::kFormClosure},
               {planner::SceneEnd::kStart, 3, "P0:ee(e1) | P2:ve(v5,e0)",
                mechanics::GraspCondition::kForceClosure},
               {planner::SceneEnd::kGoal, 0, "P0:ee(e2) | P1:ev(e3,v1)",
                mechanics::GraspCondition::kFormClosure}};

  const Contact palm_a = MakeContact(0, ContactKind::kVertexEdge, 1, 2, {-11.0, 0.0}, {0.0, 1.0});
  const Contact palm_b =
      MakeContact(0, ContactKind::kVertexEdge, 2, 2, {0.1 + 0.2, 0.0}, {0.0, 1.0});
  const Contact right = MakeContact(1, ContactKind::kEdgeVertex, 3, 1, {20.5, 12.25}, {-0.6, -0.8});
  const Contact left = MakeContact(2, ContactKind::kVertexEdge, 5, 0, {-18.0, 9.5}, {0.8, 0.6});

  planner::TrajectorySample s0;
  s0.t_s = 0.0;
  s0.state.joints_rad = {2.5, 0.75};
  s0.state.X_WO = geometry::Pose2(geometry::Vec2{0.0, 19.75}, 0.5);
  s0.grasp = mechanics::GraspCondition::kFormClosure;
  s0.contacts = {palm_a, palm_b, right};
  s0.forces = {0.25, 0.5, 0.125};

  planner::TrajectorySample s1 = s0;
  s1.t_s = 1.0 / 3.0;
  s1.state.joints_rad = {2.5 + 1.0 / 3.0, 0.75};
  s1.state.X_WO = geometry::Pose2(geometry::Vec2{0.5, 19.75}, 0.45 + 2 * geometry::kPi);
  s1.grasp = mechanics::GraspCondition::kForceClosure;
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
  for (const fs::directory_entry& e : fs::directory_iterator(dir))
    names.insert(e.path().filename().string());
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

// plan.json has docs/formats.md §3's keys in order, its values, wrapped angles and exact doubles.
TEST(PlanFileTest, JsonLayoutAndValues) {
  const std::string text = PlanJson(HandMadePlan());
  EXPECT_EQ(text.back(), '\n');
  EXPECT_EQ(text.substr(0, 4), "{\n  ") << "pretty-printed with 2 spaces";
  const auto j = nlohmann::ordered_json::parse(text);
  EXPECT_EQ(Keys(j), (std::vector<std::string>{"format", "scene", "status", "message", "stats",
                                               "path", "trajectory"}));
  EXPECT_EQ(j["format"], "regrasp.plan/1");
  EXPECT_EQ(j["scene"], "hand-made");
  EXPECT_EQ(j["status"], "found");
  EXPECT_EQ(j["message"], "found: trees met at start node 3, goal node 2");
  EXPECT_EQ(Keys(j["stats"]),
            (std::vector<std::string>{"nodes_start_tree", "nodes_goal_tree", "cf_transitions",
                                      "steps", "wall_time_s", "joint_path_rad", "method"}));
  EXPECT_EQ(j["stats"]["nodes_start_tree"], 41);
  EXPECT_EQ(j["stats"]["nodes_goal_tree"], 37);
  EXPECT_EQ(j["stats"]["cf_transitions"], 2);
  EXPECT_EQ(j["stats"]["steps"], 5321);
  EXPECT_EQ(j["stats"]["wall_time_s"].get<double>(), 0.012);
  EXPECT_EQ(j["stats"]["joint_path_rad"].get<double>(), 2.0 / 3.0);
  EXPECT_EQ(j["stats"]["method"], "thesis");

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
  EXPECT_EQ(Keys(left), (std::vector<std::string>{"hand_polygon", "kind", "object_feature",
                                                  "hand_feature", "point", "normal", "force"}));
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
  EXPECT_EQ(Keys(j), (std::vector<std::string>{"format", "scene", "status", "message", "stats",
                                               "path_cfs", "samples"}));
  EXPECT_EQ(j["format"], "regrasp.plan-summary/1");
  EXPECT_EQ(j["scene"], "hand-made");
  EXPECT_EQ(j["status"], "found");
  EXPECT_EQ(j["stats"]["steps"], 5321);
  EXPECT_EQ(j["stats"]["method"], "thesis");
  EXPECT_EQ(j["stats"]["joint_path_rad"].get<double>(), 2.0 / 3.0);
  EXPECT_EQ(j["path_cfs"],
            (std::vector<std::string>{"P0:ee(e1) | P1:ev(e3,v1)", "P0:ee(e1) | P2:ve(v5,e0)",
                                      "P0:ee(e2) | P1:ev(e3,v1)"}));
  EXPECT_EQ(j["samples"], 3);
}

// The CSV header names joints and contact columns in sorted order; rows hold %.17g numbers and
// 0 where a contact is absent.
TEST(PlanFileTest, CsvHeaderAndRows) {
  const std::string csv = TrajectoryCsv(HandMadePlan());
  const std::string header =
      "t,q0_rad,q1_rad,x,y,theta_rad,f_P0_ve_v1_e2,f_P0_ve_v2_e2,f_P1_ev_e3_v1,f_P2_ve_v5_e0\n";
  const std::string row0 = "0,2.5,0.75,0,19.75,0.5,0.25,0.5,0.125,0\n";
  const std::string row1 = G17(1.0 / 3.0) + "," + G17(2.5 + 1.0 / 3.0) + ",0.75,0.5,19.75," +
                           G17(geometry::WrapAngle(0.45 + 2 * geometry::kPi)) + "," +
                           G17(1.0 / 3.0) + ",0,0,0.375\n";
  const std::string row2 = "0.75,2.5,0.75,0,19.75," +
                           G17(geometry::WrapAngle(1.5 * geometry::kPi)) + ",0.25,0.5,0.125,0\n";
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
            "t,q0_rad,q1_rad,x,y,theta_rad,f_P0_ev_e10_v3,f_P1_ve_v2_e3,f_P1_ve_v4_e0,f_P1_ve_v4_"
            "e1,f_P1_ev_e0_v0");
  EXPECT_EQ(csv.substr(csv.find('\n') + 1), "0,2.5,0.75,0,19.75,0.5,4,5,3,2,1\n");
}

// The same Plan gives the same bytes twice, in every writer.
TEST(PlanFileTest, Deterministic) {
  EXPECT_EQ(PlanJson(HandMadePlan()), PlanJson(HandMadePlan()));
  EXPECT_EQ(PlanSummaryJson(HandMadePlan()), PlanSummaryJson(HandMadePlan()));
  EXPECT_EQ(TrajectoryCsv(HandMadePlan()), TrajectoryCsv(HandMadePlan()));
}

// Exhausted, budget and cancelled plans write their status and message with empty path and
// trajectory.
TEST(PlanFileTest, NotFoundPlansHaveEmptyArrays) {
  for (const auto& [status, name] : {std::pair{planner::PlanStatus::kExhausted, "exhausted"},
                                     std::pair{planner::PlanStatus::kBudget, "budget"},
                                     std::pair{planner::PlanStatus::kCancelled, "cancelled"}}) {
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
  EXPECT_THROW(PlanJson(forces), base::InternalError);
  EXPECT_THROW(TrajectoryCsv(forces), base::InternalError);
  planner::Plan joints = HandMadePlan();
  joints.trajectory[2].state.joints_rad.push_back(0.0);
  EXPECT_THROW(TrajectoryCsv(joints), base::InternalError);
  planner::Plan twice = HandMadePlan();
  twice.trajectory[0].contacts[1] = twice.trajectory[0].contacts[0];
  EXPECT_THROW(TrajectoryCsv(twice), base::InternalError);
  planner::Plan nan = HandMadePlan();
  nan.trajectory[0].forces[0] = std::nan("");
  EXPECT_THROW(PlanJson(nan), base::InternalError);
  planner::Plan length = HandMadePlan();
  length.stats.joint_path_rad = std::nan("");
  EXPECT_THROW(PlanJson(length), base::InternalError);
  length.stats.joint_path_rad = -1.0;
  EXPECT_THROW(PlanSummaryJson(length), base::InternalError);
  planner::Plan method = HandMadePlan();
  method.stats.method = "rrt";
  EXPECT_THROW(PlanJson(method), base::InternalError);
}

// WritePlanFiles creates missing parents and writes exactly the two files, nothing else.
TEST_F(PlanFileDirTest, CreatesNestedDirectories) {
  const fs::path out = root_ / "a" / "b" / "c";
  const planner::Plan plan = HandMadePlan();
  WritePlanFiles(plan, out);
  EXPECT_EQ(ReadFile(out / "plan.json"), PlanJson(plan));
  EXPECT_EQ(ReadFile(out / "trajectory.csv"), TrajectoryCsv(plan));
  EXPECT_EQ(Listing(out), (std::set<std::string>{"plan.json", "trajectory.csv"}))
      << "no temporary left behind";
}

// A second write replaces its own two files and leaves every other entry of the directory alone.
TEST_F(PlanFileDirTest, OverwritesOwnFilesOnly) {
  const fs::path out = root_ / "out";
  fs::create_directories(out / "sub");
  WriteFile(out / "notes.txt", "keep me\n");
  WriteFile(out / "sub" / "plan.json", "{}\n");
  WriteFile(out / "plan.json",
            "old plan, much longer than nothing at all ...........................\n");
  WritePlanFiles(HandMadePlan(), out);
  planner::Plan other;
  other.scene = "second";
  other.status = planner::PlanStatus::kBudget;
  WritePlanFiles(other, out);
  EXPECT_EQ(ReadFile(out / "plan.json"), PlanJson(other));
  EXPECT_EQ(ReadFile(out / "trajectory.csv"), "t,x,y,theta_rad\n");
  EXPECT_EQ(ReadFile(out / "notes.txt"), "keep me\n");
  EXPECT_EQ(ReadFile(out / "sub" / "plan.json"), "{}\n");
  EXPECT_EQ(Listing(out),
            (std::set<std::string>{"notes.txt", "plan.json", "sub", "trajectory.csv"}));
}

// A path that is a regular file is refused with an InputError naming it; the file is untouched.
TEST_F(PlanFileDirTest, RefusesRegularFile) {
  const fs::path file = root_ / "taken";
  WriteFile(file, "data\n");
  try {
    WritePlanFiles(HandMadePlan(), file);
    FAIL() << "no InputError";
  } catch (const base::InputError& e) {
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
  } catch (const base::InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "--out " + out.string() + ": cannot create directory: Not a directory");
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
  } catch (const base::InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              (locked / "plan.json").string() + ": cannot write: Permission denied");
  }
  try {
    WritePlanFiles(HandMadePlan(), locked / "sub");
    FAIL() << "no InputError";
  } catch (const base::InputError& e) {
    EXPECT_EQ(std::string(e.what()), "--out " + (locked / "sub").string() +
                                         ": cannot create directory: Permission denied");
  }
  fs::permissions(locked, fs::perms::owner_all);
  EXPECT_TRUE(fs::is_empty(locked));
}

// --- Reading plan.json back (ParsePlanJson, ReadPlanFile) -----------------------------------

// The scene HandMadePlan is for: its name, the thesis hand (2 joints, 3 polygons).
planner::Scene HandMadeScene() {
  planner::Scene scene;
  scene.name = "hand-made";
  return scene;
}

planner::Scene ShippedScene(const std::string& file) {
  return LoadSceneFile(fs::path(REGRASP_SOURCE_DIR) / "scenes" / file);
}

std::uint64_t Bits(double v) { return std::bit_cast<std::uint64_t>(v); }

// `back` is `plan` read back: every field the file holds, every double bit for bit (the object
// angle as written: wrapped to (-pi, pi]); the contact gap, which the file leaves out, is 0.
void ExpectSamePlan(const planner::Plan& plan, const planner::Plan& back) {
  EXPECT_EQ(back.scene, plan.scene);
  EXPECT_EQ(back.status, plan.status);
  EXPECT_EQ(back.message, plan.message);
  EXPECT_EQ(back.stats.nodes_start_tree, plan.stats.nodes_start_tree);
  EXPECT_EQ(back.stats.nodes_goal_tree, plan.stats.nodes_goal_tree);
  EXPECT_EQ(back.stats.cf_transitions, plan.stats.cf_transitions);
  EXPECT_EQ(back.stats.steps, plan.stats.steps);
  EXPECT_EQ(Bits(back.stats.wall_time_s), Bits(plan.stats.wall_time_s));
  EXPECT_EQ(Bits(back.stats.joint_path_rad), Bits(plan.stats.joint_path_rad));
  EXPECT_EQ(back.stats.method, plan.stats.method);
  ASSERT_EQ(back.path.size(), plan.path.size());
  for (std::size_t i = 0; i < plan.path.size(); ++i) {
    EXPECT_EQ(back.path[i].tree, plan.path[i].tree);
    EXPECT_EQ(back.path[i].node, plan.path[i].node);
    EXPECT_EQ(back.path[i].cf, plan.path[i].cf);
    EXPECT_EQ(back.path[i].grasp, plan.path[i].grasp);
  }
  ASSERT_EQ(back.trajectory.size(), plan.trajectory.size());
  for (std::size_t i = 0; i < plan.trajectory.size(); ++i) {
    SCOPED_TRACE("sample " + std::to_string(i));
    const planner::TrajectorySample& a = plan.trajectory[i];
    const planner::TrajectorySample& b = back.trajectory[i];
    EXPECT_EQ(Bits(b.t_s), Bits(a.t_s));
    ASSERT_EQ(b.state.joints_rad.size(), a.state.joints_rad.size());
    for (std::size_t k = 0; k < a.state.joints_rad.size(); ++k)
      EXPECT_EQ(Bits(b.state.joints_rad[k]), Bits(a.state.joints_rad[k])) << "joint " << k;
    EXPECT_EQ(Bits(b.state.X_WO.translation().x), Bits(a.state.X_WO.translation().x));
    EXPECT_EQ(Bits(b.state.X_WO.translation().y), Bits(a.state.X_WO.translation().y));
    EXPECT_EQ(Bits(b.state.X_WO.angle_rad()), Bits(geometry::WrapAngle(a.state.X_WO.angle_rad())));
    EXPECT_EQ(b.grasp, a.grasp);
    ASSERT_EQ(b.contacts.size(), a.contacts.size());
    ASSERT_EQ(b.forces.size(), a.forces.size());
    for (std::size_t k = 0; k < a.contacts.size(); ++k) {
      contact::Contact want = a.contacts[k];
      want.gap = 0.0;
      const contact::Contact& got = b.contacts[k];
      EXPECT_EQ(contact::Features(got), contact::Features(want)) << "contact " << k;
      for (const auto& [g, w] :
           {std::pair{got.p_WC.x, want.p_WC.x}, std::pair{got.p_WC.y, want.p_WC.y},
            std::pair{got.n_C_W.x, want.n_C_W.x}, std::pair{got.n_C_W.y, want.n_C_W.y}})
        EXPECT_EQ(Bits(g), Bits(w)) << "contact " << k;
      EXPECT_EQ(got.gap, 0.0);
      EXPECT_EQ(Bits(b.forces[k]), Bits(a.forces[k])) << "force " << k;
    }
  }
}

// PlanJson -> ParsePlanJson gives the same plan bit for bit, and PlanJson of it the same text.
TEST(PlanFileReadTest, RoundTripIsExact) {
  const planner::Plan plan = HandMadePlan();
  const std::string text = PlanJson(plan);
  const planner::Plan back = ParsePlanJson(text, "p.json", HandMadeScene());
  ExpectSamePlan(plan, back);
  EXPECT_EQ(PlanJson(back), text);
}

// Doubles that print unusually survive too: -0, a subnormal, huge and tiny magnitudes, whole
// numbers (written "2.0"), values needing all 17 digits.
TEST(PlanFileReadTest, RoundTripOfHardDoubles) {
  planner::Plan plan = HandMadePlan();
  planner::TrajectorySample& s = plan.trajectory[1];
  s.t_s = 0.1 + 0.2;
  s.state.joints_rad = {-0.0, 5e-324};
  s.state.X_WO =
      geometry::Pose2(geometry::Vec2{1e300, -2.2250738585072014e-308}, -geometry::kPi + 1e-16);
  s.forces = {2.0, 1.0 / 3.0, 123456789.123456789};
  plan.trajectory[2].state.joints_rad = {std::nextafter(1.0, 2.0), -1.7976931348623157e308};
  plan.stats.wall_time_s = 0.0;
  const std::string text = PlanJson(plan);
  const planner::Plan back = ParsePlanJson(text, "p.json", HandMadeScene());
  ExpectSamePlan(plan, back);
  EXPECT_TRUE(std::signbit(back.trajectory[1].state.joints_rad[0])) << "-0 stays -0";
  EXPECT_EQ(PlanJson(back), text);
}

// A plan of real mechanics numbers (the heptagon's start and goal grasps as inspect builds them)
// written by WritePlanFiles and read by ReadPlanFile.
TEST_F(PlanFileDirTest, RoundTripThroughTheFile) {
  const planner::Scene scene = ShippedScene("heptagon.yaml");
  const planner::InspectReport report = planner::InspectScene(scene);
  planner::Plan plan;
  plan.scene = scene.name;
  plan.status = planner::PlanStatus::kFound;
  plan.message = "hand-made from the two grasps";
  for (const planner::GraspReport* g : {&report.start, &report.goal}) {
    planner::TrajectorySample s;
    s.t_s = plan.trajectory.empty() ? 0.0 : 1.0 / 7.0;
    s.state = g->state;
    s.grasp = g->grasp;
    s.contacts = g->contacts;
    s.forces = g->forces;
    plan.trajectory.push_back(s);
    plan.path.push_back({plan.path.empty() ? planner::SceneEnd::kStart : planner::SceneEnd::kGoal,
                         0, g->cf.ToString(), g->grasp});
  }
  WritePlanFiles(plan, root_);
  const planner::Plan back = ReadPlanFile(root_ / "plan.json", scene);
  ExpectSamePlan(plan, back);
  EXPECT_EQ(PlanJson(back), ReadFile(root_ / "plan.json"));
}

// Plans that are not found read back with their status, message, stats and nothing else.
TEST(PlanFileReadTest, NotFoundPlans) {
  for (const planner::PlanStatus status :
       {planner::PlanStatus::kExhausted, planner::PlanStatus::kBudget,
        planner::PlanStatus::kCancelled}) {
    planner::Plan plan;
    plan.scene = "hand-made";
    plan.status = status;
    plan.message = "budget: max_nodes 20000 reached in the start tree";
    plan.stats = {20000, 150, 0, 99, 1.5};
    const planner::Plan back = ParsePlanJson(PlanJson(plan), "p.json", HandMadeScene());
    ExpectSamePlan(plan, back);
  }
}

// A regrasp.plan/1 file written before stats.joint_path_rad and stats.method existed still
// reads: the length is computed from its trajectory (two joint moves of 1/3 rad), the method is
// "" (not recorded); writing it back adds the two keys and changes nothing else.
TEST(PlanFileReadTest, OlderFileWithoutLengthAndMethod) {
  auto j = nlohmann::ordered_json::parse(PlanJson(HandMadePlan()));
  j["stats"].erase("joint_path_rad");
  j["stats"].erase("method");
  const planner::Plan back = ParsePlanJson(j.dump(2), "p.json", HandMadeScene());
  EXPECT_NEAR(back.stats.joint_path_rad, 2.0 / 3.0, 1e-15);
  EXPECT_EQ(back.stats.method, "");
  auto again = nlohmann::ordered_json::parse(PlanJson(back));
  EXPECT_EQ(again["stats"]["method"], "");
  again["stats"].erase("joint_path_rad");
  again["stats"].erase("method");
  EXPECT_EQ(again, j);
  // Not found: no trajectory, length 0.
  planner::Plan exhausted;
  exhausted.scene = "hand-made";
  exhausted.stats = {3, 4, 0, 99, 1.5};
  auto k = nlohmann::ordered_json::parse(PlanJson(exhausted));
  k["stats"].erase("joint_path_rad");
  k["stats"].erase("method");
  EXPECT_EQ(ParsePlanJson(k.dump(), "p.json", HandMadeScene()).stats.joint_path_rad, 0.0);
}

// A file without stats.joint_path_rad whose finite joint angles make an infinite path (1e308 rad,
// then -1e308: a fuzz finding, read as a plan PlanJson then refused as a bug) is bad input.
TEST(PlanFileReadTest, InfiniteComputedLengthIsInputError) {
  auto j = nlohmann::ordered_json::parse(PlanJson(HandMadePlan()));
  j["stats"].erase("joint_path_rad");
  j["trajectory"][0]["joints_rad"][0] = 1e308;
  j["trajectory"][1]["joints_rad"][0] = -1e308;
  try {
    (void)ParsePlanJson(j.dump(2), "p.json", HandMadeScene());
    FAIL() << "expected InputError";
  } catch (const base::InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "p.json: trajectory: the joint path length (stats.joint_path_rad, missing) is not "
              "finite");
  }
  // With the length given (finite), the same angles read: the file says what the path was.
  j["stats"]["joint_path_rad"] = 1.0;
  EXPECT_EQ(ParsePlanJson(j.dump(2), "p.json", HandMadeScene()).stats.joint_path_rad, 1.0);
}

// Both methods and "" (a plan assembled from LCM, which does not carry the method) round-trip.
TEST(PlanFileReadTest, MethodRoundTrips) {
  for (const std::string method : {"thesis", "contact", ""}) {
    planner::Plan plan = HandMadePlan();
    plan.stats.method = method;
    const std::string text = PlanJson(plan);
    const planner::Plan back = ParsePlanJson(text, "p.json", HandMadeScene());
    EXPECT_EQ(back.stats.method, method);
    EXPECT_EQ(PlanJson(back), text);
  }
}

// stats.overrides (planner options) is written only when there are some, in the keys' order
// (integers for spokes and max_nodes), reads back to the same bytes, and is refused with an
// unknown key or a value out of its domain; ReadPlanOverrides reads it alone.
TEST(PlanFileReadTest, OverridesRoundTrip) {
  planner::Plan plan = HandMadePlan();
  EXPECT_EQ(PlanJson(plan).find("overrides"), std::string::npos);
  EXPECT_TRUE(ReadPlanOverrides(PlanJson(plan), "p.json").empty());
  plan.stats.overrides = {{"spokes", 8}, {"step_deg", 0.75}, {"max_nodes", 50}};
  const std::string text = PlanJson(plan);
  const auto j = nlohmann::ordered_json::parse(text);
  EXPECT_EQ(j["stats"]["overrides"].dump(), R"({"spokes":8,"step_deg":0.75,"max_nodes":50})");
  const planner::Plan back = ParsePlanJson(text, "p.json", HandMadeScene());
  EXPECT_EQ(back.stats.overrides, plan.stats.overrides);
  EXPECT_EQ(PlanJson(back), text);
  EXPECT_EQ(ReadPlanOverrides(text, "p.json"), plan.stats.overrides);
  EXPECT_EQ(OverridesText(plan.stats.overrides), "spokes 8, step_deg 0.75, max_nodes 50");
  EXPECT_EQ(OverridesText({}), "none");
  for (const auto& [value, message] :
       {std::pair{R"({"time_limit_s": 5})", "stats.overrides.time_limit_s: unknown key"},
        std::pair{R"({"spokes": 1.5})", "stats.overrides.spokes: expected"},
        std::pair{R"({"step_deg": -1})", "stats.overrides.step_deg: expected a number > 0"},
        std::pair{R"([1])", "stats.overrides: expected an object"}}) {
    auto bad = nlohmann::ordered_json::parse(text);
    bad["stats"]["overrides"] = nlohmann::ordered_json::parse(value);
    try {
      (void)ParsePlanJson(bad.dump(2), "p.json", HandMadeScene());
      ADD_FAILURE() << value << " accepted";
    } catch (const base::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  }
}

// A plan without samples has the hand's joint columns when the joint count is given; with
// samples the count must agree.
TEST(PlanFileTest, CsvHeaderOfAnUnfoundPlanHasTheJoints) {
  planner::Plan plan;
  plan.scene = "hand-made";
  plan.status = planner::PlanStatus::kExhausted;
  EXPECT_EQ(TrajectoryCsv(plan, 2), "t,q0_rad,q1_rad,x,y,theta_rad\n");
  EXPECT_EQ(TrajectoryCsv(plan, 3), "t,q0_rad,q1_rad,q2_rad,x,y,theta_rad\n");
  const planner::Plan found = HandMadePlan();
  const std::size_t joints = found.trajectory.front().state.joints_rad.size();
  EXPECT_EQ(TrajectoryCsv(found, joints), TrajectoryCsv(found));
  EXPECT_THROW((void)TrajectoryCsv(found, joints + 1), base::InternalError);
}

// Keys PlanJson does not write are ignored (a contact's gap among them), integers are accepted
// where doubles are written.
TEST(PlanFileReadTest, IgnoresUnknownKeysAndAcceptsIntegers) {
  auto j = nlohmann::ordered_json::parse(PlanJson(HandMadePlan()));
  j["comment"] = "added by hand";
  j["trajectory"][0]["contacts"][0]["gap"] = 0.01;
  j["trajectory"][0]["joints_rad"] = {2, 1};
  const planner::Plan back = ParsePlanJson(j.dump(), "p.json", HandMadeScene());
  EXPECT_EQ(back.trajectory[0].contacts[0].gap, 0.0);
  EXPECT_EQ(back.trajectory[0].state.joints_rad, (std::vector<double>{2.0, 1.0}));
}

// The InputError message of parsing `text` as "p.json" (empty when it parses).
std::string ReadErrorOf(const std::string& text, const planner::Scene& scene = HandMadeScene()) {
  try {
    (void)ParsePlanJson(text, "p.json", scene);
  } catch (const base::InputError& e) {
    return e.what();
  }
  return "";
}

// HandMadePlan's plan.json after `edit`.
std::string Edited(const std::function<void(nlohmann::ordered_json&)>& edit) {
  auto j = nlohmann::ordered_json::parse(PlanJson(HandMadePlan()));
  edit(j);
  return j.dump(2);
}

// Every bad document gives one line "p.json: <key path>: <what>, got <value>".
TEST(PlanFileReadTest, BadInputNamesTheKeyAndValue) {
  using J = nlohmann::ordered_json;
  struct Case {
    std::string text;
    std::string pattern;  // matched against the message after "p.json: "
  };
  const std::string good = PlanJson(HandMadePlan());
  std::string overflow = good;
  overflow.replace(overflow.find("\"t\": 0.0"), 8, "\"t\": 1e999");
  const std::vector<Case> cases = {
      {"not json", R"(^not a regrasp plan \(not JSON: parse error at line 1, column 2: .*\)$)"},
      {"", R"(^not a regrasp plan \(not JSON: parse error at line 1, column 1: .*\)$)"},
      {good.substr(0, good.size() / 2),
       R"(^not a regrasp plan \(not JSON: parse error at line \d+)"},
      {"[1, 2]",
       R"(^not a regrasp plan \(expected a JSON object with "format": "regrasp.plan/1", got \[1,2\]\)$)"},
      {overflow, R"(^not a regrasp plan \(number overflow parsing '1e999'\)$)"},
      {Edited([](J& j) { j["format"] = "regrasp.inspect/1"; }),
       R"(^format: expected "regrasp\.plan/1", got "regrasp\.inspect/1"$)"},
      {Edited([](J& j) { j["format"] = 1; }), R"(^format: expected "regrasp\.plan/1", got 1$)"},
      {Edited([](J& j) { j.erase("format"); }), R"(^format: missing$)"},
      {Edited([](J& j) { j.erase("scene"); }), R"(^scene: missing$)"},
      {Edited([](J& j) { j["scene"] = "two\nlines"; }),
       R"(^scene: expected "hand-made" \(the scene replayed in\), got "two\\nlines"$)"},
      {Edited([](J& j) { j["status"] = "lost"; }),
       R"(^status: expected found, exhausted, budget or cancelled, got "lost"$)"},
      {Edited([](J& j) { j["message"] = 5; }), R"(^message: expected a string, got 5$)"},
      {Edited([](J& j) { j["stats"] = J::array(); }), R"(^stats: expected an object, got \[\]$)"},
      {Edited([](J& j) { j["stats"]["steps"] = -1; }),
       R"(^stats\.steps: expected a whole number in \[0, 9223372036854775807\], got -1$)"},
      {Edited([](J& j) { j["stats"]["nodes_start_tree"] = 1.5; }),
       R"(^stats\.nodes_start_tree: expected a whole number in \[0, 2147483647\], got 1\.5$)"},
      {Edited([](J& j) { j["stats"]["cf_transitions"] = 4294967296ull; }),
       R"(^stats\.cf_transitions: expected a whole number in \[0, 2147483647\], got 4294967296$)"},
      {Edited([](J& j) { j["stats"]["wall_time_s"] = -1.0; }),
       R"(^stats\.wall_time_s: expected a number of seconds >= 0, got -1\.0$)"},
      {Edited([](J& j) { j["stats"]["joint_path_rad"] = -0.5; }),
       R"(^stats\.joint_path_rad: expected a joint-space length in radians >= 0, got -0\.5$)"},
      {Edited([](J& j) { j["stats"]["joint_path_rad"] = "1"; }),
       R"(^stats\.joint_path_rad: expected a finite number, got "1"$)"},
      {Edited([](J& j) { j["stats"]["method"] = "rrt"; }),
       R"(^stats\.method: expected "thesis", "contact" or "" \(not recorded\), got "rrt"$)"},
      {Edited([](J& j) { j["stats"]["method"] = 1; }),
       R"(^stats\.method: expected a string, got 1$)"},
      {Edited([](J& j) { j["path"][1]["node"] = "3"; }),
       R"(^path\[1\]\.node: expected a whole number .*, got "3"$)"},
      {Edited([](J& j) { j["path"][2].erase("tree"); }), R"(^path\[2\]\.tree: missing$)"},
      {Edited([](J& j) { j["path"][0]["grasp"] = "unstable"; }),
       R"(^path\[0\]\.grasp: expected form_closure or force_closure, got "unstable"$)"},
      {Edited([](J& j) { j["trajectory"][1]["grasp"] = "form"; }),
       R"(^trajectory\[1\]\.grasp: expected form_closure or force_closure, got "form"$)"},
      {Edited([](J& j) { j["trajectory"][1]["grasp"] = 0; }),
       R"(^trajectory\[1\]\.grasp: expected a string, got 0$)"},
      {Edited([](J& j) { j["trajectory"] = J::object(); }),
       R"(^trajectory: expected a list, got \{\}$)"},
      {Edited([](J& j) { j["trajectory"][2] = 7; }),
       R"(^trajectory\[2\]: expected an object, got 7$)"},
      {Edited([](J& j) { j["trajectory"][1].erase("t"); }), R"(^trajectory\[1\]\.t: missing$)"},
      {Edited([](J& j) {
         j["trajectory"][1]["joints_rad"] = {1, 2, 3};
       }),
       R"(^trajectory\[1\]\.joints_rad: expected 2 angles \(one per joint of the hand\), got 3: \[1,2,3\]$)"},
      {Edited([](J& j) { j["trajectory"][1]["joints_rad"] = 2.5; }),
       R"(^trajectory\[1\]\.joints_rad: expected a list of joint angles \(radians\), got 2\.5$)"},
      {Edited([](J& j) { j["trajectory"][1]["joints_rad"][1] = "1.5"; }),
       R"(^trajectory\[1\]\.joints_rad\[1\]: expected a finite number, got "1\.5"$)"},
      {Edited([](J& j) { j["trajectory"][1]["joints_rad"][0] = nullptr; }),
       R"(^trajectory\[1\]\.joints_rad\[0\]: expected a finite number, got null$)"},
      {Edited([](J& j) { j["trajectory"][0]["object"].erase("x"); }),
       R"(^trajectory\[0\]\.object\.x: missing$)"},
      {Edited([](J& j) { j["trajectory"][0]["object"]["theta_rad"] = true; }),
       R"(^trajectory\[0\]\.object\.theta_rad: expected a finite number, got true$)"},
      {Edited([](J& j) {
         j["trajectory"][2]["object"] = {0, 19.75, 0};
       }),
       R"(^trajectory\[2\]\.object: expected an object, got \[0,19\.75,0\]$)"},
      {Edited([](J& j) { j["trajectory"][1].erase("grasp"); }),
       R"(^trajectory\[1\]\.grasp: missing$)"},
      {Edited([](J& j) { j["trajectory"][1]["contacts"] = "none"; }),
       R"(^trajectory\[1\]\.contacts: expected a list, got "none"$)"},
      {Edited([](J& j) { j["trajectory"][1]["contacts"][0]["kind"] = "edge_edge"; }),
       R"(^trajectory\[1\]\.contacts\[0\]\.kind: expected vertex_edge or edge_vertex, got "edge_edge"$)"},
      {Edited([](J& j) { j["trajectory"][1]["contacts"][0]["hand_polygon"] = 3; }),
       R"(^trajectory\[1\]\.contacts\[0\]\.hand_polygon: expected a whole number in \[0, 2\], got 3$)"},
      {Edited([](J& j) { j["trajectory"][1]["contacts"][2]["object_feature"] = -1; }),
       R"(^trajectory\[1\]\.contacts\[2\]\.object_feature: expected a whole number in \[0, 2147483647\], got -1$)"},
      {Edited([](J& j) { j["trajectory"][1]["contacts"][0]["point"] = {1}; }),
       R"(^trajectory\[1\]\.contacts\[0\]\.point: expected \[x, y\], got \[1\]$)"},
      {Edited([](J& j) {
         j["trajectory"][1]["contacts"][0]["normal"] = {1, "a"};
       }),
       R"(^trajectory\[1\]\.contacts\[0\]\.normal\[1\]: expected a finite number, got "a"$)"},
      {Edited([](J& j) { j["trajectory"][0]["contacts"][1].erase("force"); }),
       R"(^trajectory\[0\]\.contacts\[1\]\.force: missing$)"},
      {Edited([](J& j) { j["trajectory"][1]["contacts"][2] = j["trajectory"][1]["contacts"][0]; }),
       R"(^trajectory\[1\]\.contacts\[2\]: the same contact is listed twice in this sample$)"},
      {Edited([](J& j) { j["status"] = "exhausted"; }),
       R"(^path: a plan that is exhausted has no path, got 3 nodes$)"},
      {Edited([](J& j) {
         j["status"] = "budget";
         j["path"] = J::array();
       }),
       R"(^trajectory: a plan that is budget has no trajectory, got 3 samples$)"},
      {Edited([](J& j) { j["trajectory"] = J::array(); }),
       R"(^trajectory: a found plan has at least one sample, got \[\]$)"},
      // A long value is cut short: the message stays one line of bounded length.
      {Edited(
           [](J& j) { j["trajectory"][1]["joints_rad"] = std::vector<double>(1000, 1.0 / 3.0); }),
       R"(^trajectory\[1\]\.joints_rad: expected 2 angles \(one per joint of the hand\), got 1000: )"
       R"(\[0\.3333.{20,40}\.\.\.$)"},
  };
  for (const Case& c : cases) {
    const std::string message = ReadErrorOf(c.text);
    SCOPED_TRACE(c.pattern);
    ASSERT_EQ(message.substr(0, 8), "p.json: ") << message;
    EXPECT_TRUE(std::regex_search(message.substr(8), std::regex(c.pattern))) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
}

// The plan must be for the scene: its name, then its hand's joint count (two-link.yaml: two
// fingers of two links, 4 joints) and polygons.
TEST(PlanFileReadTest, PlanMustFitTheScene) {
  const std::string text = PlanJson(HandMadePlan());
  planner::Scene heptagon = ShippedScene("heptagon.yaml");
  EXPECT_EQ(
      ReadErrorOf(text, heptagon),
      "p.json: scene: expected \"heptagon-1-to-2\" (the scene replayed in), got \"hand-made\"");
  planner::Scene two_link = ShippedScene("two-link.yaml");
  two_link.name = "hand-made";
  EXPECT_EQ(ReadErrorOf(text, two_link),
            "p.json: trajectory[0].joints_rad: expected 4 angles (one per joint of the hand), got "
            "2: [2.5,0.75]");
  auto j = nlohmann::ordered_json::parse(text);
  for (auto& s : j["trajectory"]) s["joints_rad"] = {1, 2, 3, 4};
  j["trajectory"][1]["contacts"][0]["hand_polygon"] = 4;  // the palm and 4 links: polygons 0..4
  EXPECT_EQ(ReadErrorOf(j.dump(), two_link), "");
  j["trajectory"][1]["contacts"][0]["hand_polygon"] = 5;
  EXPECT_EQ(
      ReadErrorOf(j.dump(), two_link),
      "p.json: trajectory[1].contacts[0].hand_polygon: expected a whole number in [0, 4], got 5");
}

// ReadPlanFile names the file when it cannot be read.
TEST_F(PlanFileDirTest, ReadPlanFileNamesAMissingFile) {
  try {
    (void)ReadPlanFile(root_ / "missing.json", HandMadeScene());
    FAIL() << "no InputError";
  } catch (const base::InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              (root_ / "missing.json").string() + ": cannot read plan file: no such file");
  }
  WriteFile(root_ / "plan.json", "{\"format\": \"regrasp.plan/1\"}");
  try {
    (void)ReadPlanFile(root_ / "plan.json", HandMadeScene());
    FAIL() << "no InputError";
  } catch (const base::InputError& e) {
    EXPECT_EQ(std::string(e.what()), (root_ / "plan.json").string() + ": scene: missing");
  }
}

}  // namespace
}  // namespace regrasp::formats
