// A deterministic mutational driver for the fuzz targets (fuzz_target.h), linked with one target's
// LLVMFuzzerTestOneInput when the build does not use libFuzzer.
//
//   fuzz_<target> [--seed S] [--runs N] [--max-len BYTES] [--timeout-s T] [--out DIR]
//                 [--save-input K]                   (also writes input K, e.g. the slowest)
//   fuzz_<target> --write-corpus DIR      the seeds as files, for a libFuzzer binary
//   fuzz_<target> FILE...                 runs each file once (reproduces a finding)
//
// The inputs are a pure function of the seed (and the target, whose seeds and accepted inputs are
// deterministic): the seeds first, then mutations of the pool — the seeds plus every input the
// target accepted whole (NoteAccepted). The run ends with a line giving the input count, the
// rate, the slowest input and a hash of every input generated, so two runs with one seed can be
// compared. A finding (the target's Finding(), a crash, an abort, an input running longer than
// --timeout-s of CPU time, or ten times that of wall time: a hang that blocks) writes the input to
// DIR/fuzz-<target>-seed<S>-input<K>.bin, prints where and how to reproduce it, and exits non-zero;
// a clean run exits 0.
#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>
#include <unordered_set>
#include <vector>

#include "fuzz_target.h"

namespace regrasp::fuzz {
namespace {

// ---- Randomness: splitmix64, the same sequence on every platform (no <random> distributions,
// whose algorithms the standard leaves to the library).
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t Next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, n), n >= 1 (the modulo bias is irrelevant here).
  std::size_t Below(std::size_t n) { return n <= 1 ? 0 : static_cast<std::size_t>(Next() % n); }
  bool OneIn(std::size_t n) { return Below(n) == 0; }

 private:
  std::uint64_t state_;
};

std::uint64_t Fnv1a(std::uint64_t h, const void* data, std::size_t size) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < size; ++i) h = (h ^ p[i]) * 0x100000001b3ULL;
  return h;
}
constexpr std::uint64_t kFnvBasis = 0xcbf29ce484222325ULL;

// ---- Mutations. Inputs are byte strings (std::string, any bytes).

const std::int64_t kInteresting32[] = {std::numeric_limits<std::int32_t>::min(),
                                       std::numeric_limits<std::int32_t>::max(),
                                       0,
                                       -1,
                                       1,
                                       2,
                                       0x7f,
                                       0x80,
                                       0xff,
                                       0x100,
                                       0xffff,
                                       0x10000,
                                       std::numeric_limits<std::int32_t>::min() + 1,
                                       std::numeric_limits<std::int32_t>::max() - 1};

std::uint64_t DoubleBits(double d) {
  std::uint64_t u;
  std::memcpy(&u, &d, sizeof u);
  return u;
}

void PutInt(std::string& s, std::size_t pos, std::uint64_t v, int bytes, bool big_endian) {
  for (int i = 0; i < bytes && pos + static_cast<std::size_t>(i) < s.size(); ++i) {
    const int shift = 8 * (big_endian ? bytes - 1 - i : i);
    s[pos + static_cast<std::size_t>(i)] = static_cast<char>((v >> shift) & 0xff);
  }
}

std::size_t Offset(Rng& rng, std::size_t size, std::size_t width) {
  if (size <= width) return 0;
  std::size_t pos = rng.Below(size - width + 1);
  if (rng.OneIn(2)) pos -= pos % width;  // aligned half the time (LCM fields are not aligned)
  return pos;
}

void InterestingInt32(Rng& rng, std::string& s) {
  if (s.size() < 4) return;
  const std::size_t pos = Offset(rng, s.size(), 4);
  std::int64_t v;
  switch (rng.Below(3)) {
    case 0:  // a length: what is left after the field, off by one either way, or the whole input
      v = static_cast<std::int64_t>(s.size() - pos - 4) + static_cast<std::int64_t>(rng.Below(3)) -
          1;
      if (rng.OneIn(4)) v = static_cast<std::int64_t>(s.size());
      break;
    default:
      v = kInteresting32[rng.Below(std::size(kInteresting32))];
  }
  PutInt(s, pos, static_cast<std::uint32_t>(v), 4, !rng.OneIn(4));  // LCM is big-endian
}

void Interesting64(Rng& rng, std::string& s) {
  if (s.size() < 8) return;
  const std::uint64_t values[] = {
      DoubleBits(std::numeric_limits<double>::quiet_NaN()),
      DoubleBits(std::numeric_limits<double>::infinity()),
      DoubleBits(-std::numeric_limits<double>::infinity()),
      DoubleBits(-0.0),
      DoubleBits(1e308),
      DoubleBits(std::numeric_limits<double>::denorm_min()),
      DoubleBits(-1.0),
      static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::min()),
      static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()),
      0,
      ~std::uint64_t{0}};
  PutInt(s, Offset(rng, s.size(), 8), values[rng.Below(std::size(values))], 8, !rng.OneIn(4));
}

void FlipBits(Rng& rng, std::string& s) {
  if (s.empty()) return;
  const std::size_t n = 1 + rng.Below(8);
  for (std::size_t i = 0; i < n; ++i)
    s[rng.Below(s.size())] ^= static_cast<char>(1 << rng.Below(8));
}

void SetByte(Rng& rng, std::string& s) {
  if (s.empty()) return;
  const unsigned char values[] = {0, 1, 0x7f, 0x80, 0xff, '\n', ' ', '\t', ':', '"', '\\', 0xc3};
  s[rng.Below(s.size())] = static_cast<char>(rng.OneIn(2) ? values[rng.Below(std::size(values))]
                                                          : static_cast<unsigned char>(rng.Next()));
}

void InsertBytes(Rng& rng, std::string& s) {
  const std::size_t pos = rng.Below(s.size() + 1);
  const std::size_t n = 1 + rng.Below(16);
  std::string chunk;
  const bool repeat = rng.OneIn(2);
  const auto c = static_cast<char>(rng.Next());
  for (std::size_t i = 0; i < n; ++i) chunk += repeat ? c : static_cast<char>(rng.Next());
  s.insert(pos, chunk);
}

void DeleteBytes(Rng& rng, std::string& s) {
  if (s.empty()) return;
  const std::size_t pos = rng.Below(s.size());
  s.erase(pos, 1 + rng.Below(std::min<std::size_t>(64, s.size() - pos)));
}

void Truncate(Rng& rng, std::string& s) { s.resize(rng.Below(s.size() + 1)); }

void CopyChunk(Rng& rng, std::string& s) {  // duplicates a piece of the input inside it
  if (s.empty()) return;
  const std::size_t from = rng.Below(s.size());
  const std::string chunk =
      s.substr(from, 1 + rng.Below(std::min<std::size_t>(128, s.size() - from)));
  const std::size_t to = rng.Below(s.size() + 1);
  if (rng.OneIn(2))
    s.insert(to, chunk);
  else
    s.replace(to, chunk.size(), chunk);
}

void Splice(Rng& rng, std::string& s, const std::string& other) {
  const std::size_t cut = rng.Below(s.size() + 1);
  const std::size_t from = rng.Below(other.size() + 1);
  s = s.substr(0, cut) + other.substr(from);
}

// ---- Text mutations (YAML, JSON): lines and tokens.

std::vector<std::pair<std::size_t, std::size_t>> Lines(const std::string& s) {  // [begin, end)
  std::vector<std::pair<std::size_t, std::size_t>> out;
  std::size_t b = 0;
  while (b < s.size()) {
    std::size_t e = s.find('\n', b);
    e = e == std::string::npos ? s.size() : e + 1;
    out.emplace_back(b, e);
    b = e;
  }
  return out;
}

bool WordChar(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
         c == '_' || c == '-' || c == '+';
}

// Tokens: maximal runs of word characters; numbers are those starting with a digit or a sign or
// point followed by one.
std::vector<std::pair<std::size_t, std::size_t>> Tokens(const std::string& s, bool numbers_only) {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  for (std::size_t i = 0; i < s.size();) {
    if (!WordChar(s[i])) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < s.size() && WordChar(s[j])) ++j;
    const bool number =
        (s[i] >= '0' && s[i] <= '9') || (j > i + 1 && (s[i] == '-' || s[i] == '+' || s[i] == '.') &&
                                         s[i + 1] >= '0' && s[i + 1] <= '9');
    if (!numbers_only || number) out.emplace_back(i, j);
    i = j;
  }
  return out;
}

const char* const kNumbers[] = {"nan",
                                ".nan",
                                ".inf",
                                "-.inf",
                                "inf",
                                "1e308",
                                "-1e308",
                                "1e309",
                                "-0",
                                "0",
                                "-1",
                                "1e-320",
                                "4.9e-324",
                                "2147483647",
                                "2147483648",
                                "-2147483649",
                                "4294967296",
                                "9223372036854775807",
                                "9223372036854775808",
                                "18446744073709551616",
                                "0x10",
                                "1_000",
                                "1.",
                                ".5",
                                "+1",
                                "0.1e-7",
                                "1e6",
                                "1000001",
                                "99999999999999999999999999999999"};

const char* const kSpecials[] = {"~",
                                 "null",
                                 "true",
                                 "[]",
                                 "{}",
                                 "\"\"",
                                 "''",
                                 "&a x",
                                 "*a",
                                 "!!str",
                                 "!!binary aGk=",
                                 "<<: *a",
                                 "!tag",
                                 "? x",
                                 "|",
                                 ">",
                                 "\"\\u0000\"",
                                 "\"\\xff\"",
                                 "'",
                                 "\t",
                                 "---",
                                 "...",
                                 "#",
                                 "[1, 2",
                                 "{a: 1",
                                 "\"\\ud800\"",
                                 "[[[[[[[[",
                                 "- - -",
                                 ": :",
                                 "\xff\xfe",
                                 "\xc3\x28",
                                 "\xe2\x82",
                                 "null\n...\n"};

void ReplaceToken(Rng& rng, std::string& s, bool numbers_only, const std::string& with) {
  const auto tokens = Tokens(s, numbers_only);
  if (tokens.empty()) return;
  const auto [b, e] = tokens[rng.Below(tokens.size())];
  s.replace(b, e - b, with);
}

std::string HugeText(Rng& rng, std::size_t max_len) {
  const std::size_t n =
      1 + rng.Below(std::max<std::size_t>(1, std::min<std::size_t>(max_len, 20000)));
  switch (rng.Below(4)) {
    case 0:
      return std::string(n, 'a');
    case 1:
      return std::string(n, '[');  // deep nesting
    case 2: {
      std::string t;
      while (t.size() < n) t += "{a: ";
      return t;
    }
    default:
      return std::string(n, '9');  // a huge number
  }
}

void TextMutation(Rng& rng, std::string& s, const std::string& other, std::size_t max_len) {
  const auto lines = Lines(s);
  switch (rng.Below(9)) {
    case 0:  // duplicate a line
      if (!lines.empty()) {
        const auto [b, e] = lines[rng.Below(lines.size())];
        s.insert(e, s.substr(b, e - b));
      }
      break;
    case 1:  // delete a line
      if (!lines.empty()) {
        const auto [b, e] = lines[rng.Below(lines.size())];
        s.erase(b, e - b);
      }
      break;
    case 2:  // swap two lines
      if (lines.size() >= 2) {
        auto x = lines[rng.Below(lines.size())], y = lines[rng.Below(lines.size())];
        if (x.first > y.first) std::swap(x, y);
        if (x.first != y.first) {
          const std::string lx = s.substr(x.first, x.second - x.first);
          const std::string ly = s.substr(y.first, y.second - y.first);
          s.replace(y.first, ly.size(), lx);
          s.replace(x.first, lx.size(), ly);
        }
      }
      break;
    case 3:
    case 4:  // replace a number
      ReplaceToken(rng, s, true, kNumbers[rng.Below(std::size(kNumbers))]);
      break;
    case 5:  // replace a word with something YAML or JSON treats specially
      ReplaceToken(rng, s, false, kSpecials[rng.Below(std::size(kSpecials))]);
      break;
    case 6:  // a huge string, number or nesting in place of a word
      ReplaceToken(rng, s, false, HugeText(rng, max_len));
      break;
    case 7:  // indent or dedent a line
      if (!lines.empty()) {
        const auto [b, e] = lines[rng.Below(lines.size())];
        if (rng.OneIn(2))
          s.insert(b, "  ");
        else if (e - b >= 2 && s.compare(b, 2, "  ") == 0)
          s.erase(b, 2);
      }
      break;
    default: {  // a line of another input
      const auto theirs = Lines(other);
      if (theirs.empty()) break;
      const auto [ob, oe] = theirs[rng.Below(theirs.size())];
      const std::size_t at = lines.empty() ? 0 : lines[rng.Below(lines.size())].first;
      s.insert(at, other.substr(ob, oe - ob));
    }
  }
}

void Mutate(Rng& rng, std::string& s, const std::string& other, InputKind kind,
            std::size_t max_len) {
  const std::size_t stack = 1 + (rng.OneIn(2) ? 0 : rng.Below(4));
  for (std::size_t k = 0; k < stack; ++k) {
    // Text inputs get line and token mutations half the time: most byte mutations of a text make
    // it fail the first checks (a control byte, invalid UTF-8).
    const std::size_t pick = rng.Below(kind == InputKind::kText ? 20 : 12);
    switch (pick) {
      case 0:
        FlipBits(rng, s);
        break;
      case 1:
        SetByte(rng, s);
        break;
      case 2:
        InsertBytes(rng, s);
        break;
      case 3:
        DeleteBytes(rng, s);
        break;
      case 4:
        Splice(rng, s, other);
        break;
      case 5:
      case 6:
        InterestingInt32(rng, s);
        break;
      case 7:
        Interesting64(rng, s);
        break;
      case 8:
        if (rng.OneIn(4)) Truncate(rng, s);
        break;
      case 9:
        CopyChunk(rng, s);
        break;
      case 10:
      case 11:
        if (kind == InputKind::kBinary)
          InterestingInt32(rng, s);
        else
          TextMutation(rng, s, other, max_len);
        break;
      default:
        TextMutation(rng, s, other, max_len);
    }
  }
  if (s.size() > max_len) s.resize(max_len);
}

// ---- Findings: the input under test is kept where a signal handler and the watchdog can write
// it out.

struct Current {
  std::string target;
  std::filesystem::path out_dir = ".";
  std::uint64_t seed = 0;
  // The input being run and where it would be written (set before the input runs).
  std::string input;
  std::string finding_path;
  std::atomic<std::int64_t> started_ns{0};      // wall clock (NowNs); 0: no input running
  std::atomic<std::int64_t> started_cpu_ns{0};  // the process's CPU time (CpuNs) then
  std::atomic<bool> reported{false};
};
Current current;

void WriteAll(int fd, const void* data, std::size_t size) {
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = ::write(fd, p, size);
    if (n <= 0) return;
    p += n;
    size -= static_cast<std::size_t>(n);
  }
}

void WriteErr(const char* text) { WriteAll(2, text, std::strlen(text)); }

// Async-signal-safe: open, write and close only, on strings prepared before the input ran.
void SaveCurrentInput(const char* why) {
  if (current.reported.exchange(true)) return;
  const int fd = ::open(current.finding_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd >= 0) {
    WriteAll(fd, current.input.data(), current.input.size());
    ::close(fd);
  }
  WriteErr("fuzz_");
  WriteErr(current.target.c_str());
  WriteErr(": FINDING (");
  WriteErr(why);
  WriteErr("); input written to ");
  WriteErr(current.finding_path.c_str());
  WriteErr("\nreproduce: fuzz_");
  WriteErr(current.target.c_str());
  WriteErr(" ");
  WriteErr(current.finding_path.c_str());
  WriteErr("\n");
}

void OnFatalSignal(int sig) {
  SaveCurrentInput(sig == SIGABRT   ? "abort"
                   : sig == SIGSEGV ? "SIGSEGV"
                   : sig == SIGBUS  ? "SIGBUS"
                   : sig == SIGFPE  ? "SIGFPE"
                                    : "SIGILL");
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

void InstallSignalHandlers() {
  // An alternate stack, so that a stack overflow (deep recursion on nested input) is reported too.
  static std::vector<char> alt(1 << 16);
  stack_t ss{};
  ss.ss_sp = alt.data();
  ss.ss_size = alt.size();
  ::sigaltstack(&ss, nullptr);
  struct sigaction sa {};
  sa.sa_handler = OnFatalSignal;
  sa.sa_flags = SA_ONSTACK;
  sigemptyset(&sa.sa_mask);
  for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) ::sigaction(sig, &sa, nullptr);
}

std::int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// CPU time used by the process (every thread; the watchdog's own is negligible), nanoseconds.
// The time limit is on CPU time, so that a busy machine (other jobs on the cores) does not turn
// a slow input into a finding; wall time backs it up, at ten times the limit, for an input that
// blocks instead of computing.
std::int64_t CpuNs() {
  timespec t{};
  ::clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<std::int64_t>(t.tv_sec) * 1000000000 + t.tv_nsec;
}
constexpr std::int64_t kWallFactor = 10;

// Reports an input that runs longer than the limit, and ends the process: a hang is a finding,
// and must not hold a ctest run forever.
class Watchdog {
 public:
  explicit Watchdog(double timeout_s)
      : timeout_ns_(static_cast<std::int64_t>(timeout_s * 1e9)), thread_([this] { Loop(); }) {}
  ~Watchdog() {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    thread_.join();
  }

 private:
  void Loop() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (!wake_.wait_for(lock, std::chrono::milliseconds(100), [this] { return stop_; })) {
      const std::int64_t started = current.started_ns.load(std::memory_order_acquire);
      if (started == 0) continue;
      const std::int64_t cpu_started = current.started_cpu_ns.load(std::memory_order_acquire);
      if (CpuNs() - cpu_started > timeout_ns_) {
        SaveCurrentInput("the input ran longer than the time limit (CPU time): a hang");
        std::_Exit(3);
      }
      if (NowNs() - started > kWallFactor * timeout_ns_) {
        SaveCurrentInput(
            "the input ran longer than ten times the time limit (wall time): it blocks");
        std::_Exit(3);
      }
    }
  }

  std::int64_t timeout_ns_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;
  std::thread thread_;
};

struct Options {
  std::uint64_t seed = 1;
  long long runs = 1000;
  std::size_t max_len = 64 * 1024;
  double timeout_s = 10.0;
  std::filesystem::path out_dir = ".";
  std::filesystem::path write_corpus;
  long long save_input = -1;  // --save-input K: also write input K (e.g. the slowest) to --out
  std::vector<std::string> files;
};

[[noreturn]] void Usage(const char* argv0, const std::string& problem) {
  std::fprintf(stderr,
               "%s: %s\nusage: %s [--seed S] [--runs N] [--max-len BYTES] [--timeout-s T] "
               "[--out DIR] [--save-input K] | --write-corpus DIR | FILE...\n",
               argv0, problem.c_str(), argv0);
  std::exit(2);
}

Options ParseArgs(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc) Usage(argv[0], a + " needs a value");
      return argv[++i];
    };
    try {
      if (a == "--seed") {
        o.seed = std::stoull(value());
      } else if (a == "--runs") {
        o.runs = std::stoll(value());
        if (o.runs < 0) Usage(argv[0], "--runs must be >= 0");
      } else if (a == "--max-len") {
        o.max_len = std::stoull(value());
        if (o.max_len < 1) Usage(argv[0], "--max-len must be >= 1");
      } else if (a == "--timeout-s") {
        o.timeout_s = std::stod(value());
        if (!(o.timeout_s > 0)) Usage(argv[0], "--timeout-s must be > 0");
      } else if (a == "--out") {
        o.out_dir = value();
      } else if (a == "--save-input") {
        o.save_input = std::stoll(value());
      } else if (a == "--write-corpus") {
        o.write_corpus = value();
      } else if (!a.empty() && a[0] == '-') {
        Usage(argv[0], "unknown option " + a);
      } else {
        o.files.push_back(a);
      }
    } catch (const std::logic_error&) {  // std::stoull and friends on a bad number
      Usage(argv[0], "bad value for " + a);
    }
  }
  return o;
}

// Runs one input under the finding machinery; returns the CPU time it took, in nanoseconds.
std::int64_t RunOne(const std::string& input, long long index) {
  current.input = input;
  current.finding_path =
      (current.out_dir / ("fuzz-" + current.target + "-seed" + std::to_string(current.seed) +
                          "-input" + std::to_string(index) + ".bin"))
          .string();
  const std::int64_t cpu_start = CpuNs();
  current.started_cpu_ns.store(cpu_start, std::memory_order_release);
  current.started_ns.store(NowNs(), std::memory_order_release);
  LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(current.input.data()),
                         current.input.size());
  current.started_ns.store(0, std::memory_order_release);
  return CpuNs() - cpu_start;
}

int Main(int argc, char** argv) {
  const Options o = ParseArgs(argc, argv);
  const TargetInfo target = Target();
  current.target = target.name;
  current.seed = o.seed;
  current.out_dir = o.out_dir;
  InstallSignalHandlers();

  if (!o.write_corpus.empty()) {
    std::filesystem::create_directories(o.write_corpus);
    for (std::size_t i = 0; i < target.seeds.size(); ++i) {
      std::ofstream out(o.write_corpus / ("seed-" + std::to_string(i)), std::ios::binary);
      out << target.seeds[i];
    }
    std::printf("fuzz_%s: %zu seeds written to %s\n", target.name.c_str(), target.seeds.size(),
                o.write_corpus.c_str());
    return 0;
  }

  const std::int64_t timeout_ns = static_cast<std::int64_t>(o.timeout_s * 1e9);
  if (!o.files.empty()) {  // reproduce
    Watchdog watchdog(o.timeout_s);
    for (std::size_t i = 0; i < o.files.size(); ++i) {
      std::ifstream in(o.files[i], std::ios::binary);
      if (!in) Usage(argv[0], "cannot read " + o.files[i]);
      const std::string input{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
      current.out_dir = std::filesystem::temp_directory_path();
      const std::int64_t ns = RunOne(input, static_cast<long long>(i));
      std::printf("fuzz_%s: %s: %zu bytes, no finding (%.3f ms CPU)\n", target.name.c_str(),
                  o.files[i].c_str(), input.size(), static_cast<double>(ns) * 1e-6);
    }
    return 0;
  }

  if (target.seeds.empty()) Finding("target " + target.name + " has no seeds");
  std::filesystem::create_directories(o.out_dir);
  Rng rng(o.seed);
  std::vector<std::string> pool(target.seeds.begin(), target.seeds.end());
  std::unordered_set<std::uint64_t> in_pool;
  for (const std::string& s : pool) in_pool.insert(Fnv1a(kFnvBasis, s.data(), s.size()));
  constexpr std::size_t kMaxPool = 512;
  std::uint64_t inputs_hash = kFnvBasis;
  long long accepted = 0;
  std::int64_t slowest_ns = 0;
  long long slowest_index = -1;

  Watchdog watchdog(o.timeout_s);
  const std::int64_t t0 = NowNs();
  for (long long k = 0; k < o.runs; ++k) {
    std::string input;
    if (static_cast<std::size_t>(k) < target.seeds.size()) {
      input = target.seeds[static_cast<std::size_t>(k)];
      if (input.size() > o.max_len) input.resize(o.max_len);
    } else {
      input = pool[rng.Below(pool.size())];
      Mutate(rng, input, pool[rng.Below(pool.size())], target.kind, o.max_len);
    }
    const std::uint64_t size = input.size();
    inputs_hash = Fnv1a(inputs_hash, &size, sizeof size);
    inputs_hash = Fnv1a(inputs_hash, input.data(), input.size());

    if (k == o.save_input) {
      const std::filesystem::path path =
          o.out_dir / ("fuzz-" + target.name + "-seed" + std::to_string(o.seed) + "-input" +
                       std::to_string(k) + ".bin");
      std::ofstream(path, std::ios::binary) << input;
      std::printf("fuzz_%s: input #%lld written to %s\n", target.name.c_str(), k, path.c_str());
    }
    const std::int64_t ns = RunOne(input, k);
    if (ns > slowest_ns) {
      slowest_ns = ns;
      slowest_index = k;
    }
    if (ns > timeout_ns) {  // the watchdog missed it (it polls): still a finding
      SaveCurrentInput("the input ran longer than the time limit (CPU time)");
      return 3;
    }
    if (TakeAccepted()) {
      ++accepted;
      const std::uint64_t h = Fnv1a(kFnvBasis, input.data(), input.size());
      if (in_pool.insert(h).second) {
        if (pool.size() < kMaxPool) {
          pool.push_back(std::move(input));
        } else {  // replace a kept input, never a seed
          if (target.seeds.size() < kMaxPool)
            pool[target.seeds.size() + rng.Below(kMaxPool - target.seeds.size())] =
                std::move(input);
        }
      }
    }
  }
  const double seconds = static_cast<double>(NowNs() - t0) * 1e-9;
  std::printf(
      "fuzz_%s: %lld inputs in %.2f s (%.0f/s), seed %llu, %lld accepted, pool %zu, slowest "
      "input #%lld %.2f ms CPU, no finding; inputs hash %016llx\n",
      target.name.c_str(), o.runs, seconds,
      seconds > 0 ? static_cast<double>(o.runs) / seconds : 0.0,
      static_cast<unsigned long long>(o.seed), accepted, pool.size(), slowest_index,
      static_cast<double>(slowest_ns) * 1e-6, static_cast<unsigned long long>(inputs_hash));
  return 0;
}

}  // namespace
}  // namespace regrasp::fuzz

int main(int argc, char** argv) { return regrasp::fuzz::Main(argc, argv); }
