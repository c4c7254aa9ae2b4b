// Tests for regrasp/app/batch_worker.h: the worker's arguments (written and read back, refused
// when malformed), its result record (exact text, round trip, refusals), the exit statuses, and
// the worker itself on a shipped scene (its record against the plan.json it wrote) and on bad
// input. The runner's side (crashes, timeouts, garbage on stdout) is tested end to end with
// planted workers in tests/tools/batch_test.py.
#include "regrasp/app/batch_worker.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "app/app_test_files.h"
#include "regrasp/base/check.h"

namespace regrasp::app {
namespace {

namespace fs = std::filesystem;

using testing::TempDir;

nlohmann::json ReadJson(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return nlohmann::json::parse(in);
}

const fs::path kTriangle = testing::ShippedScene("triangle.yaml");

// --- Arguments ----------------------------------------------------------------------------

// The argument list as the runner passes it, by hand; without the command it reads back.
TEST(BatchWorkerArgumentsTest, WritesAndReadsBack) {
  const BatchWorkerRequest plain{"corpus/a.yaml", "out/a.partial", std::nullopt};
  EXPECT_EQ(BatchWorkerArguments(plain),
            (std::vector<std::string>{"batch-worker", "corpus/a.yaml", "out/a.partial"}));
  const BatchWorkerRequest thesis{"b.yaml", "o/b.partial", planner::PlannerMethod::kThesis};
  const std::vector<std::string> args = BatchWorkerArguments(thesis);
  EXPECT_EQ(args, (std::vector<std::string>{"batch-worker", "b.yaml", "o/b.partial", "--method",
                                            "thesis"}));
  for (const BatchWorkerRequest& r : {plain, thesis}) {
    std::vector<std::string> after = BatchWorkerArguments(r);
    after.erase(after.begin());
    EXPECT_EQ(ParseBatchWorkerArguments(after), r);
  }
}

// The planner options follow the method, each with its value, in the order of
// formats::kPlannerFlagNames; they read back, and out of order or twice they are refused.
TEST(BatchWorkerArgumentsTest, PlannerOptionsWriteAndReadBack) {
  BatchWorkerRequest r{"b.yaml", "o/b.partial", planner::PlannerMethod::kContact};
  r.planner_flags = {{"spokes", "--spokes", "8"}, {"time_limit_s", "--time-limit", "none"}};
  const std::vector<std::string> args = BatchWorkerArguments(r);
  EXPECT_EQ(args, (std::vector<std::string>{"batch-worker", "b.yaml", "o/b.partial", "--method",
                                            "contact", "--spokes", "8", "--time-limit", "none"}));
  EXPECT_EQ(ParseBatchWorkerArguments({args.begin() + 1, args.end()}), r);
  for (const std::vector<std::string>& bad :
       {std::vector<std::string>{"a.yaml", "p", "--time-limit", "none", "--spokes", "8"},
        std::vector<std::string>{"a.yaml", "p", "--spokes", "8", "--spokes", "9"},
        std::vector<std::string>{"a.yaml", "p", "--spokes", "8", "--method", "thesis"}}) {
    EXPECT_THROW((void)ParseBatchWorkerArguments(bad), base::InputError);
  }
}

// Too few, too many, an unknown option or method: one error naming what was given.
TEST(BatchWorkerArgumentsTest, RefusesMalformedArguments) {
  const std::vector<std::vector<std::string>> bad = {{},
                                                     {"a.yaml"},
                                                     {"a.yaml", "p", "x"},
                                                     {"a.yaml", "p", "--jobs", "2"},
                                                     {"a.yaml", "p", "--method"},
                                                     {"a.yaml", "p", "--method", "rrt"}};
  for (const auto& args : bad) {
    try {
      (void)ParseBatchWorkerArguments(args);
      ADD_FAILURE() << "accepted " << args.size() << " arguments";
    } catch (const base::InputError& e) {
      EXPECT_CONTAINS(e.what(), "batch-worker: expected SCENE PARTIAL [--method thesis|contact]");
    }
  }
  try {
    (void)ParseBatchWorkerArguments({"a.yaml", "p", "--method", "rrt"});
  } catch (const base::InputError& e) {
    EXPECT_CONTAINS(e.what(), "got 'a.yaml p --method rrt': unknown method 'rrt'");
  }
}

// --- The result record ----------------------------------------------------------------------

// A found plan's record (the heptagon slide's numbers).
BatchWorkerResult Found() {
  return {
      {"found: 3 CF transitions", 3, 20, 1, 1586, 0.125}, "hept", BatchStatus::kFound, "contact"};
}

// One line of JSON with the keys in the documented order, null where there is no number.
TEST(BatchWorkerResultTest, ExactText) {
  EXPECT_EQ(BatchWorkerResultJson(Found()),
            "{\"format\":\"regrasp.batch-worker-result/1\",\"scene\":\"hept\",\"status\":\"found\","
            "\"method\":\"contact\",\"message\":\"found: 3 CF transitions\",\"cf_transitions\":3,"
            "\"nodes_start_tree\":20,\"nodes_goal_tree\":1,\"steps\":1586,\"wall_time_s\":0.125}"
            "\n");
  BatchWorkerResult invalid;
  invalid.message = "a.yaml:3:1: gravity: expected 2 numbers";
  EXPECT_EQ(BatchWorkerResultJson(invalid),
            "{\"format\":\"regrasp.batch-worker-result/1\",\"scene\":\"\",\"status\":\"invalid\","
            "\"method\":\"\",\"message\":\"a.yaml:3:1: gravity: expected 2 numbers\","
            "\"cf_transitions\":null,\"nodes_start_tree\":null,\"nodes_goal_tree\":null,"
            "\"steps\":null,\"wall_time_s\":null}\n");
}

// Written and read back exactly, a time that needs 17 digits included.
TEST(BatchWorkerResultTest, RoundTrips) {
  BatchWorkerResult r = Found();
  r.wall_time_s = 0.1 + 0.2;
  r.message = "quotes \" and\nnew lines";
  EXPECT_EQ(ParseBatchWorkerResult(BatchWorkerResultJson(r)), r);
  r.status = BatchStatus::kBudget;
  r.cf_transitions.reset();
  EXPECT_EQ(ParseBatchWorkerResult(BatchWorkerResultJson(r)), r);
}

// What is not one record is refused with the key that is wrong.
TEST(BatchWorkerResultTest, RefusesWhatIsNotARecord) {
  nlohmann::json j = nlohmann::json::parse(BatchWorkerResultJson(Found()));
  auto with = [&](const char* key, const nlohmann::json& value) {
    nlohmann::json k = j;
    k[key] = value;
    return k.dump();
  };
  auto without = [&](const char* key) {
    nlohmann::json k = j;
    k.erase(key);
    return k.dump();
  };
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"", "worker result: not a JSON object"},
      {"garbage\n", "worker result: not a JSON object"},
      {BatchWorkerResultJson(Found()) + "more", "worker result: not a JSON object"},
      {"[1, 2]", "worker result: not a JSON object"},
      {with("format", "regrasp.plan-summary/1"),
       "worker result: format: expected regrasp.batch-worker-result/1"},
      {without("scene"), "worker result: scene: missing"},
      {with("status", "lost"), "worker result: status: not a batch status"},
      {with("status", "crashed"), "worker result: status: crashed is not a worker's status"},
      {with("status", "timeout"), "worker result: status: timeout is not a worker's status"},
      {with("method", "rrt"), "worker result: method: expected thesis, contact or empty"},
      {with("steps", -1), "worker result: steps: expected a whole number >= 0 or null"},
      {with("nodes_goal_tree", "1"),
       "worker result: nodes_goal_tree: expected a whole number >= 0 or null"},
      {with("wall_time_s", "fast"), "worker result: wall_time_s: expected a number >= 0 or null"},
      {without("message"), "worker result: message: missing"},
  };
  for (const auto& [text, message] : cases) {
    try {
      (void)ParseBatchWorkerResult(text);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const base::InputError& e) {
      EXPECT_CONTAINS(e.what(), message) << text;
    }
  }
}

// 0 found, 3 the other two planned outcomes, 1 invalid; the runner's own statuses are no
// worker's.
TEST(BatchWorkerExitStatusTest, AsDocumented) {
  EXPECT_EQ(BatchWorkerExitStatus(BatchStatus::kFound), 0);
  EXPECT_EQ(BatchWorkerExitStatus(BatchStatus::kExhausted), 3);
  EXPECT_EQ(BatchWorkerExitStatus(BatchStatus::kBudget), 3);
  EXPECT_EQ(BatchWorkerExitStatus(BatchStatus::kInvalid), 1);
  EXPECT_THROW((void)BatchWorkerExitStatus(BatchStatus::kCrashed), base::InternalError);
  EXPECT_THROW((void)BatchWorkerExitStatus(BatchStatus::kTimeout), base::InternalError);
}

// --- The worker -----------------------------------------------------------------------------

// The triangle into a new (nested) PARTIAL: exit 3 and a record whose numbers are those of the
// plan.json it wrote, read with a JSON parser.
TEST(RunBatchWorkerTest, PlansIntoPartialAndReports) {
  TempDir tmp;
  const fs::path partial = tmp.path() / "out" / "triangle.partial";
  std::ostringstream out;
  EXPECT_EQ(RunBatchWorker({kTriangle, partial, std::nullopt}, out), 3);
  const BatchWorkerResult r = ParseBatchWorkerResult(out.str());
  const nlohmann::json plan = ReadJson(partial / "plan.json");
  EXPECT_EQ(r.scene, "triangle-0-to-1");
  EXPECT_EQ(r.scene, plan["scene"]);
  EXPECT_EQ(r.status, BatchStatus::kExhausted);
  EXPECT_EQ(plan["status"], "exhausted");
  EXPECT_EQ(r.method, "contact");
  EXPECT_EQ(r.message, plan["message"]);
  EXPECT_FALSE(r.cf_transitions);  // only a found plan's
  EXPECT_EQ(r.nodes_start_tree, plan["stats"]["nodes_start_tree"].get<int>());
  EXPECT_EQ(r.nodes_goal_tree, plan["stats"]["nodes_goal_tree"].get<int>());
  EXPECT_EQ(r.steps, plan["stats"]["steps"].get<long long>());
  EXPECT_EQ(r.wall_time_s, plan["stats"]["wall_time_s"].get<double>());
  EXPECT_TRUE(fs::is_regular_file(partial / "trajectory.csv"));
  EXPECT_TRUE(fs::is_regular_file(partial / "plan.lcmlog"));
  const std::string text = out.str();
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1);
}

// The method asked for is the one that plans, whatever the scene file says.
TEST(RunBatchWorkerTest, PlansWithTheMethodAskedFor) {
  TempDir tmp;
  std::ostringstream out;
  EXPECT_EQ(RunBatchWorker({kTriangle, tmp.path() / "p", planner::PlannerMethod::kThesis}, out), 3);
  EXPECT_EQ(ParseBatchWorkerResult(out.str()).method, "thesis");
  EXPECT_EQ(ReadJson(tmp.path() / "p" / "plan.json")["stats"]["method"], "thesis");
}

// A scene that does not load and a PARTIAL that cannot be made are `invalid` records (exit 1)
// with the error's first line, not exceptions.
TEST(RunBatchWorkerTest, BadInputIsAnInvalidRecord) {
  TempDir tmp;
  std::ofstream(tmp.path() / "bad.yaml") << "format: regrasp.scene/1\nname: [\n";
  std::ostringstream out;
  EXPECT_EQ(RunBatchWorker({tmp.path() / "bad.yaml", tmp.path() / "p", std::nullopt}, out), 1);
  BatchWorkerResult r = ParseBatchWorkerResult(out.str());
  EXPECT_EQ(r.status, BatchStatus::kInvalid);
  EXPECT_CONTAINS(r.message, (tmp.path() / "bad.yaml").string());
  EXPECT_EQ(r.message.find('\n'), std::string::npos);
  EXPECT_EQ(r.scene, "");
  EXPECT_FALSE(r.steps);

  std::ofstream(tmp.path() / "file") << "x";
  std::ostringstream out2;
  EXPECT_EQ(RunBatchWorker({kTriangle, tmp.path() / "file", std::nullopt}, out2), 1);
  r = ParseBatchWorkerResult(out2.str());
  EXPECT_EQ(r.status, BatchStatus::kInvalid);
  EXPECT_EQ(r.message, (tmp.path() / "file").string() + ": exists and is not a directory");
}

}  // namespace
}  // namespace regrasp::app
