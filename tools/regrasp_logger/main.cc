// regrasp-logger: records what the engine broadcasts (lcmtypes/regrasp/*.lcm) and files every
// finished plan.
//
//   regrasp-logger --out DIR [--lcm-url URL] [--channel-suffix S] [--queue N]
//                  [--max-messages N] [--max-open-requests N] [--max-request-age S]
//                  [--ready-file PATH]
//
// It subscribes to the seven engine channels (bus::Channels, with the suffix: the six of the
// planner and `regrasp evolve`'s progress) and
//  - appends every message it receives to DIR/engine.lcmlog (a standard LCM event log, stamped
//    with the receive time; lcm-logplayer replays it), replacing an earlier log there;
//  - feeds the plan messages to an bus::PlanAssembler and, when a request reaches its final
//    status with a plan (found, exhausted, budget), writes DIR/<request id>/plan.json and
//    trajectory.csv (formats::WritePlanFiles). Error and cancelled requests are reported on stderr.
//    A request id that is not a plain file name ([A-Za-z0-9._-]+, not "." or "..", at most 255
//    characters, not the log's own name) is counted, reported and skipped.
// Its memory is bounded (open_requests.h): at most --max-open-requests requests are open
// (started, not finished; default 1024) and none silent for more than --max-request-age seconds
// (default 3600); beyond that the request heard from least recently is evicted, its messages so
// far dropped ("evicted request ID: <reason>" on stderr for the first 1000 and then every
// 1000th, all counted in the summary).
// Output never goes through a symbolic link (base/files.h), and the temporaries a killed logger
// left in DIR are removed at the start (in DIR/<request id>/ when that request is written).
// LCM drops messages silently when a subscription queue is full (and the kernel when a socket
// buffer is), so drops are counted from the protocol instead: the nodes a final status counts
// that never arrived, and a found plan's missing trajectory (RequestProgress::missing).
//
// SIGTERM or SIGINT, --max-messages, or the end of a `file://...?mode=r` log given as --lcm-url
// (bus::kBusEnded) ends it: it stops handling, closes the log, prints one summary line on stdout
// and exits 0. Bad flags and unusable targets: one line on stderr, exit 1.
// A failure inside the message handler ends it the same way after one line on stderr: exit 2
// when the log cannot be written (bus::BusError) or for a bug, 1 for bad input.
// The only LCM use is through bus::OpenLcmBus and bus::OpenLogFileBus.
#include <pthread.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "../common/stop_signals.h"
#include "open_requests.h"
#include "regrasp/base/check.h"
#include "regrasp/base/files.h"
#include "regrasp/base/version.h"
#include "regrasp/bus/bus.h"
#include "regrasp/bus/plan_messages.h"
#include "regrasp/bus/wire_check.h"
#include "regrasp/formats/plan_file.h"

namespace {

namespace fs = std::filesystem;

constexpr int kExitInputError = 1;
constexpr int kExitInternalError = 2;
constexpr const char* kLogName = "engine.lcmlog";

struct Options {
  std::string out_dir;
  std::string lcm_url;
  std::string channel_suffix;
  int queue = 100000;
  long long max_messages = 0;  // 0: no limit
  regrasp::logger::OpenRequestLimits limits;
  std::string ready_file;
};

// A request id, printable on one line: control and non-ASCII bytes as \xNN, cut after 80.
std::string Printable(const std::string& id) {
  std::string out;
  for (std::size_t i = 0; i < id.size() && i < 80; ++i) {
    const auto c = static_cast<unsigned char>(id[i]);
    if (c >= 0x20 && c < 0x7f && c != '\\') {
      out += static_cast<char>(c);
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    }
  }
  if (id.size() > 80) out += "...";
  return out;
}

// Why `id` cannot name a directory under DIR, or "" when it can.
std::string FileNameProblem(const std::string& id) {
  if (id.empty()) return "is empty";
  if (id.size() > 255) return "is longer than 255 characters";
  if (id == "." || id == "..") return "is not a plain file name";
  for (const char c : id) {
    const bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                    c == '.' || c == '_' || c == '-';
    if (!ok) return "is not a plain file name ([A-Za-z0-9._-]+)";
  }
  if (id == kLogName) return "is the log's own name";
  return "";
}

class Logger {
 public:
  Logger(const Options& options, std::unique_ptr<regrasp::bus::MessagePublisher> log)
      : out_dir_(options.out_dir),
        channels_{options.channel_suffix},
        assembler_(channels_),
        open_(options.limits),
        log_(std::move(log)) {
    for (const std::string& c : ChannelNames()) counts_.push_back({c, 0});
  }

  std::vector<std::string> ChannelNames() const {
    return {channels_.PlanRequest(), channels_.PlanNode(),   channels_.PlanTrajectory(),
            channels_.PlanStatus(),  channels_.PlanCancel(), channels_.Heartbeat(),
            channels_.EvoProgress()};
  }

  // Runs inside MessageBus::Handle, i.e. under LCM's C dispatch: nothing may propagate out.
  void OnMessage(const regrasp::bus::BusMessage& message) noexcept {
    if (fatal_exit_ != 0) return;
    try {
      ++total_;
      for (auto& [channel, n] : counts_)
        if (channel == message.channel) ++n;
      log_->Publish(message.channel, message.bytes, message.utime);
      if (message.channel == channels_.EvoProgress()) {  // recorded, not assembled
        if (!regrasp::bus::WellFormedEvoProgress(message.bytes)) ++undecodable_progress_;
        return;
      }
      assembler_.Add(message);
      if (const std::string& id = assembler_.last_request_id(); !id.empty())
        Evict(open_.Heard(id, Now()));
      for (const std::string& id : assembler_.TakeNewlyFinished()) FileRequest(id);
    } catch (const regrasp::base::InputError& e) {
      Fail(e.what(), kExitInputError);
    } catch (const regrasp::bus::BusError& e) {
      Fail(e.what(), kExitInternalError);
    } catch (const std::exception& e) {
      Fail(std::string("internal error (a bug in regrasp): ") + e.what(), kExitInternalError);
    } catch (...) {
      Fail("internal error (a bug in regrasp): unknown exception", kExitInternalError);
    }
  }

  // Evicts the requests silent for longer than --max-request-age. Between Handle() calls, on the
  // thread that handles messages.
  void ExpireRequests() noexcept {
    if (fatal_exit_ != 0) return;
    try {
      Evict(open_.Expire(Now()));
    } catch (const std::exception& e) {
      Fail(std::string("internal error (a bug in regrasp): ") + e.what(), kExitInternalError);
    }
  }

  long long total() const { return total_; }
  const std::string& fatal() const { return fatal_; }
  int fatal_exit() const { return fatal_exit_; }
  void CloseLog() { log_.reset(); }

  std::string Summary() const {
    std::string s = "regrasp-logger: " + std::to_string(total_) + " messages (";
    for (std::size_t i = 0; i < counts_.size(); ++i)
      s += (i ? ", " : "") + counts_[i].first + " " + std::to_string(counts_[i].second);
    s += "), " + std::to_string(written_) + " requests written, " + std::to_string(no_plan_) +
         " without a plan, " + std::to_string(rejected_) + " ids rejected, " +
         std::to_string(write_failures_) + " write failures, " +
         std::to_string(assembler_.RequestIds().size()) + " unfinished, " +
         std::to_string(assembler_.undecodable() + undecodable_progress_) + " undecodable, " +
         std::to_string(missed_) + " dropped (missed messages), " +
         std::to_string(open_.evicted()) + " evicted";
    return s;
  }

 private:
  void Fail(const char* what, int exit_code) noexcept {
    try {
      fatal_ = what;
    } catch (...) {
      fatal_.clear();  // cannot hold the text (out of memory): exit with a fixed line
      fatal_exit_ = -1;
      return;
    }
    fatal_exit_ = exit_code;
  }
  void Fail(const std::string& what, int exit_code) noexcept { Fail(what.c_str(), exit_code); }

  void FileRequest(const std::string& id) {
    const regrasp::bus::RequestProgress progress = *assembler_.Progress(id);
    missed_ += progress.missing();
    if (progress.missing() > 0)
      std::cerr << "regrasp-logger: request " << Printable(id) << ": " << progress.missing()
                << " messages never arrived (dropped)\n";
    const std::string problem = FileNameProblem(id);
    if (!problem.empty()) {
      ++rejected_;
      std::cerr << "regrasp-logger: request id '" << Printable(id) << "' " << problem
                << ": not written\n";
    } else if (const auto plan = assembler_.AssembledPlan(id)) {
      try {
        regrasp::formats::WritePlanFiles(*plan, out_dir_ / id);
        ++written_;
      } catch (const regrasp::base::InputError& e) {
        ++write_failures_;
        std::cerr << "regrasp-logger: request " << id << ": " << e.what() << "\n";
      }
    } else {
      ++no_plan_;
      const std::string state(regrasp::bus::ToString(*progress.state));
      std::cerr << "regrasp-logger: request " << id << " ended " << state
                << (progress.state == regrasp::bus::RequestState::kFound
                        ? " but its trajectory never arrived"
                        : ": " + Printable(progress.message))
                << "\n";
    }
    assembler_.Forget(id);  // its trajectory can be large; the files hold it now
    open_.Close(id);
  }

  static double Now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }

  // One line per eviction for the first kEvictionLines, then one per kEvictionLines more: a
  // flood of fresh ids must not turn into a flood on stderr.
  void Evict(const std::vector<regrasp::logger::Eviction>& evicted) {
    for (const regrasp::logger::Eviction& e : evicted) {
      ++evictions_;
      if (evictions_ <= kEvictionLines || evictions_ % kEvictionLines == 0) {
        std::cerr << "regrasp-logger: evicted request " << Printable(e.id) << ": " << e.reason
                  << "; its messages so far are dropped";
        if (evictions_ >= kEvictionLines) std::cerr << " (" << evictions_ << " evicted so far)";
        std::cerr << "\n";
      }
      assembler_.Forget(e.id);
    }
  }
  static constexpr long long kEvictionLines = 1000;
  long long evictions_ = 0;

  fs::path out_dir_;
  regrasp::bus::Channels channels_;
  regrasp::bus::PlanAssembler assembler_;
  regrasp::logger::OpenRequests open_;
  std::unique_ptr<regrasp::bus::MessagePublisher> log_;
  std::vector<std::pair<std::string, long long>> counts_;
  long long total_ = 0;
  long long undecodable_progress_ = 0;
  long long written_ = 0, no_plan_ = 0, rejected_ = 0, write_failures_ = 0, missed_ = 0;
  std::string fatal_;
  int fatal_exit_ = 0;  // the exit status fatal_ asks for; -1: failed without a message
};

// Creates `path` once the subscriptions exist (written then renamed, so a reader polling for
// it never sees it half-written).
void WriteReadyFile(const fs::path& path) {
  try {
    regrasp::base::WriteFileAtomically(path, std::to_string(::getpid()) + "\n");
  } catch (const regrasp::base::InputError& e) {
    throw regrasp::base::InputError(std::string("--ready-file: ") + e.what());
  }
}

// Blocks SIGTERM and SIGINT in this thread while alive, around opening and subscribing the bus,
// so that any thread LCM starts meanwhile inherits the block and the stop signals reach this
// thread, cutting its wait in Handle() short. (LCM 1.5.3's udpm receive thread blocks every
// signal itself; this keeps it so whatever the provider. Were a signal to land elsewhere, the
// loop would still see the flag within 100 ms.)
class BlockStopSignals {
 public:
  BlockStopSignals() {
    sigset_t stop;
    sigemptyset(&stop);
    sigaddset(&stop, SIGTERM);
    sigaddset(&stop, SIGINT);
    pthread_sigmask(SIG_BLOCK, &stop, &previous_);
  }
  ~BlockStopSignals() { pthread_sigmask(SIG_SETMASK, &previous_, nullptr); }
  BlockStopSignals(const BlockStopSignals&) = delete;
  BlockStopSignals& operator=(const BlockStopSignals&) = delete;

 private:
  sigset_t previous_;
};

int Run(const Options& options) {
  std::unique_ptr<regrasp::bus::MessageBus> bus;
  std::unique_ptr<Logger> logger;
  {
    const BlockStopSignals blocked;
    bus = regrasp::bus::OpenLcmBus(options.lcm_url);  // a bad URL fails before anything is created
    const fs::path out_dir(options.out_dir);
    if (const std::string problem = regrasp::base::MakeOutputDirectory(out_dir); !problem.empty())
      throw regrasp::base::InputError("--out " + options.out_dir + ": " + problem);
    regrasp::base::RemoveStaleTemporaries(out_dir);  // a killed logger's
    logger = std::make_unique<Logger>(options, regrasp::bus::OpenLogFileBus(out_dir / kLogName));
    for (const std::string& channel : logger->ChannelNames())
      bus->Subscribe(
          channel, [&l = *logger](const regrasp::bus::BusMessage& m) { l.OnMessage(m); },
          options.queue);
  }
  if (!options.ready_file.empty()) WriteReadyFile(options.ready_file);

  while (!regrasp::cli::StopRequested().load() && logger->fatal_exit() == 0 &&
         (options.max_messages == 0 || logger->total() < options.max_messages)) {
    if (bus->Handle(100) == regrasp::bus::kBusEnded) break;
    logger->ExpireRequests();
  }

  bus.reset();         // stop receiving
  logger->CloseLog();  // flushes and closes engine.lcmlog
  std::cout << logger->Summary() << std::endl;
  if (logger->fatal_exit() != 0) {
    std::cerr << "regrasp-logger: error: "
              << (logger->fatal_exit() < 0 ? "out of memory in the message handler"
                                           : logger->fatal())
              << "\n";
    return logger->fatal_exit() < 0 ? kExitInternalError : logger->fatal_exit();
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "regrasp-logger: records the regrasp engine's LCM messages to DIR/engine.lcmlog and writes "
      "DIR/<request id>/plan.json and trajectory.csv for every finished plan"};
  app.set_version_flag("--version",
                       "regrasp-logger " + std::string(regrasp::base::EngineVersion()));
  Options options;
  app.add_option("--out", options.out_dir,
                 "Output directory (created if missing; engine.lcmlog there is replaced)")
      ->required();
  app.add_option("--lcm-url", options.lcm_url,
                 "LCM URL to listen on (default: LCM_DEFAULT_URL, else LCM's default)");
  app.add_option("--channel-suffix", options.channel_suffix,
                 "Listen to the channels named with _SUFFIX");
  app.add_option("--queue", options.queue,
                 "Messages each subscription may hold before LCM drops the newest")
      ->check(CLI::Range(1, 1 << 30))
      ->capture_default_str();
  app.add_option("--max-messages", options.max_messages,
                 "Exit after this many messages (0: no limit)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--max-open-requests", options.limits.max_open,
                 "Requests kept open (started, not finished) at most; beyond, the one heard from "
                 "least recently is evicted")
      ->check(CLI::Range(std::size_t{1}, std::size_t{1} << 30))
      ->capture_default_str();
  app.add_option("--max-request-age", options.limits.max_age_s,
                 "Seconds an open request may go without a message before it is evicted")
      ->check(CLI::Range(1e-3, 1e9))
      ->capture_default_str();
  app.add_option("--ready-file", options.ready_file, "Create this file once subscribed");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "regrasp-logger: error: " << e.what() << " (see regrasp-logger --help)\n";
    return kExitInputError;
  }

  // Read by the loop between Handle() calls; no SA_RESTART, so the signal interrupts LCM's wait.
  regrasp::cli::InstallStopSignals({SIGTERM, SIGINT});

  try {
    return Run(options);
  } catch (const regrasp::base::InputError& e) {
    std::cerr << "regrasp-logger: error: " << e.what() << "\n";
    return kExitInputError;
  } catch (const std::exception& e) {
    std::cerr << "regrasp-logger: internal error (a bug in regrasp): " << e.what() << "\n";
    return kExitInternalError;
  }
}
