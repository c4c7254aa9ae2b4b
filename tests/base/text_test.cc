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

// The three Unicode line breaks outside ASCII are escaped in a one-line message (NEL C2 85,
// LINE SEPARATOR E2 80 A8, PARAGRAPH SEPARATOR E2 80 A9), at the start, the middle and the end;
// their neighbours (U+2027, U+202A, U+0084, U+00A0) and a cut-off E2 80 are kept as they are.
TEST(PrintableTest, EscapesUnicodeLineBreaks) {
  EXPECT_EQ(Printable("a\xe2\x80\xa8"
                      "b"),
            "a\\u2028b");
  EXPECT_EQ(Printable("\xe2\x80\xa9"
                      "end"),
            "\\u2029end");
  EXPECT_EQ(Printable("x\xc2\x85"), "x\\u0085");
  EXPECT_EQ(Printable("\xe2\x80\xa8\xe2\x80\xa9\xc2\x85"), "\\u2028\\u2029\\u0085");
  const std::string kept = "\xe2\x80\xa7\xe2\x80\xaa\xc2\x84\xc2\xa0";
  EXPECT_EQ(Printable(kept), kept);
  EXPECT_EQ(Printable("ab\xe2\x80"), "ab\xe2\x80");
  std::string out;
  EXPECT_EQ(AppendUnicodeBreakEscape("a\xe2\x80\xa8", 1, out), 3u);
  EXPECT_EQ(out, "\\u2028");
  EXPECT_EQ(AppendUnicodeBreakEscape("a\xe2\x80\xa8", 0, out), 0u);
  EXPECT_EQ(out, "\\u2028");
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
