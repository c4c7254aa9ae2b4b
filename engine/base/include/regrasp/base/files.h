// Whole-file reads and the one writer of output files, shared by the file writers
// (scene_writer.cc, plan_file.cc, evolve_files.cc, batch.cc, atlas.cc, compare.cc, the LCM log
// files of the bus) and the command line.
//
// Output never goes through a symbolic link: an output directory whose last component is a
// symlink, or an output file name that is one, is refused ("<path>: is a symbolic link;
// refusing to write through it"), since a planted link would let a run overwrite whatever it
// points at. (Links further up the path, /tmp -> /private/tmp say, are the user's and followed.)
//
// An atomic write puts the text into a new temporary ".<name>.tmp.<pid>.<n>" in the directory,
// fsyncs it and renames it onto the name, so that a reader sees the old file or the new one,
// never a part, and the new one survives a crash. A process killed between the two leaves its
// temporary behind; RemoveStaleTemporaries, called by each command as it opens its output
// directory, removes those of processes that no longer run.
//
// What can fail: the file system (no such directory, no permission, disk full) and symlinks,
// as regrasp::base::InputError naming the path.
#pragma once

#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <string_view>

namespace regrasp::base {

/// Makes `dir` a directory, creating it (mode 0777 less the umask) and its missing parents.
/// Returns "" when it is one, else the problem, for the caller to prefix with the directory (or
/// the option that named it): "is a symbolic link; refusing to write through it" (a symlink in
/// place of `dir`, even one to a directory), "exists and is not a directory", "cannot create
/// directory: <the system's reason>". A trailing '/' is ignored.
[[nodiscard]] std::string MakeOutputDirectory(const std::filesystem::path& dir);

/// An existing directory opened for writing files into, never through a symlink in its place.
/// Non-copyable; holds a file descriptor until destroyed.
class OutputDirectory {
 public:
  /// Opens `dir` (O_DIRECTORY | O_NOFOLLOW). InputError "<dir>: is a symbolic link; refusing to
  /// write through it", "<dir>: cannot open directory: <reason>" (missing, not a directory).
  explicit OutputDirectory(const std::filesystem::path& dir);
  /// The directory of the file `file` (its parent, or "."), with the directory's failures
  /// named after the file: "<file>: cannot write: <reason>" (and the symlink refusal naming the
  /// directory).
  static OutputDirectory Of(const std::filesystem::path& file);
  ~OutputDirectory();
  OutputDirectory(OutputDirectory&& other) noexcept;
  OutputDirectory(const OutputDirectory&) = delete;
  OutputDirectory& operator=(const OutputDirectory&) = delete;
  OutputDirectory& operator=(OutputDirectory&&) = delete;

  const std::filesystem::path& path() const { return path_; }

  /// Writes `text` to a new temporary ".<name>.tmp.<pid>.<n>" in the directory (O_CREAT |
  /// O_EXCL | O_NOFOLLOW, mode 0644), unique within this process (the counter n) and across
  /// processes (the pid); a name left behind by an earlier run is skipped (up to 100 times).
  /// fsynced before it is closed. Returns the temporary's file name. On failure nothing is
  /// left and InputError "<dir>/<name>: cannot write: <reason>".
  std::string WriteTemporary(std::string_view name, std::string_view text);

  /// Renames the temporary `tmp` (WriteTemporary) onto `name`, replacing a regular file there.
  /// InputError "<dir>/<name>: is a symbolic link; refusing to write through it" or
  /// "<dir>/<name>: cannot write: <reason>"; the temporary is removed on failure.
  void Commit(const std::string& tmp, std::string_view name);

  /// Links the temporary to `name` only if no file of that name exists, then removes the
  /// temporary. Returns false (removing the temporary) when `name` exists (a symlink
  /// included); InputError "<dir>/<name>: cannot write: <reason>" for other failures.
  [[nodiscard]] bool CommitIfAbsent(const std::string& tmp, std::string_view name);

  /// Removes a temporary that will not be committed (errors ignored).
  void Discard(const std::string& tmp) noexcept;

  /// WriteTemporary then Commit.
  void WriteAtomically(std::string_view name, std::string_view text);

  /// Opens `name` for writing (O_WRONLY | O_CREAT | O_TRUNC | O_NOFOLLOW, mode 0644): a new
  /// file, or an existing regular file truncated. Returns the descriptor, which the caller
  /// closes. InputError "<dir>/<name>: is a symbolic link; refusing to write through it",
  /// "<dir>/<name>: not a regular file" (a FIFO, a device, a directory), "<dir>/<name>: cannot
  /// write: <reason>".
  [[nodiscard]] int OpenFile(std::string_view name);

 private:
  std::filesystem::path path_;
  int fd_ = -1;
};

/// Writes `text` to `path` atomically (OutputDirectory::Of(path).WriteAtomically): a reader never
/// sees half a file. InputError "<path>: cannot write: <reason>", or "<path>: is a symbolic
/// link; refusing to write through it" (for `path` or its directory).
void WriteFileAtomically(const std::filesystem::path& path, std::string_view text);

/// Removes from `dir` the temporaries ".<name>.tmp.<pid>.<n>" (WriteTemporary's names) whose
/// pid is not a running process on this machine: what a killed writer left. Keeps the
/// temporaries of running processes (this one included) and every other file. Returns how
/// many it removed; a missing or unreadable directory removes nothing. (A writer on another
/// machine sharing the directory has a pid this machine does not know: do not share one
/// output directory between machines while a run writes into it.)
int RemoveStaleTemporaries(const std::filesystem::path& dir);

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
