#include "regrasp/base/files.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>

#include "regrasp/base/check.h"

namespace regrasp::base {

TempFile WriteTempFile(const std::filesystem::path& dir, std::string_view name,
                       std::string_view text, bool sync) {
  static std::atomic<unsigned long> counter{0};
  for (int attempt = 0;; ++attempt) {
    const std::filesystem::path tmp =
        dir / ("." + std::string(name) + ".tmp." + std::to_string(static_cast<long>(::getpid())) +
               "." + std::to_string(counter.fetch_add(1)));
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0) {
      if (errno == EEXIST && attempt < 100) continue;  // a stale temporary of an earlier run
      return {{}, errno};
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
    if (sync && error == 0 && ::fsync(fd) != 0) error = errno;
    if (::close(fd) != 0 && error == 0) error = errno;
    if (error != 0) {
      std::error_code ignored;
      std::filesystem::remove(tmp, ignored);
      return {{}, error};
    }
    return {tmp, 0};
  }
}

void WriteFileAtomically(const std::filesystem::path& path, std::string_view text) {
  auto fail = [&](int error) {
    throw InputError(path.string() + ": cannot write: " + std::strerror(error));
  };
  const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : ".";
  const TempFile tmp = WriteTempFile(dir, path.filename().string(), text, /*sync=*/false);
  if (tmp.error != 0) fail(tmp.error);
  if (::rename(tmp.path.c_str(), path.c_str()) != 0) {
    const int error = errno;
    std::error_code ignored;
    std::filesystem::remove(tmp.path, ignored);
    fail(error);
  }
}

std::string ReadFile(const std::filesystem::path& file) {
  errno = 0;
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    throw InputError(file.string() +
                     ": cannot read: " + (errno != 0 ? std::strerror(errno) : "cannot open"));
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(file.string() + ": cannot read: read error");
  return text.str();
}

}  // namespace regrasp::base
