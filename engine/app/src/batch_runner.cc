// RunBatch (batch.h): plans each scene in a child process so that a scene that crashes, hangs
// or exhausts memory costs one row, not the batch. One thread: a poll() loop over the workers'
// stdout/stderr pipes, waitpid(WNOHANG) for their ends, and deadlines for --timeout and the kill
// grace. Each worker is the leader of its own process group, so a terminal's Ctrl-C reaches only
// the batch (which then stops the workers itself) and a timeout kills everything a wrapper
// script started, not just the script.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "batch_internal.h"
#include "regrasp/app/batch.h"
#include "regrasp/base/check.h"
#include "regrasp/base/files.h"
#include "regrasp/base/text.h"
#include "worker_process.h"

namespace regrasp::app {
namespace {

namespace fs = std::filesystem;
// The worker processes (worker_process.h).
using worker::Clock;
using worker::CloseFd;
using worker::IsPlanned;
using worker::MethodOf;
using worker::ReadAvailable;
using worker::SignalGroup;
using worker::Spawn;
using worker::Worker;
using worker::WorkerRow;

constexpr auto kPollPeriod = std::chrono::milliseconds(100);
constexpr auto kReapRetry = std::chrono::milliseconds(5);
constexpr auto kSummaryPeriod = std::chrono::seconds(1);

// The worker as a path Spawn will run (a path, or a name found in PATH), checked before anything
// starts so that a wrong REGRASP_BATCH_WORKER is one error, not a batch of `crashed` rows.
void CheckWorker(const std::string& worker) {
  auto executable = [](const fs::path& p) {
    std::error_code ec;
    return fs::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0;
  };
  if (worker.empty()) throw base::InputError("batch worker: no program given");
  if (worker.find('/') != std::string::npos) {
    if (!executable(worker))
      throw base::InputError("batch worker " + worker + ": not an executable file");
    return;
  }
  const char* path = std::getenv("PATH");
  std::string_view dirs = path ? path : "";
  while (true) {
    const std::size_t colon = dirs.find(':');
    const std::string_view dir = dirs.substr(0, colon);
    if (executable(fs::path(dir.empty() ? "." : std::string(dir)) / worker)) return;
    if (colon == std::string_view::npos) break;
    dirs.remove_prefix(colon + 1);
  }
  throw base::InputError("batch worker " + worker + ": not found in PATH");
}

// A scene folder the batch may replace: it records a row (DecideResume's test of ownership).
bool IsBatchFolder(const fs::path& dir) {
  std::error_code ec;
  return fs::is_directory(fs::symlink_status(dir, ec)) &&
         fs::is_regular_file(fs::symlink_status(dir / internal::kRowFileName, ec));
}

void RemoveTree(const fs::path& p) {
  std::error_code ec;
  fs::remove_all(p, ec);
}

class Runner {
 public:
  Runner(const BatchOptions& options, const std::atomic<bool>& stop,
         const std::function<void(const BatchEvent&)>& on_event)
      : options_(options), stop_(stop), on_event_(on_event) {
    counts_.assign(kBatchStatusCount, 0);
  }
  ~Runner() { KillAll(); }

  BatchResult Run(const std::vector<BatchScene>& scenes) {
    Prepare(scenes);
    WriteSummary(/*must=*/true);
    Emit(BatchEvent::Kind::kStarted, "", "", nullptr);
    for (const auto& [index, row] : rows_) {
      if (row.status == BatchStatus::kInvalid)
        Emit(BatchEvent::Kind::kInvalid, row.scene, row.message, &row);
    }
    Loop();
    WriteSummary(/*must=*/true);
    result_.interrupted = stopping_;
    result_.rows.clear();
    for (auto& [index, row] : rows_) result_.rows.push_back(row);
    return std::move(result_);
  }

 private:
  void Prepare(const std::vector<BatchScene>& scenes) {
    // The command line checks its --jobs and --timeout; other values are a caller's bug.
    REGRASP_DEMAND_MSG(options_.jobs >= 1,
                       "BatchOptions::jobs must be >= 1, got " + std::to_string(options_.jobs));
    REGRASP_DEMAND_MSG(!options_.timeout_s || *options_.timeout_s > 0,
                       "BatchOptions::timeout_s must be > 0 seconds");
    CheckWorker(options_.worker);
    const fs::path& dir = options_.out_dir;
    if (const std::string problem = base::MakeOutputDirectory(dir); !problem.empty())
      throw base::InputError("--out " + dir.string() + ": " + problem);
    base::RemoveStaleTemporaries(dir);  // a killed batch's summary temporaries
    result_.summary_path = dir / SummaryFileName(options_.shard);

    std::vector<std::string> foreign;
    std::vector<std::string> other_method;
    for (const BatchScene& s : scenes) {
      if (!InShard(s.index, options_.shard)) continue;
      ++total_;
      if (!s.problem.empty()) {
        BatchRow row;
        row.index = s.index;
        row.scene = s.name;
        row.file = s.file.string();
        row.scene_sha256 = s.sha256;
        row.status = BatchStatus::kInvalid;
        row.message = s.problem;
        row.method = MethodOf(s, options_);
        row.engine_version = options_.engine_version;
        Record(std::move(row));
        ++result_.invalid;
        continue;
      }
      // A scene without a problem loaded, so its own method is known.
      REGRASP_DEMAND(options_.method || s.method);
      ResumeDecision d = DecideResume(dir / s.name, s.name, s.sha256,
                                      options_.method ? *options_.method : *s.method,
                                      options_.force, options_.overrides);
      switch (d.action) {
        case ResumeAction::kForeign:
          foreign.push_back((dir / s.name).string());
          break;
        case ResumeAction::kOtherMethod:
          other_method.push_back((dir / s.name).string() + ": " + d.reason);
          break;
        case ResumeAction::kSkip: {
          BatchRow row = std::move(*d.recorded);
          row.index = s.index;
          row.file = s.file.string();
          if (row.engine_version != options_.engine_version) ++result_.skipped_other_engine;
          Record(std::move(row));
          ++result_.skipped;
          break;
        }
        case ResumeAction::kPlan:
        case ResumeAction::kReplan:
          queue_.push_back({&s, d.action == ResumeAction::kReplan, d.reason});
          break;
      }
    }
    if (!foreign.empty()) {
      throw base::InputError(
          foreign.front() + ": exists and was not written by regrasp batch (no " +
          std::string(internal::kRowFileName) + ")" +
          (foreign.size() > 1 ? " (and " + std::to_string(foreign.size() - 1) + " more)" : "") +
          "; move it away or choose another --out");
    }
    // One batch directory holds one method's plans per scene: replacing them silently would
    // lose the other method's results, keeping them would mix the methods in one summary.
    if (!other_method.empty()) {
      throw base::InputError(
          other_method.front() +
          (other_method.size() > 1 ? " (and " + std::to_string(other_method.size() - 1) + " more)"
                                   : "") +
          "; plan another method (or other planner settings) into another --out, or pass --force "
          "to plan every scene "
          "again with this one");
    }
  }

  struct Pending {
    const BatchScene* scene;
    bool replaces_folder;
    std::string reason;
  };

  void Record(BatchRow row) {
    ++counts_[static_cast<int>(row.status)];
    const int index = row.index;
    rows_[index] = std::move(row);
    summary_dirty_ = true;
  }

  void Emit(BatchEvent::Kind kind, const std::string& scene, const std::string& message,
            const BatchRow* row) {
    if (!on_event_) return;
    BatchEvent e;
    e.kind = kind;
    e.scene = scene;
    e.message = message;
    e.row = row;
    e.total = total_;
    e.done = static_cast<int>(rows_.size());
    e.running = static_cast<int>(running_.size());
    e.skipped = result_.skipped;
    e.invalid = result_.invalid;
    e.counts = counts_;
    on_event_(e);
  }

  // The summary of the rows so far, in index order. `must`: a failure is an error of the batch
  // (at its start and end); in between it is retried after the next scene.
  void WriteSummary(bool must) {
    std::vector<BatchRow> rows;
    rows.reserve(rows_.size());
    for (const auto& [index, row] : rows_) rows.push_back(row);
    try {
      WriteSummaryFile(result_.summary_path, rows);
      summary_dirty_ = false;
      last_summary_ = Clock::now();
    } catch (const base::InputError&) {
      if (must) throw;
    }
  }

  // The stop: no new workers; the running ones are ended as for a timeout.
  void CheckStop() {
    if (stopping_ || !stop_.load()) return;
    stopping_ = true;
    queue_.clear();
    for (auto& w : running_) {
      w->stopped = true;
      Terminate(*w);
    }
  }

  void StartNext() {
    CheckStop();
    while (!stopping_ && static_cast<int>(running_.size()) < options_.jobs && !queue_.empty()) {
      Pending p = queue_.front();
      queue_.pop_front();
      if (p.replaces_folder && p.reason != "--force") {
        Emit(BatchEvent::Kind::kReplan, p.scene->name, p.reason, nullptr);
      }
      auto w = std::make_unique<Worker>();
      w->scene = p.scene;
      w->replaces_folder = p.replaces_folder;
      w->partial = options_.out_dir / (p.scene->name + ".partial");
      RemoveTree(w->partial);  // left by a killed batch: this scene's own
      ++result_.planned;
      const std::string error = Spawn(*w, options_.worker, options_.method, options_.planner_flags);
      if (!error.empty()) {
        BatchRow row;
        row.index = p.scene->index;
        row.scene = p.scene->name;
        row.file = p.scene->file.string();
        row.scene_sha256 = p.scene->sha256;
        row.status = BatchStatus::kCrashed;
        row.message = error;
        row.method = MethodOf(*p.scene, options_);
        row.engine_version = options_.engine_version;
        Finish(*w, std::move(row));
        continue;
      }
      if (options_.timeout_s) {
        w->deadline = w->started + std::chrono::duration_cast<Clock::duration>(
                                       std::chrono::duration<double>(*options_.timeout_s));
      }
      running_.push_back(std::move(w));
    }
  }

  void Terminate(Worker& w) {
    if (w.kill_at) return;
    SignalGroup(w, SIGTERM);
    w.kill_at = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                   std::chrono::duration<double>(options_.kill_grace_s));
  }

  // Moves the partial folder into place (planned rows) or removes it, records the row.
  void Finish(Worker& w, BatchRow row) {
    const fs::path final_dir = options_.out_dir / w.scene->name;
    if (IsPlanned(row.status)) {
      try {
        base::WriteFileAtomically(w.partial / internal::kRowFileName, BatchRowJson(row));
        std::error_code ec;
        if (fs::exists(fs::symlink_status(final_dir, ec))) {
          if (!IsBatchFolder(final_dir)) {
            throw base::InputError(
                final_dir.string() +
                " appeared during the batch and was not written by it; left alone");
          }
          fs::remove_all(final_dir, ec);
          if (ec)
            throw base::InputError("cannot remove the old " + final_dir.string() + ": " +
                                   ec.message());
        }
        fs::rename(w.partial, final_dir, ec);
        if (ec) {
          throw base::InputError("cannot rename " + w.partial.string() + " to " +
                                 final_dir.string() + ": " + ec.message());
        }
      } catch (const base::InputError& e) {
        row.status = BatchStatus::kCrashed;
        row.message = base::OneLine(e.what());
        row.cf_transitions.reset();
        row.nodes_start_tree.reset();
        row.nodes_goal_tree.reset();
        row.steps.reset();
        RemoveTree(w.partial);
      }
    } else {
      RemoveTree(w.partial);
      // A stale folder of this scene (a changed scene, --force) must not outlive its new row.
      if (w.replaces_folder && IsBatchFolder(final_dir)) RemoveTree(final_dir);
    }
    Record(std::move(row));
    const BatchRow& recorded = rows_.at(w.scene->index);
    Emit(BatchEvent::Kind::kFinished, w.scene->name, "", &recorded);
    if (running_.empty() || Clock::now() - last_summary_ >= kSummaryPeriod)
      WriteSummary(/*must=*/false);
  }

  void Loop() {
    StartNext();
    while (!running_.empty()) {
      CheckStop();
      // Wait for output, an end, a deadline or the stop flag.
      std::vector<pollfd> fds;
      std::chrono::milliseconds wait = kPollPeriod;
      const Clock::time_point now = Clock::now();
      for (auto& w : running_) {
        for (int fd : {w->out_fd, w->err_fd}) {
          if (fd >= 0) fds.push_back({fd, POLLIN, 0});
        }
        if (w->out_fd < 0 && w->err_fd < 0) wait = std::min(wait, kReapRetry);
        for (const auto& t : {w->deadline, w->kill_at}) {
          if (t) {
            wait = std::min(wait, std::max(std::chrono::milliseconds(0),
                                           std::chrono::ceil<std::chrono::milliseconds>(*t - now)));
          }
        }
      }
      ::poll(fds.data(), fds.size(), static_cast<int>(wait.count()));
      // A stop that arrived with the workers' ends (a cluster's SIGTERM reaches every process of
      // the job at once) must be seen before those ends are taken for crashes.
      CheckStop();
      for (auto& w : running_) {
        ReadAvailable(w->out_fd, w->out);
        ReadAvailable(w->err_fd, w->err);
      }
      for (std::size_t k = 0; k < running_.size();) {
        Worker& w = *running_[k];
        if (!w.exited) {
          // Ask without reaping (WNOWAIT): while the ended leader is a zombie its pid, and so
          // its process group id, cannot be reused, so the SIGKILL below reaches only what it
          // left running (a wrapper's children), never an unrelated group.
          siginfo_t info{};
          if (::waitid(P_PID, static_cast<id_t>(w.pid), &info, WEXITED | WNOHANG | WNOWAIT) == 0 &&
              info.si_pid == w.pid) {
            SignalGroup(w, SIGKILL);
            int status = 0;
            ::waitpid(w.pid, &status, 0);
            w.exited = true;
            w.wait_status = status;
          }
        }
        if (w.exited) {
          // What the leader wrote is in the pipes; with its group gone they end.
          ReadAvailable(w.out_fd, w.out);
          ReadAvailable(w.err_fd, w.err);
          CloseFd(w.out_fd);
          CloseFd(w.err_fd);
          std::unique_ptr<Worker> done = std::move(running_[k]);
          running_.erase(running_.begin() + static_cast<std::ptrdiff_t>(k));
          BatchRow row = WorkerRow(*done, options_);
          // Workers ended by the stop leave no row: a rerun plans them. A worker that finished
          // on its own before the stop reached it keeps its row.
          if ((done->stopped || stopping_) && !IsPlanned(row.status) &&
              row.status != BatchStatus::kInvalid) {
            RemoveTree(done->partial);
          } else {
            Finish(*done, std::move(row));
          }
          continue;
        }
        const Clock::time_point t = Clock::now();
        if (w.deadline && t >= *w.deadline && !w.kill_at) {
          w.timed_out = true;
          Terminate(w);
        }
        if (w.kill_at && t >= *w.kill_at) {
          SignalGroup(w, SIGKILL);
        }
        ++k;
      }
      if (summary_dirty_ && Clock::now() - last_summary_ >= kSummaryPeriod)
        WriteSummary(/*must=*/false);
      StartNext();
    }
  }

  // On an exception: no worker may outlive the batch.
  void KillAll() {
    for (auto& w : running_) {
      SignalGroup(*w, SIGKILL);
      if (!w->exited) ::waitpid(w->pid, nullptr, 0);
      CloseFd(w->out_fd);
      CloseFd(w->err_fd);
      RemoveTree(w->partial);
    }
    running_.clear();
  }

  const BatchOptions& options_;
  const std::atomic<bool>& stop_;
  const std::function<void(const BatchEvent&)>& on_event_;
  BatchResult result_;
  std::map<int, BatchRow> rows_;
  std::vector<int> counts_;
  std::deque<Pending> queue_;
  std::vector<std::unique_ptr<Worker>> running_;
  int total_ = 0;
  bool stopping_ = false;
  bool summary_dirty_ = false;
  Clock::time_point last_summary_{};
};

}  // namespace

BatchResult RunBatch(const std::vector<BatchScene>& scenes, const BatchOptions& options,
                     const std::atomic<bool>& stop,
                     const std::function<void(const BatchEvent&)>& on_event) {
  Runner runner(options, stop, on_event);
  return runner.Run(scenes);
}

}  // namespace regrasp::app
