// Tests for regrasp/app/batch.h: scene discovery (order, dedupe, other regrasp formats), name
// clashes, sharding, the summary CSV and row JSON, resume decisions and merging. The process side
// of RunBatch is tested end to end in tests/tools/batch_test.py.
#include "regrasp/app/batch.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "app/app_test_files.h"
#include "regrasp/base/check.h"
#include "regrasp/base/sha256.h"

namespace regrasp::app {
namespace {

namespace fs = std::filesystem;

using testing::Read;
using testing::TempDir;
using testing::Write;

// The shipped triangle scene with another name.
std::string TriangleNamed(const std::string& name) {
  std::string text = Read(fs::path(REGRASP_SOURCE_DIR) / "scenes" / "triangle.yaml");
  const std::string key = "name: triangle-0-to-1";
  const std::size_t at = text.find(key);
  EXPECT_NE(at, std::string::npos);
  return text.replace(at, key.size(), "name: " + name);
}

BatchRow PlannedRow(int index, const std::string& scene) {
  BatchRow r;
  r.index = index;
  r.scene = scene;
  r.file = "scenes/" + scene + ".yaml";
  r.scene_sha256 = base::Sha256Hex(scene);
  r.status = BatchStatus::kExhausted;
  r.message = "exhausted: neither tree can add a node";
  r.nodes_start_tree = 8 + index;
  r.nodes_goal_tree = 9;
  r.steps = 1647;
  r.wall_time_s = 0.25 * index;
  r.method = "contact";
  r.engine_version = "0.2.0+abc";
  return r;
}

// --- Discovery ----------------------------------------------------------------------------

// Arguments in order; directories recursively, sorted component by component ("a/" before
// "a-b/"); only *.yaml; another regrasp format left out; a file reached twice (again by name,
// through "./" and through a symbolic link) is kept once, at its first position.
TEST(FindSceneFilesTest, OrdersDedupesAndLeavesOutOtherFormats) {
  TempDir tmp;
  const fs::path d = tmp.path() / "d";
  Write(d / "b.yaml", "x");
  Write(d / "a" / "x.yaml", "x");
  Write(d / "a" / "sub" / "z.yaml", "x");
  Write(d / "a-b" / "y.yaml", "x");
  Write(d / "notes.txt", "x");
  Write(d / "c.yml", "x");
  Write(d / "exp.yaml", "# an experiment\nformat: regrasp.experiment/1\nname: e\n");
  Write(d / "scene.yaml", "format: \"regrasp.scene/1\"\nname: s\n");
  fs::create_symlink(d / "b.yaml", d / "link.yaml");

  std::vector<fs::path> not_scenes;
  const std::string ds = d.string();
  const std::vector<fs::path> found =
      FindSceneFiles({ds + "/b.yaml", ds, ds + "/./a/x.yaml"}, &not_scenes);
  const std::vector<fs::path> expected = {d / "b.yaml", d / "a" / "sub" / "z.yaml",
                                          d / "a" / "x.yaml", d / "a-b" / "y.yaml",
                                          d / "scene.yaml"};
  EXPECT_EQ(found, expected);
  EXPECT_EQ(not_scenes, std::vector<fs::path>{d / "exp.yaml"});
}

// A file named explicitly is taken whatever its extension or format.
TEST(FindSceneFilesTest, TakesANamedFileAsItIs) {
  TempDir tmp;
  Write(tmp.path() / "exp.txt", "format: regrasp.experiment/1\n");
  EXPECT_EQ(FindSceneFiles({(tmp.path() / "exp.txt").string()}),
            std::vector<fs::path>{tmp.path() / "exp.txt"});
}

// A missing argument is one error naming it.
TEST(FindSceneFilesTest, RefusesAMissingArgument) {
  try {
    FindSceneFiles({"/nonexistent/scenes"});
    FAIL() << "no error";
  } catch (const base::InputError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/scenes: no such file or directory");
  }
}

// Names come from the files; a file that does not load is invalid under its stem; the second
// user of a name and a name reserved for the batch's own files are invalid; hashes are of the
// bytes; indices are positions.
TEST(LoadBatchScenesTest, NamesHashesAndProblems) {
  TempDir tmp;
  const fs::path d = tmp.path();
  Write(d / "one.yaml", TriangleNamed("tri"));
  Write(d / "broken.yaml", "format: regrasp.scene/1\nname: [\n");
  Write(d / "two.yaml", TriangleNamed("tri"));
  Write(d / "three.yaml", TriangleNamed("summary-0-of-2.csv"));
  Write(d / "four.yaml", TriangleNamed("x.partial"));
  const std::vector<BatchScene> s = LoadBatchScenes(
      {d / "one.yaml", d / "broken.yaml", d / "two.yaml", d / "three.yaml", d / "four.yaml"});
  ASSERT_EQ(s.size(), 5u);
  for (int k = 0; k < 5; ++k) EXPECT_EQ(s[k].index, k);
  EXPECT_EQ(s[0].name, "tri");
  EXPECT_EQ(s[0].problem, "");
  EXPECT_EQ(s[0].sha256, base::Sha256Hex(TriangleNamed("tri")));
  EXPECT_EQ(s[1].name, "broken");
  EXPECT_CONTAINS(s[1].problem, "broken.yaml:");
  EXPECT_EQ(s[2].name, "tri");
  EXPECT_EQ(s[2].problem, "scene name tri is also used by " + (d / "one.yaml").string());
  EXPECT_CONTAINS(s[3].problem, "reserved");
  EXPECT_CONTAINS(s[4].problem, "reserved");
  // The file's planner.method, when it loads (TriangleNamed gives none: the default).
  EXPECT_EQ(s[0].method, planner::PlannerMethod::kContact);
  EXPECT_EQ(s[1].method, std::nullopt);
}

// A scene file's planner.method is read into its BatchScene.
TEST(LoadBatchScenesTest, ReadsEachFilesMethod) {
  TempDir tmp;
  std::string thesis = TriangleNamed("tri");
  ASSERT_NE(thesis.find("planner:\n"), std::string::npos);
  thesis.replace(thesis.find("planner:\n"), 9, "planner:\n  method: thesis\n");
  Write(tmp.path() / "t.yaml", thesis);
  EXPECT_EQ(LoadBatchScenes({tmp.path() / "t.yaml"})[0].method, planner::PlannerMethod::kThesis);
}

// --- Shards -------------------------------------------------------------------------------

// I/N parses; every malformed or out-of-range value is one error starting with the option.
TEST(ShardTest, ParsesAndValidates) {
  const Shard s = ParseShard("2/5");
  EXPECT_EQ(s.index, 2);
  EXPECT_EQ(s.count, 5);
  for (const char* bad :
       {"5/5", "-1/3", "1/0", "a/b", "3", "1/2/3", "", "1/", "/2", " 1/2", "1/100001"}) {
    try {
      ParseShard(bad);
      ADD_FAILURE() << "accepted " << bad;
    } catch (const base::InputError& e) {
      EXPECT_CONTAINS(e.what(), std::string("--shard ") + bad + ":") << bad;
    }
  }
}

// For N = 1..7 and lists of 0..30 scenes: every scene is in exactly one shard, the union is the
// list, slices differ in size by at most one, and shard I holds exactly the indices = I mod N.
TEST(ShardTest, ShardsPartitionTheListExactly) {
  for (int n = 1; n <= 7; ++n) {
    for (int m = 0; m <= 30; ++m) {
      std::vector<int> owner(static_cast<std::size_t>(m), -1);
      std::vector<int> sizes(static_cast<std::size_t>(n), 0);
      for (int i = 0; i < n; ++i) {
        for (int k = 0; k < m; ++k) {
          if (!InShard(k, {i, n})) continue;
          EXPECT_EQ(owner[k], -1) << "scene " << k << " in shards " << owner[k] << " and " << i
                                  << " of " << n;
          owner[k] = i;
          ++sizes[i];
        }
      }
      for (int k = 0; k < m; ++k)
        EXPECT_EQ(owner[k], k % n) << "scene " << k << " of " << m << ", N " << n;
      const auto [lo, hi] = std::minmax_element(sizes.begin(), sizes.end());
      EXPECT_LE(*hi - *lo, 1) << "N " << n << ", " << m << " scenes";
    }
  }
}

// Summary file names: summary.csv unsharded, summary-I-of-N.csv otherwise, and back; other
// spellings are not shard summaries.
TEST(ShardTest, SummaryFileNamesRoundTrip) {
  EXPECT_EQ(SummaryFileName({0, 1}), "summary.csv");
  EXPECT_EQ(SummaryFileName({3, 8}), "summary-3-of-8.csv");
  for (const Shard s : {Shard{0, 1}, Shard{0, 2}, Shard{1, 2}, Shard{9, 10}}) {
    const auto back = ShardOfSummaryFile(SummaryFileName(s));
    ASSERT_TRUE(back.has_value());
    EXPECT_EQ(back->index, s.index);
    EXPECT_EQ(back->count, s.count);
  }
  for (const char* other : {"summary-01-of-2.csv", "summary-2-of-2.csv", "summary-0-of-1.csv",
                            "summary-a-of-2.csv", "summary.csv.tmp", "results.csv"}) {
    EXPECT_FALSE(ShardOfSummaryFile(other).has_value()) << other;
  }
}

// --- Rows ---------------------------------------------------------------------------------

// The CSV text by hand: RFC 4180 quoting of a message with a comma and quotes and of a file
// name with a comma; empty cells for the numbers a row does not have.
TEST(SummaryCsvTest, QuotesAsRfc4180) {
  BatchRow found = PlannedRow(0, "hept");
  found.status = BatchStatus::kFound;
  found.cf_transitions = 17;
  found.message = "found: say \"hi\", then go";
  found.file = "my,scenes/hept.yaml";
  found.wall_time_s = 0.5;
  found.scene_sha256 = "ab";
  BatchRow invalid;
  invalid.index = 1;
  invalid.scene = "bad";
  invalid.file = "bad.yaml";
  invalid.status = BatchStatus::kInvalid;
  invalid.message = "bad.yaml:1:1: format: missing";
  invalid.engine_version = "v";
  found.method = "thesis";
  EXPECT_EQ(SummaryCsv({found, invalid}),
            std::string(kSummaryHeader) + "\n" +
                "0,hept,\"my,scenes/hept.yaml\",ab,found,\"found: say \"\"hi\"\", then "
                "go\",17,8,9,1647,0.5,thesis,"
                "0.2.0+abc\n"
                "1,bad,bad.yaml,,invalid,bad.yaml:1:1: format: missing,,,,,,,v\n");
}

// Writing then parsing gives the rows back exactly, CR/LF inside quotes and all, wall times
// that need 17 digits included; CRLF line ends are read too.
TEST(SummaryCsvTest, RoundTrips) {
  std::vector<BatchRow> rows;
  for (int k = 0; k < 6; ++k) rows.push_back(PlannedRow(k, "scene-" + std::to_string(k)));
  rows[1].status = BatchStatus::kFound;
  rows[1].cf_transitions = 3;
  rows[2].message = "line one\r\nline \"two\", three";
  rows[3].wall_time_s = 0.1 + 0.2;
  rows[4].status = BatchStatus::kTimeout;
  rows[4].nodes_start_tree.reset();
  rows[4].nodes_goal_tree.reset();
  rows[4].steps.reset();
  rows[5].status = BatchStatus::kInvalid;
  rows[5].wall_time_s.reset();
  rows[5].scene_sha256.clear();
  rows[5].method.clear();  // not known: a file that does not load
  rows[1].method = "thesis";
  const std::string csv = SummaryCsv(rows);
  EXPECT_EQ(ParseSummaryCsv(csv, "s.csv"), rows);
  std::string crlf;
  for (char c : csv) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  // Only the record ends become CRLF; the quoted CR LF in row 2's message becomes CR CR LF,
  // which is that field's content, so compare the other rows.
  const std::vector<BatchRow> back = ParseSummaryCsv(crlf, "s.csv");
  ASSERT_EQ(back.size(), rows.size());
  for (std::size_t k = 0; k < rows.size(); ++k) {
    if (k != 2) {
      EXPECT_EQ(back[k], rows[k]) << k;
    }
  }
}

// Malformed summaries are one error naming the file, the line and the column.
TEST(SummaryCsvTest, RefusesMalformedFiles) {
  const std::string header = std::string(kSummaryHeader) + "\n";
  const std::string good = SummaryCsv({PlannedRow(0, "a")}).substr(header.size());
  struct Case {
    std::string text, message;
  };
  const std::vector<Case> cases = {
      {"", "s.csv: empty file"},
      {"index,scene\n", "s.csv:1: not a regrasp batch summary"},
      {header + "0,a,b\n", "s.csv:2: expected 13 fields, got 3"},
      {header + good + "x" + good, "s.csv:3: index: expected a whole number >= 0, got 'x0'"},
      {header + "0,a,f,h,lost,m,,,,,,,v\n", "s.csv:2: status: expected found, exhausted"},
      {header + "0,a,f,h,found,m,two,,,,,,v\n", "s.csv:2: cf_transitions: expected a whole number"},
      {header + "0,a,f,h,found,m,,,,,-1,,v\n",
       "s.csv:2: wall_time_s: expected a number of seconds"},
      {header + "0,a,f,h,found,m,,,,,,rrt,v\n",
       "s.csv:2: method: expected thesis, contact or empty (not known), got 'rrt'"},
      {header + "0,a,f,h,found,\"m,,,,,,,v\n", "s.csv:2: unterminated quoted field"},
      {header + "0,a,f,h,found,\"m\"x,,,,,,,v\n", "s.csv:2: text after a closing quote"},
      // A summary from before the method column: its header is not this one.
      {"index,scene,file,scene_sha256,status,message,cf_transitions,nodes_start_tree,nodes_goal_"
       "tree,steps,"
       "wall_time_s,engine_version\n" +
           good,
       "s.csv:1: not a regrasp batch summary: the header must be"},
  };
  for (const Case& c : cases) {
    try {
      ParseSummaryCsv(c.text, "s.csv");
      ADD_FAILURE() << "accepted: " << c.text;
    } catch (const base::InputError& e) {
      EXPECT_CONTAINS(e.what(), c.message) << c.text;
    }
  }
}

// batch-row.json gives the row back exactly, absent numbers as null.
TEST(BatchRowJsonTest, RoundTrips) {
  BatchRow r = PlannedRow(4, "sq");
  r.wall_time_s = 0.1 + 0.2;
  EXPECT_EQ(ParseBatchRowJson(BatchRowJson(r), "r.json"), r);
  r.status = BatchStatus::kInvalid;
  r.nodes_start_tree.reset();
  r.wall_time_s.reset();
  EXPECT_EQ(ParseBatchRowJson(BatchRowJson(r), "r.json"), r);
  EXPECT_CONTAINS(BatchRowJson(r), "\"nodes_start_tree\": null");
  EXPECT_CONTAINS(BatchRowJson(r), "\"method\": \"contact\",\n  \"engine_version\"");
  EXPECT_THROW(ParseBatchRowJson("{\"format\": \"other\"}", "r.json"), base::InputError);
  EXPECT_THROW(ParseBatchRowJson("not json", "r.json"), base::InputError);
}

// batch-row.json's exact text, by hand: the format, then the columns of summary.csv by name.
TEST(BatchRowJsonTest, ExactText) {
  BatchRow r = PlannedRow(2, "sq");
  r.status = BatchStatus::kFound;
  r.cf_transitions = 4;
  r.scene_sha256 = "ab";
  EXPECT_EQ(BatchRowJson(r),
            "{\n"
            "  \"format\": \"regrasp.batch-row/1\",\n"
            "  \"index\": 2,\n"
            "  \"scene\": \"sq\",\n"
            "  \"file\": \"scenes/sq.yaml\",\n"
            "  \"scene_sha256\": \"ab\",\n"
            "  \"status\": \"found\",\n"
            "  \"message\": \"exhausted: neither tree can add a node\",\n"
            "  \"cf_transitions\": 4,\n"
            "  \"nodes_start_tree\": 10,\n"
            "  \"nodes_goal_tree\": 9,\n"
            "  \"steps\": 1647,\n"
            "  \"wall_time_s\": 0.5,\n"
            "  \"method\": \"contact\",\n"
            "  \"engine_version\": \"0.2.0+abc\"\n"
            "}\n");
}

// A row recorded before the method was reads with method ""; a method that is not one is refused.
TEST(BatchRowJsonTest, MethodKey) {
  const BatchRow r = PlannedRow(4, "sq");
  auto j = nlohmann::json::parse(BatchRowJson(r));
  j.erase("method");
  EXPECT_EQ(ParseBatchRowJson(j.dump(), "r.json").method, "");
  j["method"] = "rrt";
  try {
    (void)ParseBatchRowJson(j.dump(), "r.json");
    ADD_FAILURE() << "accepted method rrt";
  } catch (const base::InputError& e) {
    EXPECT_STREQ(e.what(), "r.json: method: expected thesis, contact or empty");
  }
}

// --- Resume -------------------------------------------------------------------------------

constexpr planner::PlannerMethod kContact = planner::PlannerMethod::kContact;
constexpr planner::PlannerMethod kThesis = planner::PlannerMethod::kThesis;

// Nothing there: plan. A folder without a recorded row: not the batch's. The same hash: skip,
// with the recorded row. Another hash, --force, a crashed row or an unreadable row: plan again.
TEST(DecideResumeTest, DecidesFromTheRecordedRow) {
  TempDir tmp;
  const fs::path dir = tmp.path() / "sq";
  EXPECT_EQ(DecideResume(dir, "sq", "h1", kContact, false).action, ResumeAction::kPlan);
  fs::create_directories(dir);
  EXPECT_EQ(DecideResume(dir, "sq", "h1", kContact, false).action, ResumeAction::kForeign);

  BatchRow r = PlannedRow(0, "sq");
  r.scene_sha256 = "h1";
  Write(dir / "batch-row.json", BatchRowJson(r));
  const ResumeDecision skip = DecideResume(dir, "sq", "h1", kContact, false);
  EXPECT_EQ(skip.action, ResumeAction::kSkip);
  ASSERT_TRUE(skip.recorded.has_value());
  EXPECT_EQ(*skip.recorded, r);

  const ResumeDecision changed = DecideResume(dir, "sq", "h2", kContact, false);
  EXPECT_EQ(changed.action, ResumeAction::kReplan);
  EXPECT_EQ(changed.reason, "scene file changed since it was planned");
  EXPECT_EQ(DecideResume(dir, "sq", "h1", kContact, true).reason, "--force");
  EXPECT_EQ(DecideResume(dir, "other", "h1", kContact, false).action, ResumeAction::kReplan);

  r.status = BatchStatus::kCrashed;
  Write(dir / "batch-row.json", BatchRowJson(r));
  EXPECT_EQ(DecideResume(dir, "sq", "h1", kContact, false).action, ResumeAction::kReplan);
  Write(dir / "batch-row.json", "{");
  EXPECT_EQ(DecideResume(dir, "sq", "h1", kContact, false).action, ResumeAction::kReplan);
}

// The same bytes planned with another method are refused (kOtherMethod, saying both), never
// skipped or silently replaced; --force replans; another hash is a changed file whatever the
// method; a row that does not say its method (an older batch) is planned again.
TEST(DecideResumeTest, AnotherMethodIsRefused) {
  TempDir tmp;
  const fs::path dir = tmp.path() / "sq";
  fs::create_directories(dir);
  BatchRow r = PlannedRow(0, "sq");
  r.scene_sha256 = "h1";
  r.method = "thesis";
  Write(dir / "batch-row.json", BatchRowJson(r));
  EXPECT_EQ(DecideResume(dir, "sq", "h1", kThesis, false).action, ResumeAction::kSkip);
  const ResumeDecision other = DecideResume(dir, "sq", "h1", kContact, false);
  EXPECT_EQ(other.action, ResumeAction::kOtherMethod);
  EXPECT_EQ(other.reason, "planned with method thesis, this run plans with contact");
  EXPECT_FALSE(other.recorded.has_value());
  EXPECT_EQ(DecideResume(dir, "sq", "h1", kContact, true).action, ResumeAction::kReplan);
  EXPECT_EQ(DecideResume(dir, "sq", "h2", kContact, false).reason,
            "scene file changed since it was planned");
  r.method.clear();
  Write(dir / "batch-row.json", BatchRowJson(r));
  const ResumeDecision older = DecideResume(dir, "sq", "h1", kThesis, false);
  EXPECT_EQ(older.action, ResumeAction::kReplan);
  EXPECT_CONTAINS(older.reason, "does not say which planner method");
}

// --- Merge --------------------------------------------------------------------------------

std::vector<BatchRow> TenRows() {
  std::vector<BatchRow> rows;
  for (int k = 0; k < 10; ++k) rows.push_back(PlannedRow(k, "s" + std::to_string(k)));
  rows[3].status = BatchStatus::kInvalid;
  rows[7].status = BatchStatus::kInvalid;
  rows[7].scene = "s3";  // an invalid row may repeat a name: that is how a clash is reported
  return rows;
}

std::vector<SummaryInput> Shards(const std::vector<BatchRow>& rows, int n) {
  std::vector<SummaryInput> inputs;
  for (int i = 0; i < n; ++i) {
    SummaryInput in;
    in.shard = Shard{i, n};
    in.source = SummaryFileName({i, n});
    for (const BatchRow& r : rows) {
      if (InShard(r.index, {i, n})) in.rows.push_back(r);
    }
    inputs.push_back(in);
  }
  return inputs;
}

// Shards given in any order merge to the unsharded rows in their order, with no warning.
TEST(MergeSummariesTest, GivesTheUnshardedOrder) {
  const std::vector<BatchRow> rows = TenRows();
  for (int n = 1; n <= 4; ++n) {
    std::vector<SummaryInput> inputs = Shards(rows, n);
    std::reverse(inputs.begin(), inputs.end());
    const MergeResult m = MergeSummaries(inputs, false);
    EXPECT_EQ(m.rows, rows) << n << " shards";
    EXPECT_TRUE(m.warnings.empty()) << n << " shards";
  }
}

// A shard not given is a warning naming it and the missing indices, not an error.
TEST(MergeSummariesTest, WarnsAboutMissingShards) {
  std::vector<SummaryInput> inputs = Shards(TenRows(), 3);
  inputs.erase(inputs.begin() + 1);
  const MergeResult m = MergeSummaries(inputs, false);
  EXPECT_EQ(m.rows.size(), 7u);
  ASSERT_EQ(m.warnings.size(), 2u);
  EXPECT_CONTAINS(m.warnings[0], "(1, 4, 7)");
  EXPECT_CONTAINS(m.warnings[1], "shard(s) 1 of 3");
}

// Refused, each with its own message: the same index twice, an index in the wrong shard, two
// shard counts, one scene planned twice, mixed engine versions (accepted when allowed).
TEST(MergeSummariesTest, RefusesInconsistentInputs) {
  const std::vector<BatchRow> rows = TenRows();
  auto refused = [](const std::vector<SummaryInput>& inputs, const std::string& pattern) {
    try {
      MergeSummaries(inputs, false);
      ADD_FAILURE() << "accepted; expected " << pattern;
    } catch (const base::InputError& e) {
      EXPECT_CONTAINS(e.what(), pattern);
    }
  };
  std::vector<SummaryInput> twice = Shards(rows, 2);
  twice.push_back(twice[0]);
  refused(twice, "index 0 appears twice");

  std::vector<SummaryInput> wrong = Shards(rows, 2);
  wrong[0].rows.push_back(rows[1]);
  wrong[1].rows.erase(wrong[1].rows.begin());
  refused(wrong, "does not belong to shard 0/2");

  std::vector<SummaryInput> counts = Shards(rows, 2);
  counts[1] = Shards(rows, 3)[1];
  refused(counts, "a slice of 3 shards");

  std::vector<SummaryInput> dup = Shards(rows, 1);
  dup[0].rows[5].scene = "s4";
  refused(dup, "scene s4 appears twice");

  std::vector<SummaryInput> mixed = Shards(rows, 2);
  mixed[1].rows[0].engine_version = "0.3.0+def";
  refused(mixed, "different engine versions");
  EXPECT_EQ(MergeSummaries(mixed, true).rows.size(), rows.size());
}

// Rows of two methods merge (each row says its method) with a warning counting both; rows whose
// method is not known do not count.
TEST(MergeSummariesTest, WarnsAboutMixedMethods) {
  std::vector<BatchRow> rows = TenRows();
  rows[3].method.clear();
  EXPECT_TRUE(MergeSummaries(Shards(rows, 2), false).warnings.empty());
  rows[1].method = "thesis";
  rows[5].method = "thesis";
  const MergeResult m = MergeSummaries(Shards(rows, 2), false);
  EXPECT_EQ(m.rows, rows);
  ASSERT_EQ(m.warnings.size(), 1u);
  EXPECT_CONTAINS(m.warnings[0],
                  "the rows were planned with different methods: contact (7 rows, first in "
                  "summary-0-of-2.csv), thesis (2 rows, first in summary-1-of-2.csv)");
}

// Directories: their shard summaries (sorted by I) or their summary.csv; both at once, or none,
// is an error.
TEST(ReadSummaryInputsTest, ReadsDirectoriesAndFiles) {
  TempDir tmp;
  const std::vector<BatchRow> rows = TenRows();
  const fs::path shared = tmp.path() / "shared";
  for (const SummaryInput& in : Shards(rows, 3)) Write(shared / in.source, SummaryCsv(in.rows));
  Write(shared / "notes.csv", "x");
  const std::vector<SummaryInput> read = ReadSummaryInputs({shared.string()});
  ASSERT_EQ(read.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(read[i].source, (shared / SummaryFileName({i, 3})).string());
    ASSERT_TRUE(read[i].shard.has_value());
    EXPECT_EQ(read[i].shard->index, i);
  }
  EXPECT_EQ(MergeSummaries(read, false).rows, rows);

  Write(tmp.path() / "one" / "summary.csv", SummaryCsv(rows));
  const auto plain = ReadSummaryInputs({(tmp.path() / "one").string()});
  ASSERT_EQ(plain.size(), 1u);
  EXPECT_EQ(plain[0].rows, rows);

  Write(shared / "summary.csv", SummaryCsv(rows));
  EXPECT_THROW(ReadSummaryInputs({shared.string()}), base::InputError);
  fs::create_directories(tmp.path() / "empty");
  try {
    ReadSummaryInputs({(tmp.path() / "empty").string()});
    FAIL() << "no error";
  } catch (const base::InputError& e) {
    EXPECT_CONTAINS(e.what(), "no summary.csv or summary-I-of-N.csv");
  }
}

}  // namespace
}  // namespace regrasp::app
