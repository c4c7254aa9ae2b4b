// The engine's version, recorded in every batch summary and experiment output so that a result
// can be traced to the code that produced it.
#pragma once

#include <string_view>

namespace regrasp::base {

/// "<project version>+<git commit>", e.g. "0.2.0+1a2b3c4d5e6f" or "0.2.0+1a2b3c4d5e6f-dirty"
/// (uncommitted changes at build time) or "0.2.0+unknown" (not built from a git checkout).
/// The commit is read at build time, not at configure time.
std::string_view EngineVersion();

}  // namespace regrasp::base
