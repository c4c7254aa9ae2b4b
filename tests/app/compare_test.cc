// Tests for regrasp/app/compare.h: the --methods list, planning every scene with every method
// (each cell what planning the scene with that method directly gives; bad files refused before
// any planning), and the CSV and Markdown outputs. The command end to end is
// tests/tools/compare_test.py.
#include "regrasp/app/compare.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <bit>
#include <charconv>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <regex>
#include <string>
#include <vector>

#include "regrasp/base/check.h"
#include "regrasp/formats/scene_file.h"
#include "regrasp/planner/planner.h"

namespace regrasp::app {
namespace {

namespace fs = std::filesystem;
using planner::PlannerMethod;
using planner::PlanStatus;

fs::path ShippedFile(const std::string& name) {
  return fs::path(REGRASP_SOURCE_DIR) / "scenes" / name;
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const base::InputError& e) {
    return e.what();
  }
  return "<no error>";
}

// The shortest text that reads back to `v` (std::to_chars).
std::string Shortest(double v) {
  char buf[64];
  const auto result = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, result.ptr);
}

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Two scenes, two methods: a found cell, exhausted and budget cells, a file name that needs
// quoting in CSV and a scene name holding a Markdown bar.
Comparison HandMade() {
  Comparison c;
  c.methods = {PlannerMethod::kThesis, PlannerMethod::kContact};
  CompareRow slide{"slide", "scenes/slide.yaml", {}};
  slide.cells.push_back({PlanStatus::kFound, "found: ...", 2, 0.5, 359, 0.25});
  slide.cells.push_back({PlanStatus::kExhausted, "exhausted: ...", 0, 0.0, 1200, 1.5});
  CompareRow odd{"odd|name", "dir,with comma/odd.yaml", {}};
  odd.cells.push_back({PlanStatus::kBudget, "budget: ...", 0, 0.0, 7, 0.125});
  odd.cells.push_back({PlanStatus::kBudget, "budget: ...", 0, 0.0, 8, 2.0});
  c.rows = {slide, odd};
  return c;
}

// The list keeps the order given; one method alone is a list too.
TEST(CompareTest, MethodListInOrder) {
  EXPECT_EQ(ParseMethodList("thesis,contact"),
            (std::vector<PlannerMethod>{PlannerMethod::kThesis, PlannerMethod::kContact}));
  EXPECT_EQ(ParseMethodList("contact,thesis"),
            (std::vector<PlannerMethod>{PlannerMethod::kContact, PlannerMethod::kThesis}));
  EXPECT_EQ(ParseMethodList("contact"), (std::vector<PlannerMethod>{PlannerMethod::kContact}));
}

// An empty list or item, an unknown word and a repeated method name the option and the value.
TEST(CompareTest, BadMethodListsNameTheValue) {
  const auto error = [](std::string_view text) {
    return ErrorOf([&] { (void)ParseMethodList(text); });
  };
  EXPECT_EQ(error("thesis,rrt"),
            "--methods thesis,rrt: unknown method 'rrt' (expected thesis or contact)");
  EXPECT_EQ(error("Thesis"),
            "--methods Thesis: unknown method 'Thesis' (expected thesis or contact)");
  EXPECT_EQ(error("thesis,thesis"), "--methods thesis,thesis: method 'thesis' listed twice");
  for (const std::string_view text : {"", "thesis,", ",contact", "thesis,,contact"}) {
    EXPECT_TRUE(std::regex_search(error(text),
                                  std::regex("^--methods .*: expected a comma-separated list")))
        << text << ": " << error(text);
  }
}

// CSV: the header names every method's columns in the order asked for; cf_transitions and the
// path length (degrees) only for found cells; RFC 4180 quoting; shortest round-trip numbers.
TEST(CompareTest, CsvLayout) {
  EXPECT_EQ(CompareCsv(HandMade()),
            "scene,file,thesis_status,thesis_cf_transitions,thesis_joint_path_deg,thesis_steps,"
            "thesis_wall_time_s,contact_status,contact_cf_transitions,contact_joint_path_deg,"
            "contact_steps,"
            "contact_wall_time_s\n"
            "slide,scenes/slide.yaml,found,2," +
                Shortest(geometry::RadToDeg(0.5)) +
                ",359,0.25,exhausted,,,1200,1.5\n"
                "odd|name,\"dir,with comma/odd.yaml\",budget,,,7,0.125,budget,,,8,2\n");
  Comparison one = HandMade();
  one.methods = {PlannerMethod::kContact};
  for (CompareRow& row : one.rows) row.cells.resize(1);
  EXPECT_EQ(CompareCsv(one).substr(0, CompareCsv(one).find('\n')),
            "scene,file,contact_status,contact_cf_transitions,contact_joint_path_deg,contact_steps,"
            "contact_wall_time_s");
}

// Markdown: a table row per scene (bars escaped, two decimals), the found count per method and
// the number of scenes whose statuses differ.
TEST(CompareTest, MarkdownLayout) {
  const std::string md = CompareMarkdown(HandMade());
  EXPECT_EQ(md.substr(0, md.find('\n')), "# Planner methods compared");
  EXPECT_NE(md.find("2 scenes, each planned with thesis and contact"), std::string::npos) << md;
  EXPECT_NE(
      md.find(
          "| scene | thesis status | CF | path (deg) | steps | time (s) | contact status | CF | "
          "path (deg) | steps | time (s) "
          "|\n|---|---|---:|---:|---:|---:|---|---:|---:|---:|---:|\n"),
      std::string::npos)
      << md;
  EXPECT_NE(md.find("| slide | found | 2 | 28.65 | 359 | 0.25 | exhausted |  |  | 1200 | 1.50 |\n"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| odd\\|name | budget |  |  | 7 | 0.12 | budget |  |  | 8 | 2.00 |\n"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("\nFound: thesis 1 of 2, contact 0 of 2. The statuses differ in 1 scene.\n"),
            std::string::npos)
      << md;
  EXPECT_EQ(md.back(), '\n');
}

// A temporary directory, removed afterwards.
class CompareDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    root_ = fs::temp_directory_path() /
            ("regrasp_compare_test_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(root_, ec);
  }
  fs::path root_;
};

// Each cell is what planning the scene with that method gives (status, message, CF transitions,
// steps and path length bit for bit: the searches end on their own or on max_nodes, never on
// time), rows in file order, cells in method order, one progress call per plan. The slide is
// found; the square, its node budget cut to 5, ends on max_nodes.
TEST_F(CompareDirTest, CellsArePlansOfEachMethod) {
  std::string square = ReadFile(ShippedFile("square.yaml"));
  ASSERT_NE(square.find("  max_nodes: 20000\n"), std::string::npos);
  square.replace(square.find("  max_nodes: 20000\n"), 19, "  max_nodes: 5\n");
  std::ofstream(root_ / "square-5.yaml") << square;
  const std::vector<fs::path> files = {ShippedFile("heptagon-slide.yaml"), root_ / "square-5.yaml"};
  const std::vector<PlannerMethod> methods = {PlannerMethod::kContact, PlannerMethod::kThesis};
  std::vector<std::string> calls;
  const Comparison c = CompareScenes(files, methods, [&](const CompareRow& row, std::size_t k) {
    EXPECT_EQ(row.cells.size(), k + 1);
    calls.push_back(row.scene + " " + std::string(planner::ToString(methods[k])));
  });
  EXPECT_EQ(c.methods, methods);
  ASSERT_EQ(c.rows.size(), 2u);
  EXPECT_EQ(calls, (std::vector<std::string>{"heptagon-slide contact", "heptagon-slide thesis",
                                             "square-0-to-1 contact", "square-0-to-1 thesis"}));
  for (std::size_t i = 0; i < files.size(); ++i) {
    planner::Scene scene = formats::LoadSceneFile(files[i]);
    EXPECT_EQ(c.rows[i].scene, scene.name);
    EXPECT_EQ(c.rows[i].file, files[i].string());
    ASSERT_EQ(c.rows[i].cells.size(), 2u);
    for (std::size_t k = 0; k < methods.size(); ++k) {
      SCOPED_TRACE(scene.name + " " + std::string(planner::ToString(methods[k])));
      scene.planner.method = methods[k];
      const planner::Plan plan = planner::PlanScene(scene);
      const CompareCell& cell = c.rows[i].cells[k];
      EXPECT_EQ(cell.status, plan.status);
      EXPECT_EQ(cell.message, plan.message);
      EXPECT_EQ(cell.cf_transitions, plan.stats.cf_transitions);
      EXPECT_EQ(cell.steps, plan.stats.steps);
      EXPECT_EQ(std::bit_cast<std::uint64_t>(cell.joint_path_rad),
                std::bit_cast<std::uint64_t>(plan.stats.joint_path_rad));
      EXPECT_GE(cell.wall_time_s, 0.0);
    }
  }
  // The thesis method finds the shipped slide (as plan_test.py asserts); the cut square runs out.
  EXPECT_EQ(c.rows[0].cells[1].status, PlanStatus::kFound);
  EXPECT_GT(c.rows[0].cells[1].joint_path_rad, 0.0);
  EXPECT_EQ(c.rows[1].cells[1].status, PlanStatus::kBudget);
}

// A file that does not load is refused, naming it, before anything is planned; so are empty
// lists.
TEST(CompareTest, BadFilesAreRefusedBeforePlanning) {
  int plans = 0;
  const auto count = [&plans](const CompareRow&, std::size_t) { ++plans; };
  const std::vector<PlannerMethod> both = {PlannerMethod::kThesis, PlannerMethod::kContact};
  const std::string missing = ErrorOf([&] {
    (void)CompareScenes({ShippedFile("triangle.yaml"), "no/such/scene.yaml"}, both, count);
  });
  EXPECT_TRUE(
      std::regex_search(missing, std::regex("^no/such/scene\\.yaml: cannot read scene file: ")))
      << missing;
  EXPECT_EQ(plans, 0);
  EXPECT_EQ(ErrorOf([&] { (void)CompareScenes({}, both, count); }),
            "compare: no scene files given");
  EXPECT_EQ(ErrorOf([&] { (void)CompareScenes({ShippedFile("triangle.yaml")}, {}, count); }),
            "compare: no planner methods given");
  EXPECT_EQ(plans, 0);
}

// The two files land in the directory (created with its parents) with the renderers' text; an
// --out that is a file is refused.
TEST_F(CompareDirTest, WritesBothFiles) {
  const Comparison c = HandMade();
  WriteCompareFiles(c, root_ / "a" / "b");
  EXPECT_EQ(ReadFile(root_ / "a" / "b" / "compare.csv"), CompareCsv(c));
  EXPECT_EQ(ReadFile(root_ / "a" / "b" / "compare.md"), CompareMarkdown(c));
  std::ofstream(root_ / "file") << "mine\n";
  EXPECT_EQ(ErrorOf([&] { WriteCompareFiles(c, root_ / "file"); }),
            "--out " + (root_ / "file").string() + ": exists and is not a directory");
  EXPECT_EQ(ReadFile(root_ / "file"), "mine\n");
}

}  // namespace
}  // namespace regrasp::app
