#include "regrasp/commands.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "regrasp/base/check.h"
#include "regrasp/geometry/pose2.h"

namespace regrasp::cli {
namespace {

// Parses `args` (after the program name) with one option --x checked by `check`; returns the
// error CLI11 throws ("" when none).
template <typename T>
std::string ParseError(const std::vector<std::string>& args, CLI::Validator check, T* value) {
  CLI::App app;
  app.add_option("--x", *value)->check(check);
  std::vector<std::string> argv(args.rbegin(), args.rend());  // CLI11 takes them reversed
  try {
    app.parse(argv);
  } catch (const CLI::ValidationError& e) {
    return std::string("validation: ") + e.what();
  } catch (const CLI::ParseError& e) {
    return std::string("parse: ") + e.what();
  }
  return "";
}

// IntegerRange accepts the bounds and refuses one past them with "--x: must be LO..HI, got V";
// V is the converted value, and text that is not an integer is left to CLI11's conversion error.
TEST(CommandsTest, IntegerRange) {
  std::optional<int> v;
  EXPECT_EQ(ParseError({"--x", "1"}, IntegerRange(1, 256), &v), "");
  EXPECT_EQ(v, 1);
  EXPECT_EQ(ParseError({"--x", "256"}, IntegerRange(1, 256), &v), "");
  EXPECT_EQ(ParseError({"--x", "0"}, IntegerRange(1, 256), &v),
            "validation: --x: must be 1..256, got 0");
  EXPECT_EQ(ParseError({"--x", "257"}, IntegerRange(1, 256), &v),
            "validation: --x: must be 1..256, got 257");
  EXPECT_EQ(ParseError({"--x", "0x10"}, IntegerRange(1, 8), &v),
            "validation: --x: must be 1..8, got 16");
  EXPECT_EQ(ParseError({"--x", "abc"}, IntegerRange(1, 256), &v).rfind("parse: ", 0), 0u);
  std::int64_t big = 0;
  EXPECT_EQ(ParseError({"--x", "3000000000"}, IntegerRange<std::int64_t>(1, 4000000000), &big), "");
  EXPECT_EQ(big, 3000000000);
}

// PositiveNumber: 0 < x < below, else the given message.
TEST(CommandsTest, PositiveNumber) {
  std::optional<double> v;
  EXPECT_EQ(ParseError({"--x", "0.5"}, PositiveNumber(10, "must be > 0"), &v), "");
  EXPECT_EQ(v, 0.5);
  EXPECT_EQ(ParseError({"--x", "0"}, PositiveNumber(10, "must be > 0"), &v),
            "validation: --x: must be > 0");
  EXPECT_EQ(ParseError({"--x", "-1"}, PositiveNumber(10, "must be > 0"), &v),
            "validation: --x: must be > 0");
  EXPECT_EQ(ParseError({"--x", "10"}, PositiveNumber(10, "must be > 0"), &v),
            "validation: --x: must be > 0");
}

// DecimalU64: digits only, up to 2^64 - 1, inside [lo, hi]; the text is quoted in the message.
TEST(CommandsTest, DecimalU64) {
  std::string text;
  EXPECT_EQ(ParseError({"--x", "18446744073709551615"}, DecimalU64(), &text), "");
  EXPECT_EQ(DecimalU64Value(text), 18446744073709551615u);
  const std::string all = "validation: --x: must be an integer in [0, 18446744073709551615], got ";
  EXPECT_EQ(ParseError({"--x", "18446744073709551616"}, DecimalU64(), &text),
            all + "'18446744073709551616'");
  EXPECT_EQ(ParseError({"--x", "1e3"}, DecimalU64(), &text), all + "'1e3'");
  EXPECT_EQ(ParseError({"--x", "+3"}, DecimalU64(), &text), all + "'+3'");
  EXPECT_EQ(ParseError({"--x", "0"}, DecimalU64(1, 100), &text),
            "validation: --x: must be an integer in [1, 100], got '0'");
  EXPECT_EQ(ParseError({"--x", "100"}, DecimalU64(1, 100), &text), "");
  std::uint64_t value = 7;
  EXPECT_FALSE(ParseDecimalU64("", value));
  EXPECT_FALSE(ParseDecimalU64(" 1", value));
  EXPECT_TRUE(ParseDecimalU64("0042", value));
  EXPECT_EQ(value, 42u);
}

// The planner options are read by the scene reader's own checks: the same ranges and wording as
// the scene keys, with the option in place of the file and key path.
TEST(CommandsTest, PlannerFlagsUseTheSceneKeysChecks) {
  auto error = [](PlannerFlags flags) -> std::string {
    try {
      (void)ApplyPlannerFlags({}, flags);
    } catch (const base::InputError& e) {
      return e.what();
    }
    return "";
  };
  PlannerFlags f;
  f.max_nodes = "0";
  EXPECT_EQ(error(f), "--max-nodes: must be an integer in [1, 10000000], got 0");
  f = {};
  f.spokes = "12.5";
  EXPECT_EQ(error(f), "--spokes: must be an integer, got 12.5");
  f = {};
  f.step_deg = "46";
  EXPECT_EQ(error(f), "--step-deg: must be <= 45, got 46");
  f = {};
  f.joint_speed = "abc";
  EXPECT_EQ(error(f), "--joint-speed: expected a number, got 'abc'");
  f = {};
  f.time_limit = "-1";
  EXPECT_EQ(error(f), "--time-limit: must be > 0, got -1");
  f = {};
  f.min_step_deg = "2";  // the default step is 1.5
  EXPECT_EQ(error(f),
            "--min-step-deg: reversed range: min_step_deg 2 must be <= step_deg the "
            "scene's 1.5");
  f.step_deg = "1";
  EXPECT_EQ(error(f), "--min-step-deg: reversed range: min_step_deg 2 must be <= step_deg 1");
}

// Accepted options replace the scene's settings and are recorded (as given, the key's unit);
// `--time-limit none` turns the wall-clock budget off and is not recorded.
TEST(CommandsTest, PlannerFlagsApplyAndRecord) {
  PlannerFlags f;
  f.max_nodes = "50";
  f.step_deg = "3";
  f.time_limit = "none";
  const PlannerSettings s = ApplyPlannerFlags({}, f);
  EXPECT_EQ(s.options.max_nodes, 50);
  EXPECT_DOUBLE_EQ(s.options.step_rad, geometry::DegToRad(3.0));
  EXPECT_FALSE(s.use_time_limit);
  const std::vector<planner::PlannerOverride> expected = {{"step_deg", 3.0}, {"max_nodes", 50.0}};
  EXPECT_EQ(s.overrides, expected);
  EXPECT_TRUE(ApplyPlannerFlags({}, {}).use_time_limit);
  EXPECT_TRUE(ApplyPlannerFlags({}, {}).overrides.empty());
  EXPECT_TRUE(PlannerFlags{}.empty());
  EXPECT_FALSE(f.empty());
  // Checked without a scene: each value, and two given steps against each other only.
  PlannerFlags min_only;
  min_only.min_step_deg = "2";
  EXPECT_NO_THROW((void)CheckPlannerFlags(min_only));
}

// A message that begins with its state is not prefixed with it again.
TEST(CommandsTest, StateSaidOnce) {
  EXPECT_EQ(StateAndMessage("exhausted", "exhausted: neither tree can add a node"),
            "exhausted: neither tree can add a node");
  EXPECT_EQ(StateAndMessage("error", "bad scene"), "error: bad scene");
  EXPECT_EQ(StateAndMessage("cancelled", "cancelled"), "cancelled");
  EXPECT_EQ(StateAndMessage("found", ""), "found");
  EXPECT_EQ(WithoutState("budget", "budget: max_nodes 2 reached"), "max_nodes 2 reached");
  EXPECT_EQ(WithoutState("budget", "budgetary"), "budgetary");
}

}  // namespace
}  // namespace regrasp::cli
