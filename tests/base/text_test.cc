// Tests for regrasp/base/text.h: OneLine, AppendControlEscape and Printable against hand-written
// expectations.
#include "regrasp/base/text.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>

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

// Every byte below 0x80, by hand: the three named escapes, \xHH for the other C0 bytes and DEL,
// nothing (false) for the printable ones.
TEST(AppendControlEscapeTest, EveryAsciiByte) {
  for (int c = 0; c < 0x80; ++c) {
    std::string out = "<";
    const bool escaped = AppendControlEscape(static_cast<unsigned char>(c), out);
    std::string expected = "<";
    if (c == '\n') {
      expected += "\\n";
    } else if (c == '\t') {
      expected += "\\t";
    } else if (c == '\r') {
      expected += "\\r";
    } else if (c < 0x20 || c == 0x7f) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02x", c);
      expected += hex;
    }
    EXPECT_EQ(escaped, c < 0x20 || c == 0x7f) << c;
    EXPECT_EQ(out, expected) << c;
  }
  std::string out;
  EXPECT_FALSE(AppendControlEscape(0xc3, out));  // a UTF-8 lead byte is not a control byte
  EXPECT_EQ(out, "");
}

// Printable: escapes, keeps UTF-8, and cuts after max_chars input bytes with "...".
TEST(PrintableTest, EscapesAndCuts) {
  EXPECT_EQ(Printable("a\nb\x01\x7f"), "a\\nb\\x01\\x7f");
  EXPECT_EQ(Printable("caf\xc3\xa9"), "caf\xc3\xa9");
  EXPECT_EQ(Printable("abcdef", 3), "abc...");
  EXPECT_EQ(Printable("abc", 3), "abc");
  EXPECT_EQ(Printable("\n\n", 1), "\\n...");
  EXPECT_EQ(Printable(std::string(61, 'x')), std::string(60, 'x') + "...");
}

}  // namespace
}  // namespace regrasp::base
