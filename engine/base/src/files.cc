#include "regrasp/base/files.h"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "regrasp/base/check.h"
#include "regrasp/base/text.h"

namespace regrasp::base {

namespace {

namespace fs = std::filesystem;

constexpr std::string_view kSymlink = "is a symbolic link; refusing to write through it";

// `p` without trailing separators ("out/" -> "out"; "/" stays).
fs::path WithoutTrailingSlash(fs::path p) {
  while (p.has_relative_path() && p.filename().empty()) p = p.parent_path();
  return p;
}

// A path for a message: on one line, control characters escaped.
std::string Shown(const fs::path& p) { return OneLine(Printable(p.string(), 4096)); }

[[noreturn]] void Fail(const fs::path& p, std::string_view what) {
  throw InputError(Shown(p) + ": " + std::string(what));
}

[[noreturn]] void FailWrite(const fs::path& p, int error) {
  Fail(p, std::string("cannot write: ") + std::strerror(error));
}

bool IsSymlink(const fs::path& p) {
  struct stat st {};
  return ::lstat(p.c_str(), &st) == 0 && S_ISLNK(st.st_mode);
}

// Opens the directory `dir` without following a symlink in its place: the descriptor, or -1
// with errno set (ELOOP for a symlink, whatever the kernel reports for it).
int OpenDirectoryNoFollow(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0 && errno != ELOOP && IsSymlink(dir)) errno = ELOOP;
  return fd;
}

// The pid of a temporary's name ".<name>.tmp.<pid>.<n>", or 0 when it is not one.
pid_t TemporaryPid(std::string_view file) {
  auto is_digit = [](char c) { return c >= '0' && c <= '9'; };
  const std::size_t last_dot = file.rfind('.');
  if (file.empty() || file[0] != '.' || last_dot == std::string_view::npos ||
      last_dot + 1 == file.size() ||
      !std::all_of(file.begin() + static_cast<std::ptrdiff_t>(last_dot) + 1, file.end(), is_digit))
    return 0;
  std::size_t pid_start = last_dot;
  while (pid_start > 0 && is_digit(file[pid_start - 1])) --pid_start;
  const std::size_t digits = last_dot - pid_start;
  // ".tmp." before the pid, and a name of at least one character before that.
  if (digits == 0 || digits > 9 || pid_start < 7 || file.substr(pid_start - 5, 5) != ".tmp.")
    return 0;
  const long value = std::stol(std::string(file.substr(pid_start, digits)));
  return value > 0 ? static_cast<pid_t>(value) : 0;
}

bool Running(pid_t pid) { return ::kill(pid, 0) == 0 || errno == EPERM; }

}  // namespace

std::string MakeOutputDirectory(const fs::path& given) {
  const fs::path dir = WithoutTrailingSlash(given);
  if (dir.empty()) return "cannot create directory: empty name";
  for (int attempt = 0; attempt < 3; ++attempt) {
    struct stat st {};
    if (::lstat(dir.c_str(), &st) == 0) {
      if (S_ISLNK(st.st_mode)) return std::string(kSymlink);
      if (!S_ISDIR(st.st_mode)) return "exists and is not a directory";
      return "";
    }
    if (errno != ENOENT) return std::string("cannot create directory: ") + std::strerror(errno);
    const fs::path parent = dir.parent_path();
    if (!parent.empty()) {
      std::error_code ec;
      fs::create_directories(parent, ec);
      if (ec) return "cannot create directory: " + ec.message();
    }
    if (::mkdir(dir.c_str(), 0777) == 0) return "";
    if (errno != EEXIST) return std::string("cannot create directory: ") + std::strerror(errno);
    // Made by someone else meanwhile: look at what it is.
  }
  return "cannot create directory: it keeps changing";
}

OutputDirectory::OutputDirectory(const fs::path& dir) : path_(WithoutTrailingSlash(dir)) {
  if (path_.empty()) path_ = ".";
  fd_ = OpenDirectoryNoFollow(path_);
  if (fd_ < 0) {
    if (errno == ELOOP) Fail(path_, kSymlink);
    Fail(path_, std::string("cannot open directory: ") + std::strerror(errno));
  }
}

OutputDirectory OutputDirectory::Of(const fs::path& file) {
  const fs::path dir = file.has_parent_path() ? file.parent_path() : ".";
  {
    // The directory's own failures are the file's: "<file>: cannot write: <reason>".
    const int fd = OpenDirectoryNoFollow(dir);
    if (fd < 0) {
      if (errno == ELOOP) Fail(WithoutTrailingSlash(dir), kSymlink);
      FailWrite(file, errno);
    }
    ::close(fd);
  }
  return OutputDirectory(dir);
}

OutputDirectory::OutputDirectory(OutputDirectory&& other) noexcept
    : path_(std::move(other.path_)), fd_(other.fd_) {
  other.fd_ = -1;
}

OutputDirectory::~OutputDirectory() {
  if (fd_ >= 0) ::close(fd_);
}

std::string OutputDirectory::WriteTemporary(std::string_view name, std::string_view text) {
  static std::atomic<unsigned long> counter{0};
  for (int attempt = 0;; ++attempt) {
    const std::string tmp = "." + std::string(name) + ".tmp." +
                            std::to_string(static_cast<long>(::getpid())) + "." +
                            std::to_string(counter.fetch_add(1));
    const int fd =
        ::openat(fd_, tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (fd < 0) {
      if (errno == EEXIST && attempt < 100) continue;  // a stale temporary of an earlier run
      FailWrite(path_ / name, errno);
    }
    const char* p = text.data();
    std::size_t left = text.size();
    int error = 0;
    while (left > 0) {
      const ssize_t n = ::write(fd, p, left);
      if (n < 0) {
        if (errno == EINTR) continue;
        error = errno;
        break;
      }
      p += n;
      left -= static_cast<std::size_t>(n);
    }
    if (error == 0 && ::fsync(fd) != 0) error = errno;
    if (::close(fd) != 0 && error == 0) error = errno;
    if (error != 0) {
      Discard(tmp);
      FailWrite(path_ / name, error);
    }
    return tmp;
  }
}

void OutputDirectory::Commit(const std::string& tmp, std::string_view name) {
  const std::string target(name);
  struct stat st {};
  if (::fstatat(fd_, target.c_str(), &st, AT_SYMLINK_NOFOLLOW) == 0 && S_ISLNK(st.st_mode)) {
    Discard(tmp);
    Fail(path_ / name, kSymlink);
  }
  // renameat replaces a symlink planted after the check, never what it points at.
  if (::renameat(fd_, tmp.c_str(), fd_, target.c_str()) != 0) {
    const int error = errno;
    Discard(tmp);
    FailWrite(path_ / name, error);
  }
}

bool OutputDirectory::CommitIfAbsent(const std::string& tmp, std::string_view name) {
  const std::string target(name);
  // linkat publishes the file only if the name is still free; rename would replace one.
  if (::linkat(fd_, tmp.c_str(), fd_, target.c_str(), 0) != 0) {
    const int error = errno;
    Discard(tmp);
    if (error == EEXIST) return false;
    FailWrite(path_ / name, error);
  }
  Discard(tmp);
  return true;
}

void OutputDirectory::Discard(const std::string& tmp) noexcept { ::unlinkat(fd_, tmp.c_str(), 0); }

void OutputDirectory::WriteAtomically(std::string_view name, std::string_view text) {
  Commit(WriteTemporary(name, text), name);
}

int OutputDirectory::OpenFile(std::string_view name) {
  const std::string target(name);
  const fs::path shown = path_ / name;
  struct stat st {};
  if (::fstatat(fd_, target.c_str(), &st, AT_SYMLINK_NOFOLLOW) == 0) {
    if (S_ISLNK(st.st_mode)) Fail(shown, kSymlink);
    if (!S_ISREG(st.st_mode)) Fail(shown, "not a regular file");
  }
  // O_NONBLOCK: a FIFO put there since the check fails instead of waiting for a reader.
  const int fd = ::openat(fd_, target.c_str(),
                          O_WRONLY | O_CREAT | O_TRUNC | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC, 0644);
  if (fd < 0) {
    if (errno == ELOOP) Fail(shown, kSymlink);
    FailWrite(shown, errno);
  }
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    Fail(shown, "not a regular file");
  }
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  return fd;
}

void WriteFileAtomically(const fs::path& path, std::string_view text) {
  OutputDirectory::Of(path).WriteAtomically(path.filename().string(), text);
}

int RemoveStaleTemporaries(const fs::path& dir) {
  const int fd = OpenDirectoryNoFollow(WithoutTrailingSlash(dir.empty() ? "." : dir));
  if (fd < 0) return 0;
  DIR* d = ::fdopendir(fd);
  if (d == nullptr) {
    ::close(fd);
    return 0;
  }
  std::vector<std::string> stale;
  while (const dirent* e = ::readdir(d)) {
    const pid_t pid = TemporaryPid(e->d_name);
    if (pid == 0 || pid == ::getpid() || Running(pid)) continue;
    struct stat st {};
    if (::fstatat(fd, e->d_name, &st, AT_SYMLINK_NOFOLLOW) == 0 && S_ISREG(st.st_mode))
      stale.emplace_back(e->d_name);
  }
  int removed = 0;
  for (const std::string& name : stale)
    if (::unlinkat(fd, name.c_str(), 0) == 0) ++removed;
  ::closedir(d);
  return removed;
}

std::string ReadFile(const std::filesystem::path& file, const ReadLimits& limits) {
  const std::string kind(limits.kind);
  const std::string cannot = kind.empty() ? "cannot read: " : "cannot read " + kind + " file: ";
  const std::string too_large = (kind.empty() ? "file" : kind + " file") + " too large: ";
  auto fail = [&](const std::string& what) {
    throw InputError(OneLine(Printable(file.string(), 4096) + ": " + what));
  };
  std::error_code ec;
  const std::filesystem::file_status status = std::filesystem::status(file, ec);
  if (ec || !std::filesystem::exists(status)) {
    if (ec && ec != std::errc::no_such_file_or_directory) fail(cannot + ec.message());
    fail(cannot + "no such file");
  }
  if (std::filesystem::is_directory(status)) fail(cannot + "it is a directory");
  if (!std::filesystem::is_regular_file(status)) fail(cannot + "not a regular file");
  const std::uintmax_t size = std::filesystem::file_size(file, ec);
  if (!ec && size > limits.max_bytes) {
    fail(too_large + std::to_string(size) + " bytes (at most " + std::to_string(limits.max_bytes) +
         ")");
  }
  errno = 0;
  std::ifstream in(file, std::ios::binary);
  if (!in) fail(cannot + std::string(errno != 0 ? std::strerror(errno) : "cannot open"));
  std::string text;
  std::array<char, 65536> buffer{};
  while (in) {
    in.read(buffer.data(), buffer.size());
    text.append(buffer.data(), static_cast<std::size_t>(in.gcount()));
    // The file may grow between the size check and the read.
    if (text.size() > limits.max_bytes) {
      fail(too_large + "more than " + std::to_string(limits.max_bytes) + " bytes");
    }
  }
  if (in.bad()) fail(cannot + std::string(errno != 0 ? std::strerror(errno) : "read error"));
  return text;
}

}  // namespace regrasp::base
