// Tests for regrasp/base/files.h: atomic writes, temporary files and whole-file reads.
#include "regrasp/base/files.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "regrasp/base/check.h"

namespace regrasp::base {
namespace {

namespace fs = std::filesystem;

// A fresh, empty directory for one test, removed afterwards.
class FilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("regrasp_files_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // The names in the directory, sorted.
  std::vector<std::string> Names() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_))
      names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }

  // The file's bytes, read independently of ReadFile.
  static std::string Bytes(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  }

  fs::path dir_;
};

// Atomic writes replace the file, leave no temporary behind, and fail with the path's reason.
TEST_F(FilesTest, WriteFileAtomicallyReplacesTheTarget) {
  WriteFileAtomically(dir_ / "f.txt", "one\n");
  WriteFileAtomically(dir_ / "f.txt", "two\n");
  EXPECT_EQ(Bytes(dir_ / "f.txt"), "two\n");
  EXPECT_EQ(Names(), std::vector<std::string>{"f.txt"});
  try {
    WriteFileAtomically(dir_ / "no" / "such" / "f.txt", "x");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), (dir_ / "no" / "such" / "f.txt").string() +
                                         ": cannot write: No such file or directory");
  }
}

// When the rename fails (the target is a directory), the target is untouched, the temporary file
// is removed, and the error names the path.
TEST_F(FilesTest, FailedRenameLeavesNoTemporary) {
  fs::create_directory(dir_ / "target");
  try {
    WriteFileAtomically(dir_ / "target", "text");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), (dir_ / "target").string() + ": cannot write: Is a directory");
  }
  EXPECT_EQ(Names(), std::vector<std::string>{"target"});
  EXPECT_TRUE(fs::is_directory(dir_ / "target"));
}

// Bytes are written as given: NUL, CR LF, bytes over 0x7f, and the empty text.
TEST_F(FilesTest, WritesAndReadsEveryByte) {
  const std::string text("a\0b\r\n\xff\x80z", 8);
  WriteFileAtomically(dir_ / "bin", text);
  EXPECT_EQ(Bytes(dir_ / "bin"), text);
  EXPECT_EQ(ReadFile(dir_ / "bin"), text);
  WriteFileAtomically(dir_ / "empty", "");
  EXPECT_EQ(fs::file_size(dir_ / "empty"), 0u);
  EXPECT_EQ(ReadFile(dir_ / "empty"), "");
}

// ReadFile's refusals, each with its message: a missing file, a directory, a FIFO (not a regular
// file), a file over the limit (and one exactly at it, which is read); the kind names the file.
TEST_F(FilesTest, ReadFileRefusesWhatIsNotASmallRegularFile) {
  auto message = [](const fs::path& file, const ReadLimits& limits) -> std::string {
    try {
      ReadFile(file, limits);
    } catch (const InputError& e) {
      return e.what();
    }
    return "no error";
  };
  const std::string d = dir_.string();
  EXPECT_EQ(message(dir_ / "missing", {}), d + "/missing: cannot read: no such file");
  EXPECT_EQ(message(dir_ / "missing", {"scene"}),
            d + "/missing: cannot read scene file: no such file");
  EXPECT_EQ(message(dir_, {"plan"}), d + ": cannot read plan file: it is a directory");
  ASSERT_EQ(::mkfifo((dir_ / "fifo").c_str(), 0600), 0);
  EXPECT_EQ(message(dir_ / "fifo", {"run"}), d + "/fifo: cannot read run file: not a regular file");
  std::ofstream(dir_ / "ten", std::ios::binary) << "0123456789";
  EXPECT_EQ(message(dir_ / "ten", {"scene", 9}),
            d + "/ten: scene file too large: 10 bytes (at most 9)");
  EXPECT_EQ(message(dir_ / "ten", {"", 9}), d + "/ten: file too large: 10 bytes (at most 9)");
  EXPECT_EQ(ReadFile(dir_ / "ten", {"scene", 10}), "0123456789");
}

// A path with a line break in it is shown escaped, so the message stays on one line.
TEST_F(FilesTest, ReadFileMessageIsOneLine) {
  try {
    ReadFile(dir_ / "a\nb");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), dir_.string() + "/a\\nb: cannot read: no such file");
  }
}

// WriteTempFile makes ".<name>.tmp.<pid>.<n>" next to the target, with the text, a new name on
// every call; it does not touch the target.
TEST_F(FilesTest, WriteTempFileNamesAHiddenSibling) {
  std::ofstream(dir_ / "plan.json") << "old";
  const TempFile a = WriteTempFile(dir_, "plan.json", "new", /*sync=*/true);
  const TempFile b = WriteTempFile(dir_, "plan.json", "newer", /*sync=*/false);
  ASSERT_EQ(a.error, 0);
  ASSERT_EQ(b.error, 0);
  const std::string prefix = ".plan.json.tmp." + std::to_string(::getpid()) + ".";
  EXPECT_EQ(a.path.parent_path(), dir_);
  EXPECT_TRUE(a.path.filename().string().starts_with(prefix)) << a.path;
  EXPECT_TRUE(b.path.filename().string().starts_with(prefix)) << b.path;
  EXPECT_NE(a.path, b.path);
  EXPECT_EQ(Bytes(a.path), "new");
  EXPECT_EQ(Bytes(b.path), "newer");
  EXPECT_EQ(Bytes(dir_ / "plan.json"), "old");
}

// A name left behind by an earlier run (here: the next three names, planted) is skipped and left
// as it is; O_EXCL never writes into it.
TEST_F(FilesTest, WriteTempFileSkipsStaleNames) {
  const TempFile first = WriteTempFile(dir_, "f", "1", /*sync=*/false);
  ASSERT_EQ(first.error, 0);
  const std::string name = first.path.filename().string();
  const std::size_t dot = name.rfind('.');
  const unsigned long n = std::stoul(name.substr(dot + 1));
  for (unsigned long k = n + 1; k <= n + 3; ++k) {
    std::ofstream(dir_ / (name.substr(0, dot + 1) + std::to_string(k))) << "stale";
  }
  const TempFile next = WriteTempFile(dir_, "f", "2", /*sync=*/false);
  ASSERT_EQ(next.error, 0);
  EXPECT_EQ(next.path.filename().string(), name.substr(0, dot + 1) + std::to_string(n + 4));
  EXPECT_EQ(Bytes(next.path), "2");
  for (unsigned long k = n + 1; k <= n + 3; ++k) {
    EXPECT_EQ(Bytes(dir_ / (name.substr(0, dot + 1) + std::to_string(k))), "stale");
  }
}

// A missing directory is an errno, not an exception, and nothing is created.
TEST_F(FilesTest, WriteTempFileReportsTheErrno) {
  const TempFile t = WriteTempFile(dir_ / "missing", "f", "x", /*sync=*/false);
  EXPECT_EQ(t.error, ENOENT);
  EXPECT_TRUE(t.path.empty());
  EXPECT_TRUE(Names().empty());
}

// A file that cannot be opened: InputError "<file>: cannot read: <reason>".
TEST_F(FilesTest, ReadFileNamesTheFileItCannotRead) {
  try {
    (void)ReadFile(dir_ / "missing.txt");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              (dir_ / "missing.txt").string() + ": cannot read: no such file");
  }
}

}  // namespace
}  // namespace regrasp::base
