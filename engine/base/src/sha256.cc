// SHA-256 for sha256.h, computed by Nettle (Debian's nettle-dev): a scene or experiment file's
// identity in summaries, so a rerun can tell an unchanged file from an edited one. Checked against
// the FIPS 180-2 example vectors in tests/base/sha256_test.cc.
#include "regrasp/base/sha256.h"

#include <nettle/sha2.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <string>
#include <string_view>

#include "regrasp/base/check.h"

namespace regrasp::base {
namespace {

// A running SHA-256: bytes in, 64 lower-case hex digits out.
class Sha256 {
 public:
  Sha256() { sha256_init(&ctx_); }

  void Update(const char* data, std::size_t size) {
    sha256_update(&ctx_, size, reinterpret_cast<const std::uint8_t*>(data));
  }

  std::string HexDigest() {
    std::array<std::uint8_t, SHA256_DIGEST_SIZE> digest{};
    sha256_digest(&ctx_, digest.size(), digest.data());
    static constexpr char kHex[] = "0123456789abcdef";
    std::string hex;
    hex.reserve(2 * digest.size());
    for (std::uint8_t byte : digest) {
      hex += kHex[byte >> 4];
      hex += kHex[byte & 0x0f];
    }
    return hex;
  }

 private:
  sha256_ctx ctx_{};
};

}  // namespace

std::string Sha256Hex(std::string_view bytes) {
  Sha256 sha;
  sha.Update(bytes.data(), bytes.size());
  return sha.HexDigest();
}

std::string FileSha256Hex(const std::filesystem::path& file) {
  errno = 0;
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    throw InputError(file.string() +
                     ": cannot read: " + (errno != 0 ? std::strerror(errno) : "cannot open"));
  }
  Sha256 sha;
  std::array<char, 65536> buffer{};
  while (in) {
    in.read(buffer.data(), buffer.size());
    sha.Update(buffer.data(), static_cast<std::size_t>(in.gcount()));
  }
  if (in.bad()) {
    throw InputError(file.string() +
                     ": cannot read: " + (errno != 0 ? std::strerror(errno) : "read error"));
  }
  return sha.HexDigest();
}

}  // namespace regrasp::base
