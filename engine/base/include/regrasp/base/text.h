// Small text helpers shared by the readers and the orchestration (messages shown on one line).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace regrasp::base {

/// `text` on one line, for an error message or a CSV cell: every run of line breaks ('\n',
/// '\r') becomes one space (none at the start, none doubled after a space), trailing spaces are
/// dropped. Other bytes are kept as they are.
std::string OneLine(std::string_view text);

/// Appends the backslash escape of an ASCII control byte to `out` (\n, \t, \r, else \xHH in
/// lower-case hex for the other C0 bytes and DEL) and returns true; for any other byte appends
/// nothing and returns false. Shared by the error messages and the scene writer's quoting.
bool AppendControlEscape(unsigned char c, std::string& out);

/// When `text` at byte `at` starts one of the Unicode line breaks outside ASCII — NEL U+0085
/// (C2 85), LINE SEPARATOR U+2028 (E2 80 A8), PARAGRAPH SEPARATOR U+2029 (E2 80 A9), which
/// editors, terminals and JSON-reading tools may show as a new line — appends its escape
/// ("\u0085", "\u2028", "\u2029") to `out` and returns its length in bytes; else appends
/// nothing and returns 0.
std::size_t AppendUnicodeBreakEscape(std::string_view text, std::size_t at, std::string& out);

/// `text` with its ASCII control bytes escaped (AppendControlEscape) and its Unicode line breaks
/// too (AppendUnicodeBreakEscape), cut after `max_chars` input bytes with "...", so that a
/// message quoting user input stays on one line. Other bytes, the rest of UTF-8 included, are
/// kept.
std::string Printable(std::string_view text, std::size_t max_chars = 60);

}  // namespace regrasp::base
