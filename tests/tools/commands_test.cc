#include "regrasp/commands.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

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

}  // namespace
}  // namespace regrasp::cli
