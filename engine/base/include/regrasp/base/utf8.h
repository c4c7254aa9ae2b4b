// UTF-8 decoding shared by the YAML reader (which rejects text that is not UTF-8) and the scene
// writer (which escapes control characters and refuses invalid text).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace regrasp::base {

/// One character of UTF-8 text, or why the bytes where it starts are not one.
struct Utf8Char {
  enum class Problem {
    kNone,
    kBadLeadByte,      // the first byte cannot start a character
    kTruncated,        // the text ends inside the character
    kBadContinuation,  // the byte at bad_at is not a continuation byte (10xxxxxx)
    kBadSequence,      // overlong, a UTF-16 surrogate, or beyond U+10FFFF
  };
  Problem problem = Problem::kNone;
  std::uint32_t code = 0;  // the code point (when kNone)
  std::size_t length = 0;  // its length in bytes (when kNone)
  std::size_t bad_at = 0;  // index into the text of the bad byte (when kBadContinuation)
};

/// Decodes the character that starts at text[at] (at < text.size()), RFC 3629: 1 to 4 bytes, no
/// overlong forms, no surrogates, at most U+10FFFF. A truncated character is reported before a bad
/// continuation byte inside it.
inline Utf8Char DecodeUtf8(std::string_view text, std::size_t at) {
  using Problem = Utf8Char::Problem;
  const auto c = static_cast<unsigned char>(text[at]);
  if (c < 0x80) return {Problem::kNone, c, 1, 0};
  std::size_t length = 0;
  std::uint32_t code = 0;
  if ((c & 0xe0) == 0xc0) {
    length = 2;
    code = c & 0x1f;
  } else if ((c & 0xf0) == 0xe0) {
    length = 3;
    code = c & 0x0f;
  } else if ((c & 0xf8) == 0xf0) {
    length = 4;
    code = c & 0x07;
  } else {
    return {Problem::kBadLeadByte, 0, 0, 0};
  }
  if (at + length > text.size()) return {Problem::kTruncated, 0, 0, 0};
  for (std::size_t k = 1; k < length; ++k) {
    const auto cc = static_cast<unsigned char>(text[at + k]);
    if ((cc & 0xc0) != 0x80) return {Problem::kBadContinuation, 0, 0, at + k};
    code = (code << 6) | (cc & 0x3f);
  }
  static constexpr std::uint32_t kMinCode[] = {0, 0, 0x80, 0x800, 0x10000};
  if (code < kMinCode[length] || code > 0x10ffff || (code >= 0xd800 && code <= 0xdfff)) {
    return {Problem::kBadSequence, 0, 0, 0};
  }
  return {Problem::kNone, code, length, 0};
}

}  // namespace regrasp::base
