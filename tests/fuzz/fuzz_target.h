// What every fuzz target (tests/fuzz/*_fuzz.cc) shares with the drivers that run it.
//
// A target is one input surface of the engine behind libFuzzer's entry point
//   extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);
// It feeds the bytes to the engine and checks what comes back. Bad input answered with
// base::InputError, or with a result value (a nullopt, a false), is the engine doing its job. Any
// other exception, a broken property of the result (a decoded message that does not re-encode to
// its bytes, a parsed scene that does not read back from its own text) is a finding: the target
// calls Finding(), which prints one line and aborts. A crash, a sanitizer report or a hang is a
// finding too, caught by the driver (tests/fuzz/driver.cc: signal handlers and a watchdog) or by
// libFuzzer itself (REGRASP_LIBFUZZER=ON).
//
// Each target also defines Target(): its name, whether its inputs are text (YAML, JSON) or wire
// bytes, and its seeds — the repository's files and messages made by the engine's own encoders.
// The driver mutates the seeds; libFuzzer reads them from a corpus directory the driver writes
// (`--write-corpus DIR`).
#pragma once

#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>
#include <string_view>
#include <typeinfo>
#include <vector>

#include "regrasp/base/check.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace regrasp::fuzz {

/// Text inputs also get line and token mutations (driver.cc); wire bytes get integer ones.
enum class InputKind { kText, kBinary };

struct TargetInfo {
  std::string name;  // e.g. "scene": the ctest is fuzz_scene, the binary fuzz_scene
  InputKind kind = InputKind::kBinary;
  std::vector<std::string> seeds;
};

/// Defined by each target's .cc.
TargetInfo Target();

/// Reports a finding ("fuzz finding: <what>" on stderr) and aborts. Never returns.
[[noreturn]] void Finding(const std::string& what);

/// The input was accepted whole (parsed, decoded): the driver keeps such inputs as further seeds,
/// so mutations reach past the first check. Deterministic like everything else in a target.
void NoteAccepted();
/// Whether NoteAccepted() was called since the last call (the driver asks after each input).
bool TakeAccepted();

/// The bytes of a file of the source tree (REGRASP_SOURCE_DIR/relative); Finding() when missing:
/// a seed that cannot be read is a broken test, not an empty corpus.
std::string SourceFile(std::string_view relative);

/// Runs `f`; returns true when it returned, false when it threw base::InputError (bad input,
/// expected). Any other exception is a finding naming `stage`, its type and what().
template <class F>
bool AcceptsOrRejects(std::string_view stage, F&& f) {
  try {
    f();
    return true;
  } catch (const base::InputError&) {
    return false;
  } catch (const std::exception& e) {
    Finding(std::string(stage) + ": unexpected " + typeid(e).name() + ": " + e.what());
  } catch (...) {
    Finding(std::string(stage) + ": unexpected exception of a non-standard type");
  }
}

/// Runs `f`, which must not throw at all (a writer given what a reader accepted, a decoder that
/// promises never to throw); any exception is a finding naming `stage`.
template <class F>
void MustNotThrow(std::string_view stage, F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    Finding(std::string(stage) + ": threw " + typeid(e).name() + ": " + e.what());
  } catch (...) {
    Finding(std::string(stage) + ": threw an exception of a non-standard type");
  }
}

}  // namespace regrasp::fuzz
