#include "regrasp/base/text.h"

#include <gtest/gtest.h>

namespace regrasp::base {
namespace {

// Line breaks, by hand: each run becomes one space, none leading, none doubled, none trailing.
TEST(OneLineTest, LineBreaksByHand) {
  EXPECT_EQ(OneLine("a\nb"), "a b");
  EXPECT_EQ(OneLine("a\r\nb"), "a b");
  EXPECT_EQ(OneLine("a\n\n\nb"), "a b");
  EXPECT_EQ(OneLine("a \nb"), "a b");
  EXPECT_EQ(OneLine("\nleading"), "leading");
  EXPECT_EQ(OneLine("trailing\n"), "trailing");
  EXPECT_EQ(OneLine("trailing  "), "trailing");
  EXPECT_EQ(OneLine(""), "");
  EXPECT_EQ(OneLine("\n\r\n"), "");
}

// Everything else is kept byte for byte (tabs, inner double spaces, non-ASCII).
TEST(OneLineTest, OtherBytesKept) {
  EXPECT_EQ(OneLine("a\tb  c"), "a\tb  c");
  EXPECT_EQ(OneLine("caf\xc3\xa9"), "caf\xc3\xa9");
}

}  // namespace
}  // namespace regrasp::base
