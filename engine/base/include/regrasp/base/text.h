// Small text helpers shared by the readers and the orchestration (messages shown on one line).
#pragma once

#include <string>
#include <string_view>

namespace regrasp::base {

/// `text` on one line, for an error message or a CSV cell: every run of line breaks ('\n',
/// '\r') becomes one space (none at the start, none doubled after a space), trailing spaces are
/// dropped. Other bytes are kept as they are.
std::string OneLine(std::string_view text);

}  // namespace regrasp::base
