#include "regrasp/base/number_text.h"

#include <gtest/gtest.h>

#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <string>

#include "regrasp/base/random.h"

namespace regrasp::base {
namespace {

// The double a text parses to (std::from_chars), NaN when the text is not all one number.
double Parse(const std::string& text) {
  double v = std::numeric_limits<double>::quiet_NaN();
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size()) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  return v;
}

// The texts std::to_chars gives for a few values worked by hand: the fewest digits that single
// out the double, fixed or exponent form whichever is shorter.
TEST(NumberTextTest, ShortestDoubleOfKnownValues) {
  EXPECT_EQ(ShortestDouble(0.1), "0.1");
  EXPECT_EQ(ShortestDouble(0.1 + 0.2), "0.30000000000000004");
  EXPECT_EQ(ShortestDouble(-3.0), "-3");
  EXPECT_EQ(ShortestDouble(0.005), "0.005");
  EXPECT_EQ(ShortestDouble(1e-5), "1e-05");
  EXPECT_EQ(ShortestDouble(1e6), "1e+06");
  EXPECT_EQ(ShortestDouble(123456.0), "123456");
  EXPECT_EQ(ShortestDouble(0.0), "0");
  EXPECT_EQ(ShortestDouble(-0.0), "-0");
  EXPECT_EQ(ShortestDouble(std::numeric_limits<double>::max()), "1.7976931348623157e+308");
  EXPECT_EQ(ShortestDouble(std::numeric_limits<double>::denorm_min()), "5e-324");
  EXPECT_EQ(ShortestDouble(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(ShortestDouble(-std::numeric_limits<double>::infinity()), "-inf");
  EXPECT_EQ(ShortestDouble(std::numeric_limits<double>::quiet_NaN()), "nan");
}

// FormatNumber writes the exponent as in hand-written YAML: no '+', no leading zeros; texts
// without an exponent are ShortestDouble's.
TEST(NumberTextTest, FormatNumberShortensTheExponent) {
  EXPECT_EQ(FormatNumber(1e6), "1e6");
  EXPECT_EQ(FormatNumber(1e-5), "1e-5");
  EXPECT_EQ(FormatNumber(-1.5e-7), "-1.5e-7");
  EXPECT_EQ(FormatNumber(1e100), "1e100");
  EXPECT_EQ(FormatNumber(2.5e-300), "2.5e-300");
  EXPECT_EQ(FormatNumber(std::numeric_limits<double>::max()), "1.7976931348623157e308");
  EXPECT_EQ(FormatNumber(0.005), "0.005");
  EXPECT_EQ(FormatNumber(-3.0), "-3");
  EXPECT_EQ(FormatNumber(0.30000000000000004), "0.30000000000000004");
  EXPECT_EQ(FormatNumber(std::numeric_limits<double>::infinity()), "inf");
}

// Both texts of 20000 doubles with random bit patterns (every exponent and sign, subnormals
// included; non-finite patterns skipped) parse back to the same bits: ShortestDouble with
// std::from_chars, FormatNumber with std::strtod (which reads "1e6" as YAML readers do).
TEST(NumberTextTest, RandomBitPatternsRoundTrip) {
  Rng rng(20240611);
  int checked = 0;
  for (int i = 0; i < 20000; ++i) {
    const double v = std::bit_cast<double>(rng.NextU64());
    if (!std::isfinite(v)) continue;
    ++checked;
    const std::string shortest = ShortestDouble(v);
    ASSERT_EQ(std::bit_cast<std::uint64_t>(Parse(shortest)), std::bit_cast<std::uint64_t>(v))
        << shortest;
    const std::string formatted = FormatNumber(v);
    char* end = nullptr;
    const double back = std::strtod(formatted.c_str(), &end);
    ASSERT_EQ(*end, '\0') << formatted;
    ASSERT_EQ(std::bit_cast<std::uint64_t>(back), std::bit_cast<std::uint64_t>(v)) << formatted;
    ASSERT_LE(formatted.size(), shortest.size()) << formatted;
  }
  EXPECT_GT(checked, 19000);  // 1 pattern in 2048 has the all-ones exponent
}

// Shortest: dropping the last significant digit of a round-tripping text loses the value (for
// values whose shortest text has more than one significant digit).
TEST(NumberTextTest, NoShorterTextRoundTrips) {
  for (const double v : {0.1 + 0.2, 1.0 / 3.0, 2.0 / 3.0, 123.456, 6.02214076e23}) {
    const std::string s = ShortestDouble(v);
    const std::size_t e = s.find('e');
    const std::string mantissa = s.substr(0, e);
    const std::string exponent = e == std::string::npos ? "" : s.substr(e);
    const std::string shorter = mantissa.substr(0, mantissa.size() - 1) + exponent;
    EXPECT_NE(Parse(shorter), v) << s << " -> " << shorter;
  }
}

}  // namespace
}  // namespace regrasp::base
