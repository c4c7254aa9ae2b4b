#include "regrasp/base/utf8.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace regrasp::base {
namespace {

using Problem = Utf8Char::Problem;

// The character at the start of `bytes`.
Utf8Char First(std::string_view bytes) { return DecodeUtf8(bytes, 0); }

// One character of each length, worked by hand from RFC 3629's table: A = 0x41; é = C3 A9
// (110|00011 10|101001 -> 0xE9); € = E2 82 AC (1110|0010 10|000010 10|101100 -> 0x20AC);
// G clef = F0 9D 84 9E (11110|000 10|011101 10|000100 10|011110 -> 0x1D11E).
TEST(Utf8Test, DecodesOneCharacterOfEachLength) {
  const Utf8Char a = First("A");
  EXPECT_EQ(a.problem, Problem::kNone);
  EXPECT_EQ(a.code, 0x41u);
  EXPECT_EQ(a.length, 1u);
  const Utf8Char e = First("\xC3\xA9");
  EXPECT_EQ(e.problem, Problem::kNone);
  EXPECT_EQ(e.code, 0xE9u);
  EXPECT_EQ(e.length, 2u);
  const Utf8Char euro = First("\xE2\x82\xAC");
  EXPECT_EQ(euro.problem, Problem::kNone);
  EXPECT_EQ(euro.code, 0x20ACu);
  EXPECT_EQ(euro.length, 3u);
  const Utf8Char clef = First("\xF0\x9D\x84\x9E");
  EXPECT_EQ(clef.problem, Problem::kNone);
  EXPECT_EQ(clef.code, 0x1D11Eu);
  EXPECT_EQ(clef.length, 4u);
}

// The first and last code point of each length decode (U+0000 is one byte like any other).
TEST(Utf8Test, AcceptsTheBoundariesOfEachLength) {
  struct Case {
    std::string bytes;
    std::uint32_t code;
  };
  const std::vector<Case> cases = {
      {std::string(1, '\0'), 0x0},
      {"\x7F", 0x7F},
      {"\xC2\x80", 0x80},
      {"\xDF\xBF", 0x7FF},
      {"\xE0\xA0\x80", 0x800},
      {"\xEF\xBF\xBF", 0xFFFF},
      {"\xF0\x90\x80\x80", 0x10000},
      {"\xF4\x8F\xBF\xBF", 0x10FFFF},
      {"\xED\x9F\xBF", 0xD7FF},
      {"\xEE\x80\x80", 0xE000},  // either side of the surrogates
  };
  for (const Case& c : cases) {
    const Utf8Char ch = First(c.bytes);
    EXPECT_EQ(ch.problem, Problem::kNone) << std::hex << c.code;
    EXPECT_EQ(ch.code, c.code) << std::hex << c.code;
    EXPECT_EQ(ch.length, c.bytes.size()) << std::hex << c.code;
  }
}

// Overlong forms (C0 80 is a two-byte U+0000), UTF-16 surrogates (ED A0 80 = U+D800, ED BF BF =
// U+DFFF) and code points past U+10FFFF (F4 90 80 80 = U+110000; F5 starts U+140000) are
// well-formed bit patterns but not UTF-8: kBadSequence.
TEST(Utf8Test, RejectsOverlongSurrogateAndTooLarge) {
  for (const std::string_view bytes :
       {"\xC0\x80", "\xC1\xBF", "\xE0\x80\x80", "\xE0\x9F\xBF", "\xF0\x8F\xBF\xBF", "\xED\xA0\x80",
        "\xED\xBF\xBF", "\xF4\x90\x80\x80", "\xF5\x80\x80\x80"}) {
    EXPECT_EQ(First(bytes).problem, Problem::kBadSequence) << bytes.size() << " bytes";
  }
}

// A continuation byte (10xxxxxx) or a byte 11111xxx cannot start a character.
TEST(Utf8Test, RejectsBadLeadBytes) {
  for (const std::string_view bytes : {"\x80", "\xBF", "\xF8\x80\x80\x80\x80", "\xFE", "\xFF"}) {
    EXPECT_EQ(First(bytes).problem, Problem::kBadLeadByte)
        << std::hex << static_cast<int>(static_cast<unsigned char>(bytes[0]));
  }
}

// Text that ends inside a character is kTruncated, even when a byte inside it is also bad
// (E2 41: three bytes announced, two present, the second not a continuation).
TEST(Utf8Test, ReportsTruncationBeforeABadContinuation) {
  EXPECT_EQ(First("\xC3").problem, Problem::kTruncated);
  EXPECT_EQ(First("\xE2\x82").problem, Problem::kTruncated);
  EXPECT_EQ(First("\xF0\x9D\x84").problem, Problem::kTruncated);
  EXPECT_EQ(First("\xE2\x41").problem, Problem::kTruncated);
}

// A byte that is not 10xxxxxx inside a complete character is kBadContinuation, and bad_at is its
// index in the whole text (not in the character).
TEST(Utf8Test, NamesTheBadContinuationByte) {
  const std::string_view text = "ab\xE2\x82\x41z";  // a b, then E2 82 'A' where E2 82 AC belongs
  const Utf8Char ch = DecodeUtf8(text, 2);
  EXPECT_EQ(ch.problem, Problem::kBadContinuation);
  EXPECT_EQ(ch.bad_at, 4u);
  EXPECT_EQ(First("\xC3\xC3").bad_at, 1u);
}

// Walking a text by the decoded lengths visits each character once: "h€llo é" is 7 characters
// in 10 bytes.
TEST(Utf8Test, LengthsWalkAText) {
  const std::string_view text = "h\xE2\x82\xACllo \xC3\xA9";
  std::vector<std::uint32_t> codes;
  for (std::size_t at = 0; at < text.size();) {
    const Utf8Char ch = DecodeUtf8(text, at);
    ASSERT_EQ(ch.problem, Problem::kNone) << "at " << at;
    codes.push_back(ch.code);
    at += ch.length;
  }
  EXPECT_EQ(text.size(), 10u);
  EXPECT_EQ(codes, (std::vector<std::uint32_t>{'h', 0x20AC, 'l', 'l', 'o', ' ', 0xE9}));
}

}  // namespace
}  // namespace regrasp::base
