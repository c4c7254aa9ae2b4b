// Whole-file reads and atomic file writes, shared by the file writers (scene_writer.cc,
// plan_file.cc, evolve_files.cc, batch.cc, atlas.cc, compare.cc) and the command line.
//
// WriteTempFile is the first half of an atomic write: the text goes into a new temporary file
// next to the target, which the caller then renames (or links) into place, so that a reader sees
// the old file or the new one, never a part. What can fail: the file system (no such directory,
// no permission, disk full); WriteTempFile returns the errno, the others throw
// regrasp::base::InputError naming the path.
#pragma once

#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <string_view>

namespace regrasp::base {

/// A temporary file written by WriteTempFile.
struct TempFile {
  std::filesystem::path path;  // where it is (when error == 0)
  int error = 0;               // the errno of the failure, 0 on success
};

/// Writes `text` to a new file "dir/.<name>.tmp.<pid>.<n>", unique within this process (the
/// counter n) and across processes (the pid); O_EXCL never writes into a file this call did not
/// create, and a name left behind by an earlier run is skipped (up to 100 times). `sync`: fsync
/// before closing, so that the file survives a crash once renamed. On failure the partial file
/// is removed and `error` says why.
TempFile WriteTempFile(const std::filesystem::path& dir, std::string_view name,
                       std::string_view text, bool sync);

/// Writes `text` to `path` through WriteTempFile (no fsync) and a rename, so a reader never sees
/// half a file. InputError "<path>: cannot write: <reason>".
void WriteFileAtomically(const std::filesystem::path& path, std::string_view text);

/// What ReadFile calls a file in its messages, and the most bytes it takes from it.
struct ReadLimits {
  std::string_view kind;  // "scene", "plan", ...: "cannot read scene file"; empty: "cannot read"
  std::uintmax_t max_bytes = std::numeric_limits<std::uintmax_t>::max();
};

/// The whole of a regular file, byte for byte, if it holds at most `limits.max_bytes`.
/// InputError, on one line, the path's control characters escaped:
/// "<file>: cannot read <kind> file: <reason>" (no such file, it is a directory, not a regular
/// file, the system's reason) or "<file>: <kind> file too large: <n> bytes (at most <max>)";
/// with an empty kind "<file>: cannot read: <reason>" and "<file>: file too large: ...".
std::string ReadFile(const std::filesystem::path& file, const ReadLimits& limits = {});

}  // namespace regrasp::base
