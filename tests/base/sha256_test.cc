// Tests for regrasp/base/sha256.h: SHA-256 against the FIPS 180-2 vectors, in memory and from a
// file.
#include "regrasp/base/sha256.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "regrasp/base/check.h"

namespace regrasp::base {
namespace {

namespace fs = std::filesystem;

// FIPS 180-2 appendix B: one block ("abc"), two blocks (448 bits), and a million 'a's; plus the
// empty message (padding alone).
TEST(Sha256Test, MatchesTheFipsVectors) {
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(Sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(Sha256Hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
}

// A file is hashed in 64 KiB pieces: the million 'a's read from disk give the same digest; a
// missing file is an InputError.
TEST(Sha256Test, FileDigestEqualsTheDigestOfItsBytes) {
  const fs::path dir =
      fs::temp_directory_path() / ("regrasp-sha256-test-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "a.txt", std::ios::binary) << std::string(1000000, 'a');
  EXPECT_EQ(FileSha256Hex(dir / "a.txt"),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
  EXPECT_THROW(FileSha256Hex(dir / "missing.txt"), InputError);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace regrasp::base
