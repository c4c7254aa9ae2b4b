#include "regrasp/base/files.h"

#include <fcntl.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>

#include "regrasp/base/check.h"
#include "regrasp/base/text.h"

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
