// Tests for regrasp/base/files.h: output directories, atomic writes that never follow a
// symlink, temporary files and their removal, whole-file reads.
#include "regrasp/base/files.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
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

  // The InputError message of `f`, or "no error".
  template <typename F>
  static std::string Message(F f) {
    try {
      f();
    } catch (const InputError& e) {
      return e.what();
    }
    return "no error";
  }

  static mode_t Umask() {
    const mode_t mask = ::umask(0);
    ::umask(mask);
    return mask;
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

// WriteTemporary makes ".<name>.tmp.<pid>.<n>" in the directory, with the text, a new name on
// every call; it does not touch the target.
TEST_F(FilesTest, WriteTemporaryNamesAHiddenSibling) {
  std::ofstream(dir_ / "plan.json") << "old";
  OutputDirectory dir(dir_);
  const std::string a = dir.WriteTemporary("plan.json", "new");
  const std::string b = dir.WriteTemporary("plan.json", "newer");
  const std::string prefix = ".plan.json.tmp." + std::to_string(::getpid()) + ".";
  EXPECT_TRUE(a.starts_with(prefix)) << a;
  EXPECT_TRUE(b.starts_with(prefix)) << b;
  EXPECT_NE(a, b);
  EXPECT_EQ(Bytes(dir_ / a), "new");
  EXPECT_EQ(Bytes(dir_ / b), "newer");
  EXPECT_EQ(Bytes(dir_ / "plan.json"), "old");
  struct stat st {};
  ASSERT_EQ(::stat((dir_ / a).c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0644u & ~Umask());
}

// A name left behind by an earlier run (here: the next three names, planted) is skipped and left
// as it is; O_EXCL never writes into it.
TEST_F(FilesTest, WriteTemporarySkipsStaleNames) {
  OutputDirectory dir(dir_);
  const std::string name = dir.WriteTemporary("f", "1");
  const std::size_t dot = name.rfind('.');
  const unsigned long n = std::stoul(name.substr(dot + 1));
  for (unsigned long k = n + 1; k <= n + 3; ++k) {
    std::ofstream(dir_ / (name.substr(0, dot + 1) + std::to_string(k))) << "stale";
  }
  const std::string next = dir.WriteTemporary("f", "2");
  EXPECT_EQ(next, name.substr(0, dot + 1) + std::to_string(n + 4));
  EXPECT_EQ(Bytes(dir_ / next), "2");
  for (unsigned long k = n + 1; k <= n + 3; ++k) {
    EXPECT_EQ(Bytes(dir_ / (name.substr(0, dot + 1) + std::to_string(k))), "stale");
  }
}

// A missing directory cannot be opened: one error naming it, and nothing is created.
TEST_F(FilesTest, OutputDirectoryNamesAMissingDirectory) {
  EXPECT_EQ(Message([&] { OutputDirectory dir(dir_ / "missing"); }),
            (dir_ / "missing").string() + ": cannot open directory: No such file or directory");
  EXPECT_TRUE(Names().empty());
}

// A symlink in place of the final name is refused, whatever it points at (a file, nothing), and
// the file it points at keeps its bytes; the temporary is gone.
TEST_F(FilesTest, RefusesToWriteThroughASymlinkedName) {
  std::ofstream(dir_ / "target") << "precious";
  fs::create_symlink("target", dir_ / "plan.json");
  fs::create_symlink("nowhere", dir_ / "dangling");
  const std::string refusal = ": is a symbolic link; refusing to write through it";
  EXPECT_EQ(Message([&] { WriteFileAtomically(dir_ / "plan.json", "new"); }),
            (dir_ / "plan.json").string() + refusal);
  EXPECT_EQ(Message([&] { WriteFileAtomically(dir_ / "dangling", "new"); }),
            (dir_ / "dangling").string() + refusal);
  OutputDirectory dir(dir_);
  EXPECT_EQ(Message([&] { (void)dir.OpenFile("plan.json"); }),
            (dir_ / "plan.json").string() + refusal);
  EXPECT_EQ(Message([&] { (void)dir.OpenFile("dangling"); }),
            (dir_ / "dangling").string() + refusal);
  EXPECT_EQ(Bytes(dir_ / "target"), "precious");
  EXPECT_FALSE(fs::exists(dir_ / "nowhere"));
  EXPECT_EQ(Names(), (std::vector<std::string>{"dangling", "plan.json", "target"}));
  EXPECT_TRUE(fs::is_symlink(dir_ / "plan.json"));
}

// A symlink in place of the directory is refused (even one to a real directory), by the writer,
// by OutputDirectory and by MakeOutputDirectory, with or without a trailing slash; nothing is
// written into the directory it points at.
TEST_F(FilesTest, RefusesASymlinkedDirectory) {
  fs::create_directory(dir_ / "real");
  fs::create_directory_symlink("real", dir_ / "link");
  const std::string link = (dir_ / "link").string();
  const std::string refusal = ": is a symbolic link; refusing to write through it";
  EXPECT_EQ(Message([&] { WriteFileAtomically(dir_ / "link" / "f.txt", "x"); }), link + refusal);
  EXPECT_EQ(Message([&] { OutputDirectory dir(dir_ / "link"); }), link + refusal);
  EXPECT_EQ(Message([&] { OutputDirectory dir(link + "/"); }), link + refusal);
  EXPECT_EQ(MakeOutputDirectory(dir_ / "link"), "is a symbolic link; refusing to write through it");
  EXPECT_EQ(MakeOutputDirectory(link + "/"), "is a symbolic link; refusing to write through it");
  EXPECT_TRUE(fs::is_empty(dir_ / "real"));
}

// MakeOutputDirectory creates missing parents, accepts an existing directory, and names what is
// in the way.
TEST_F(FilesTest, MakeOutputDirectoryCreatesOrExplains) {
  EXPECT_EQ(MakeOutputDirectory(dir_ / "a" / "b" / "c"), "");
  EXPECT_TRUE(fs::is_directory(dir_ / "a" / "b" / "c"));
  EXPECT_EQ(MakeOutputDirectory(dir_ / "a" / "b" / "c"), "");
  EXPECT_EQ(MakeOutputDirectory((dir_ / "a").string() + "/"), "");
  std::ofstream(dir_ / "file") << "x";
  EXPECT_EQ(MakeOutputDirectory(dir_ / "file"), "exists and is not a directory");
  EXPECT_EQ(MakeOutputDirectory(dir_ / "file" / "sub"), "cannot create directory: Not a directory");
  // A link further up the path is the user's and followed.
  fs::create_directory_symlink("a", dir_ / "up");
  EXPECT_EQ(MakeOutputDirectory(dir_ / "up" / "d"), "");
  EXPECT_TRUE(fs::is_directory(dir_ / "a" / "d"));
}

// OpenFile creates a new file or truncates a regular one, and refuses what is not a regular
// file (a FIFO would block a writer, a directory cannot be one).
TEST_F(FilesTest, OpenFileTruncatesRegularFilesOnly) {
  std::ofstream(dir_ / "old.log") << "earlier log";
  ASSERT_EQ(::mkfifo((dir_ / "fifo").c_str(), 0600), 0);
  fs::create_directory(dir_ / "sub");
  OutputDirectory dir(dir_);
  for (const char* name : {"old.log", "new.log"}) {
    const int fd = dir.OpenFile(name);
    ASSERT_GE(fd, 0);
    ASSERT_EQ(::write(fd, "abc", 3), 3);
    ::close(fd);
    EXPECT_EQ(Bytes(dir_ / name), "abc") << name;
  }
  EXPECT_EQ(Message([&] { (void)dir.OpenFile("fifo"); }),
            (dir_ / "fifo").string() + ": not a regular file");
  EXPECT_EQ(Message([&] { (void)dir.OpenFile("sub"); }),
            (dir_ / "sub").string() + ": not a regular file");
}

// An existing regular file is replaced atomically: another open descriptor of the old file still
// reads the old bytes (a new inode took the name), and no temporary is left.
TEST_F(FilesTest, AtomicReplaceOfAnExistingFile) {
  std::ofstream(dir_ / "summary.csv") << "old rows\n";
  std::ifstream reader(dir_ / "summary.csv");
  WriteFileAtomically(dir_ / "summary.csv", "new rows\n");
  EXPECT_EQ(Bytes(dir_ / "summary.csv"), "new rows\n");
  std::string old_line;
  std::getline(reader, old_line);
  EXPECT_EQ(old_line, "old rows");
  EXPECT_EQ(Names(), std::vector<std::string>{"summary.csv"});
}

// CommitIfAbsent publishes a new name, and refuses (false, temporary removed) a taken one, a
// symlink included, leaving it as it was.
TEST_F(FilesTest, CommitIfAbsentNeverReplaces) {
  OutputDirectory dir(dir_);
  EXPECT_TRUE(dir.CommitIfAbsent(dir.WriteTemporary("a.yaml", "one"), "a.yaml"));
  EXPECT_FALSE(dir.CommitIfAbsent(dir.WriteTemporary("a.yaml", "two"), "a.yaml"));
  fs::create_symlink("a.yaml", dir_ / "b.yaml");
  EXPECT_FALSE(dir.CommitIfAbsent(dir.WriteTemporary("b.yaml", "three"), "b.yaml"));
  EXPECT_EQ(Bytes(dir_ / "a.yaml"), "one");
  EXPECT_EQ(Names(), (std::vector<std::string>{"a.yaml", "b.yaml"}));
}

// RemoveStaleTemporaries removes the temporaries of a pid that no longer runs (a child that has
// been reaped) and keeps a running process's (this one's, and the parent's), unrelated files,
// names that only look similar, and a directory of the temporary pattern.
TEST_F(FilesTest, RemoveStaleTemporariesRemovesOnlyDeadWriters) {
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) ::_exit(0);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);  // reaped: its pid names no process now
  ASSERT_NE(::kill(child, 0), 0);
  const std::string dead = std::to_string(child), self = std::to_string(::getpid()),
                    parent = std::to_string(::getppid());
  const std::vector<std::string> stale = {".plan.json.tmp." + dead + ".0",
                                          ".engine.lcmlog.tmp." + dead + ".17"};
  const std::vector<std::string> kept = {".plan.json.tmp." + self + ".3",
                                         ".summary.csv.tmp." + parent + ".0",
                                         "plan.json",
                                         "plan.json.tmp." + dead + ".0",    // not hidden
                                         ".tmp." + dead + ".0",             // no name
                                         ".plan.json.tmp." + dead,          // no counter
                                         ".plan.json.tmp.x" + dead + ".0",  // not a pid
                                         ".plan.json.tmp." + dead + ".0.bak"};
  for (const std::string& name : stale) std::ofstream(dir_ / name) << "left by a killed writer";
  for (const std::string& name : kept) std::ofstream(dir_ / name) << "keep";
  fs::create_directory(dir_ / (".dir.tmp." + dead + ".1"));
  EXPECT_EQ(RemoveStaleTemporaries(dir_), 2);
  std::vector<std::string> want = kept;
  want.push_back(".dir.tmp." + dead + ".1");
  std::sort(want.begin(), want.end());
  EXPECT_EQ(Names(), want);
  EXPECT_EQ(RemoveStaleTemporaries(dir_), 0);
  EXPECT_EQ(RemoveStaleTemporaries(dir_ / "missing"), 0);
}

// A symlink in place of the directory is not followed: its temporaries stay.
TEST_F(FilesTest, RemoveStaleTemporariesDoesNotFollowASymlink) {
  fs::create_directory(dir_ / "real");
  fs::create_directory_symlink("real", dir_ / "link");
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) ::_exit(0);
  ASSERT_EQ(::waitpid(child, nullptr, 0), child);
  const std::string tmp = ".a.tmp." + std::to_string(child) + ".0";
  std::ofstream(dir_ / "real" / tmp) << "x";
  EXPECT_EQ(RemoveStaleTemporaries(dir_ / "link"), 0);
  EXPECT_TRUE(fs::exists(dir_ / "real" / tmp));
  EXPECT_EQ(RemoveStaleTemporaries(dir_ / "real"), 1);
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
