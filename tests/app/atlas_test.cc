// Tests for regrasp/app/atlas.h: the cell scenes (every ordered pair of edges once, row-major,
// the scene otherwise unchanged), their files (read back to the same problems; left alone when
// unchanged), the matrix from batch rows, and the JSON, CSV and text outputs. Planning an atlas
// end to end is tested in tests/tools/batch_test.py.
#include "regrasp/app/atlas.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "app/app_test_files.h"
#include "regrasp/base/check.h"
#include "regrasp/formats/scene_file.h"

namespace regrasp::app {
namespace {

namespace fs = std::filesystem;

planner::Scene Shipped(const std::string& name) {
  return formats::LoadSceneFile(testing::ShippedScene(name));
}

// Rows as a batch of the cell scenes would give them: row k is the k-th cell.
std::vector<BatchRow> RowsFor(const std::vector<planner::Scene>& cells) {
  std::vector<BatchRow> rows;
  for (std::size_t k = 0; k < cells.size(); ++k) {
    BatchRow r;
    r.index = static_cast<int>(k);
    r.scene = cells[k].name;
    r.status = k % 2 == 0 ? BatchStatus::kExhausted : BatchStatus::kFound;
    if (r.status == BatchStatus::kFound) r.cf_transitions = static_cast<int>(10 + k);
    r.nodes_start_tree = static_cast<int>(k);
    r.nodes_goal_tree = 2;
    r.steps = 100;
    r.wall_time_s = 0.5;
    r.message = "m" + std::to_string(k);
    rows.push_back(r);
  }
  return rows;
}

// The pentagon's 20 cell scenes are the ordered pairs (i, j), i != j, in row-major order, each
// the original scene with only name, description and the two palm edges changed.
TEST(AtlasScenesTest, EveryOrderedPairOnceInRowMajorOrder) {
  const planner::Scene scene = Shipped("pentagon.yaml");
  const std::vector<planner::Scene> cells = AtlasScenes(scene);
  std::vector<std::pair<int, int>> expected;
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 5; ++j) {
      if (i != j) expected.emplace_back(i, j);
    }
  }
  ASSERT_EQ(cells.size(), expected.size());
  for (std::size_t k = 0; k < cells.size(); ++k) {
    const auto [i, j] = expected[k];
    EXPECT_EQ(cells[k].start.palm_edge, i);
    EXPECT_EQ(cells[k].goal.palm_edge, j);
    EXPECT_EQ(cells[k].name, scene.name + "-e" + std::to_string(i) + "-to-e" + std::to_string(j));
    EXPECT_EQ(cells[k].start.x, scene.start.x);
    EXPECT_EQ(cells[k].goal.x, scene.goal.x);
    EXPECT_EQ(cells[k].object, scene.object);
    EXPECT_EQ(cells[k].hand.fingers.size(), scene.hand.fingers.size());
    EXPECT_EQ(cells[k].planner.max_nodes, scene.planner.max_nodes);
    EXPECT_EQ(cells[k].g_ext_W, scene.g_ext_W);
  }
}

// A scene name too long for its cell names is refused, naming the longest cell name's length.
TEST(AtlasScenesTest, RefusesANameTooLongForItsCells) {
  planner::Scene scene = Shipped("triangle.yaml");
  scene.name = std::string(90, 'n');  // + "-e2-to-e1" = 99: fits
  EXPECT_EQ(AtlasScenes(scene).size(), 6u);
  scene.name = std::string(92, 'n');  // 101
  try {
    AtlasScenes(scene);
    FAIL() << "no error";
  } catch (const base::InputError& e) {
    EXPECT_CONTAINS(e.what(), "has 101 characters, at most 100");
  }
}

// The written files read back to the cell scenes' problems (names and edges); a second write
// leaves unchanged files alone (same modification time) and rewrites one that was changed.
TEST(WriteAtlasScenesTest, WritesReadableFilesAndKeepsUnchangedOnes) {
  const fs::path dir =
      fs::temp_directory_path() / ("regrasp-atlas-test-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const planner::Scene scene = Shipped("triangle.yaml");
  const std::vector<fs::path> files = WriteAtlasScenes(scene, dir / "scenes");
  const std::vector<planner::Scene> cells = AtlasScenes(scene);
  ASSERT_EQ(files.size(), cells.size());
  for (std::size_t k = 0; k < files.size(); ++k) {
    EXPECT_EQ(files[k], dir / "scenes" / (cells[k].name + ".yaml"));
    const planner::Scene back = formats::LoadSceneFile(files[k]);
    EXPECT_EQ(back.name, cells[k].name);
    EXPECT_EQ(back.start.palm_edge, cells[k].start.palm_edge);
    EXPECT_EQ(back.goal.palm_edge, cells[k].goal.palm_edge);
    EXPECT_EQ(back.object, scene.object);
  }
  const auto t0 = fs::last_write_time(files[0]);
  const auto t1 = fs::last_write_time(files[1]);
  std::ofstream(files[1], std::ios::app) << "# edited\n";
  // Make an unintended rewrite visible even on a file system with coarse time stamps.
  fs::last_write_time(files[0], t0 - std::chrono::hours(1));
  fs::last_write_time(files[1], t1 - std::chrono::hours(1));
  WriteAtlasScenes(scene, dir / "scenes");
  EXPECT_EQ(fs::last_write_time(files[0]), t0 - std::chrono::hours(1));
  EXPECT_NE(fs::last_write_time(files[1]), t1 - std::chrono::hours(1));
  std::ifstream in(files[1]);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str().find("# edited"), std::string::npos);
  fs::remove_all(dir);
}

// The matrix: n * n cells, row-major; the diagonal "same" with nothing else; cell (i, j) takes
// the row of its scene; a row out of place is a bug.
TEST(MakeAtlasTest, PlacesRowsAndFillsTheDiagonal) {
  const planner::Scene scene = Shipped("square.yaml");
  const std::vector<planner::Scene> cells = AtlasScenes(scene);
  const std::vector<BatchRow> rows = RowsFor(cells);
  const Atlas atlas = MakeAtlas(scene, "scenes/square.yaml", rows, "v1");
  EXPECT_EQ(atlas.edges, 4);
  ASSERT_EQ(atlas.cells.size(), 16u);
  int k = 0;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      const AtlasCell& c = atlas.cells[static_cast<std::size_t>(i * 4 + j)];
      EXPECT_EQ(c.start_edge, i);
      EXPECT_EQ(c.goal_edge, j);
      if (i == j) {
        EXPECT_EQ(c.status, std::nullopt);
        EXPECT_EQ(c.scene, "");
        EXPECT_FALSE(c.nodes_start_tree || c.steps || c.wall_time_s || c.cf_transitions);
        continue;
      }
      EXPECT_EQ(c.scene, AtlasCellName(scene.name, i, j));
      EXPECT_EQ(c.status, rows[k].status);
      EXPECT_EQ(c.nodes_start_tree, rows[k].nodes_start_tree);
      EXPECT_EQ(c.message, rows[k].message);
      ++k;
    }
  }
  std::vector<BatchRow> swapped = rows;
  std::swap(swapped[0].scene, swapped[1].scene);
  EXPECT_THROW(MakeAtlas(scene, "f", swapped, "v1"), base::InternalError);
  EXPECT_THROW(MakeAtlas(scene, "f", std::vector<BatchRow>(rows.begin(), rows.end() - 1), "v1"),
               base::InternalError);
}

// atlas.json: the header keys, n * n cells in row-major order with every key, nulls where a
// number is absent.
TEST(AtlasJsonTest, HoldsEveryCell) {
  const planner::Scene scene = Shipped("triangle.yaml");
  const Atlas atlas = MakeAtlas(scene, "scenes/triangle.yaml", RowsFor(AtlasScenes(scene)), "v1");
  const nlohmann::json j = nlohmann::json::parse(AtlasJson(atlas));
  EXPECT_EQ(j["format"], "regrasp.atlas/1");
  EXPECT_EQ(j["scene"], scene.name);
  EXPECT_EQ(j["scene_file"], "scenes/triangle.yaml");
  EXPECT_EQ(j["edges"], 3);
  EXPECT_EQ(j["engine_version"], "v1");
  ASSERT_EQ(j["cells"].size(), 9u);
  const std::vector<std::string> keys = {
      "start_edge",     "goal_edge",        "scene",           "status", "message",
      "cf_transitions", "nodes_start_tree", "nodes_goal_tree", "steps",  "wall_time_s"};
  for (int k = 0; k < 9; ++k) {
    const nlohmann::json& c = j["cells"][k];
    EXPECT_EQ(c["start_edge"], k / 3);
    EXPECT_EQ(c["goal_edge"], k % 3);
    for (const std::string& key : keys) EXPECT_TRUE(c.contains(key)) << key;
  }
  EXPECT_TRUE(j["cells"][0]["steps"].is_null());           // diagonal
  EXPECT_TRUE(j["cells"][1]["cf_transitions"].is_null());  // row 0: exhausted
  EXPECT_EQ(j["cells"][2]["cf_transitions"], 11);          // row 1: found, 10 + 1
  EXPECT_EQ(j["cells"][2]["scene"], AtlasCellName(scene.name, 0, 2));
}

// The text matrix and the CSV of a hand-made 3-edge atlas, by hand.
TEST(AtlasTextTest, PrintsTheMatrix) {
  Atlas atlas;
  atlas.scene = "tri";
  atlas.edges = 3;
  const char* statuses[9] = {"same",    "found",   "exhausted", "budget", "same",
                             "invalid", "crashed", "timeout",   "same"};
  for (int k = 0; k < 9; ++k) {
    AtlasCell c;
    c.start_edge = k / 3;
    c.goal_edge = k % 3;
    if (std::string(statuses[k]) != "same") c.status = ParseBatchStatus(statuses[k]);
    if (c.status == BatchStatus::kFound) c.cf_transitions = 17;
    if (c.status == BatchStatus::kInvalid) c.message = "bad, \"very\"";
    atlas.cells.push_back(c);
  }
  EXPECT_EQ(
      AtlasText(atlas),
      "atlas of tri (3 edges): rows = start edge, columns = goal edge\n"
      "        e0  e1  e2\n"
      "    e0   .  17   x\n"
      "    e1   b   .   !\n"
      "    e2   c   t   .\n"
      "number: found, with that many CF transitions; x exhausted, b budget, ! invalid, c crashed, "
      "t timeout, . same edge\n"
      "found 1, exhausted 1, budget 1, invalid 1, crashed 1, timeout 1 (of 6 ordered pairs)\n");
  const std::string csv = AtlasCsv(atlas);
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "start_edge,goal_edge,scene,status,message,cf_transitions,nodes_start_tree,nodes_goal_"
            "tree,steps,"
            "wall_time_s");
  EXPECT_CONTAINS(csv, "\n0,1,,found,,17,,,,\n");
  EXPECT_CONTAINS(csv, "\n1,2,,invalid,\"bad, \"\"very\"\"\",,,,,\n");
}

}  // namespace
}  // namespace regrasp::app
