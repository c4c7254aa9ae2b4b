// The batch's worker processes (batch_runner.cc's RunBatch, private to app): starting one worker
// per scene (batch_worker.h: its arguments, result record and exit statuses) in its own process
// group, killed by the kernel when the batch dies (PR_SET_PDEATHSIG: a SIGKILLed batch leaves no
// worker writing into a folder a resumed batch plans again), reading its pipes, signalling it,
// and turning its end (exit status, result record, plan files) into a summary row.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>

#include "regrasp/app/batch.h"

namespace regrasp::app::worker {

using Clock = std::chrono::steady_clock;

/// Output kept per stream; a result record is a few hundred bytes.
inline constexpr std::size_t kMaxCapturedBytes = 1 << 20;

/// One running (or ended) worker process and what it has written so far.
struct Worker {
  const BatchScene* scene = nullptr;
  bool replaces_folder = false;
  pid_t pid = -1;
  int out_fd = -1;
  int err_fd = -1;
  std::string out, err;
  Clock::time_point started;
  std::optional<Clock::time_point> deadline;  // --timeout
  std::optional<Clock::time_point> kill_at;   // SIGTERM was sent; SIGKILL at this time
  bool timed_out = false;
  bool stopped = false;  // ended by the batch's stop
  bool exited = false;
  int wait_status = 0;
  std::filesystem::path partial;  // the scene's folder while it is planned
};

/// Found, exhausted or budget: a plan file was written.
bool IsPlanned(BatchStatus s);
/// The method a scene is planned with: --method, else the scene file's own; "" when neither is
/// known (a file that does not load, without --method).
std::string MethodOf(const BatchScene& s, const BatchOptions& options);
/// The first non-empty line of `text`, on one line.
std::string FirstLine(const std::string& text);
/// "signal N (name)".
std::string SignalName(int sig);
/// Closes fd if open and sets it to -1.
void CloseFd(int& fd);
/// Reads what is available; closes the descriptor at end of file or on error.
void ReadAvailable(int& fd, std::string& into);
/// Starts `WORKER batch-worker SCENE PARTIAL [--method M] [planner options]` (BatchWorkerArguments)
/// in a new process group, with SIGKILL as its parent-death signal. Returns the error text on
/// failure.
std::string Spawn(Worker& w, const std::string& worker,
                  std::optional<planner::PlannerMethod> method,
                  const std::vector<formats::PlannerFlag>& planner_flags);
/// Sends sig to the worker's process group.
void SignalGroup(const Worker& w, int sig);
/// The summary row of an ended worker.
BatchRow WorkerRow(const Worker& w, const BatchOptions& options);

}  // namespace regrasp::app::worker
