// The batch's worker processes (worker_process.h).
#include "worker_process.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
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
#include "regrasp/app/batch_worker.h"
#include "regrasp/base/check.h"
#include "regrasp/base/files.h"
#include "regrasp/base/number_text.h"
#include "regrasp/base/text.h"

extern char** environ;

namespace regrasp::app::worker {

namespace fs = std::filesystem;

bool IsPlanned(BatchStatus s) {
  return s == BatchStatus::kFound || s == BatchStatus::kExhausted || s == BatchStatus::kBudget;
}

// The method a scene is planned with: --method, else the scene file's own; "" when neither is
// known (a file that does not load, without --method).
std::string MethodOf(const BatchScene& s, const BatchOptions& options) {
  const std::optional<planner::PlannerMethod> m = options.method ? options.method : s.method;
  return m ? std::string(planner::ToString(*m)) : std::string();
}

std::string FirstLine(const std::string& text) {
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string line = base::OneLine(text.substr(start, end - start));
    if (!line.empty()) return line;
    start = end + 1;
  }
  return "";
}

std::string SignalName(int sig) {
  const char* name = ::strsignal(sig);
  return "signal " + std::to_string(sig) + (name ? std::string(" (") + name + ")" : "");
}

void CloseFd(int& fd) {
  if (fd >= 0) ::close(fd);
  fd = -1;
}

// Reads what is available; closes the descriptor at end of file or on error.
void ReadAvailable(int& fd, std::string& into) {
  char buf[8192];
  while (fd >= 0) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n > 0) {
      if (into.size() < kMaxCapturedBytes) into.append(buf, static_cast<std::size_t>(n));
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return;
    CloseFd(fd);
  }
}

namespace {

// The program posix_spawnp would run for `worker`: itself when it names a path, else the first
// executable of that name in PATH (CheckWorker has found one); resolved before fork, since the
// child may only call async-signal-safe functions.
std::string ResolveWorker(const std::string& worker) {
  if (worker.find('/') != std::string::npos) return worker;
  const char* path = std::getenv("PATH");
  std::string_view dirs = path ? path : "";
  while (true) {
    const std::size_t colon = dirs.find(':');
    const std::string_view dir = dirs.substr(0, colon);
    const std::string candidate =
        (dir.empty() ? std::string(".") : std::string(dir)) + "/" + worker;
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
    if (colon == std::string_view::npos) break;
    dirs.remove_prefix(colon + 1);
  }
  return worker;
}

// In the child after fork: reports errno on `report` and exits 127.
[[noreturn]] void ChildFailed(int report) {
  const int error = errno;
  const ssize_t ignored = ::write(report, &error, sizeof error);
  (void)ignored;
  ::_exit(127);
}

// In the child between fork and exec: only async-signal-safe calls. Reports the errno of a
// failure on `report` and exits 127.
[[noreturn]] void StartChild(pid_t parent, int out_fd, int err_fd, int report, const char* program,
                             char* const* argv) {
  auto fail = [report]() { ChildFailed(report); };
  // Its own process group: a terminal's Ctrl-C reaches only the batch, and a timeout's signal
  // reaches whatever the worker started.
  if (::setpgid(0, 0) != 0) fail();
  // Dies with the batch: a SIGKILLed batch cannot stop its workers itself, and a worker left
  // running would write into the folder a resumed batch plans the same scene into. The parent
  // may have died before prctl: then this process has been reparented already. (The signal
  // follows the thread that forked, the batch runner's caller, which waits for every worker.)
  if (::prctl(PR_SET_PDEATHSIG, SIGKILL) != 0) fail();
  if (::getppid() != parent) ::_exit(127);
  for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGPIPE, SIGCHLD}) ::signal(sig, SIG_DFL);
  sigset_t none;
  sigemptyset(&none);
  if (::sigprocmask(SIG_SETMASK, &none, nullptr) != 0) fail();
  const int null_fd = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
  if (null_fd < 0 || ::dup2(null_fd, 0) < 0 || ::dup2(out_fd, 1) < 0 || ::dup2(err_fd, 2) < 0)
    fail();
  ::execve(program, argv, environ);
  ChildFailed(report);
}

}  // namespace

std::string Spawn(Worker& w, const std::string& worker,
                  std::optional<planner::PlannerMethod> method,
                  const std::vector<formats::PlannerFlag>& planner_flags) {
  int out_pipe[2], err_pipe[2], report_pipe[2];
  if (::pipe2(out_pipe, O_CLOEXEC) != 0)
    return std::string("cannot create a pipe: ") + std::strerror(errno);
  if (::pipe2(err_pipe, O_CLOEXEC) != 0) {
    const int error = errno;
    ::close(out_pipe[0]);
    ::close(out_pipe[1]);
    return std::string("cannot create a pipe: ") + std::strerror(error);
  }
  if (::pipe2(report_pipe, O_CLOEXEC) != 0) {
    const int error = errno;
    for (int fd : {out_pipe[0], out_pipe[1], err_pipe[0], err_pipe[1]}) ::close(fd);
    return std::string("cannot create a pipe: ") + std::strerror(error);
  }

  // Everything the child needs, made before fork.
  const std::string program = ResolveWorker(worker);
  std::vector<std::string> args = {worker};
  for (std::string& a : BatchWorkerArguments({w.scene->file, w.partial, method, planner_flags}))
    args.push_back(std::move(a));
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t parent = ::getpid();

  const pid_t pid = ::fork();
  if (pid == 0)
    StartChild(parent, out_pipe[1], err_pipe[1], report_pipe[1], program.c_str(), argv.data());
  const int fork_error = errno;
  ::close(out_pipe[1]);
  ::close(err_pipe[1]);
  ::close(report_pipe[1]);
  if (pid < 0) {
    ::close(out_pipe[0]);
    ::close(err_pipe[0]);
    ::close(report_pipe[0]);
    w.pid = -1;
    return "cannot start the worker " + worker + ": " + std::strerror(fork_error);
  }
  // Also here, so that the group exists once Spawn returns whichever process runs first.
  ::setpgid(pid, pid);
  // The report pipe closes on exec; an errno on it means the child failed before.
  int child_error = 0;
  ssize_t n;
  do {
    n = ::read(report_pipe[0], &child_error, sizeof child_error);
  } while (n < 0 && errno == EINTR);
  ::close(report_pipe[0]);
  if (n == static_cast<ssize_t>(sizeof child_error)) {
    ::waitpid(pid, nullptr, 0);
    ::close(out_pipe[0]);
    ::close(err_pipe[0]);
    w.pid = -1;
    return "cannot start the worker " + worker + ": " + std::strerror(child_error);
  }
  w.pid = pid;
  w.out_fd = out_pipe[0];
  w.err_fd = err_pipe[0];
  for (int fd : {w.out_fd, w.err_fd}) ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK);
  w.started = Clock::now();
  return "";
}

void SignalGroup(const Worker& w, int sig) {
  if (w.pid > 0) ::kill(-w.pid, sig);
}

namespace {

// The row's own columns, before the worker's outcome; wall_time_s the worker's run time.
BatchRow RowOf(const Worker& w, const BatchOptions& options) {
  const BatchScene& s = *w.scene;
  BatchRow row;
  row.index = s.index;
  row.scene = s.name;
  row.file = s.file.string();
  row.scene_sha256 = s.sha256;
  row.method = MethodOf(s, options);
  row.engine_version = options.engine_version;
  row.wall_time_s = std::chrono::duration<double>(Clock::now() - w.started).count();
  return row;
}

BatchRow Crashed(BatchRow row, const std::string& why) {
  row.status = BatchStatus::kCrashed;
  row.message = base::OneLine(why);
  return row;
}

// The row of a worker that exited `code` (0, 1 or 3) from its result record; `crashed` when the
// record is not one or disagrees with the exit status, the scene, the method or PARTIAL.
BatchRow RecordRow(const Worker& w, int code, BatchRow row, const std::string& stderr_note) {
  const std::string exit_text = "worker exit status " + std::to_string(code);
  BatchWorkerResult result;
  try {
    result = ParseBatchWorkerResult(w.out);
  } catch (const base::InputError& e) {
    return Crashed(
        row, exit_text + " but its stdout is not a result record (" + e.what() + ")" + stderr_note);
  }
  const std::string status(ToString(result.status));
  if (BatchWorkerExitStatus(result.status) != code)
    return Crashed(row, exit_text + " with result status '" + status + "'");
  if (result.status == BatchStatus::kInvalid) {
    row.status = BatchStatus::kInvalid;
    row.message = result.message.empty() ? "worker exit 1 (invalid input) without a message"
                                         : base::OneLine(result.message);
    row.wall_time_s.reset();
    return row;
  }
  if (result.scene != row.scene)
    return Crashed(row, exit_text + " but its result is for scene '" + result.scene + "'");
  if (!result.nodes_start_tree || !result.nodes_goal_tree || !result.steps || !result.wall_time_s ||
      (result.status == BatchStatus::kFound && !result.cf_transitions))
    return Crashed(row, exit_text + " but its result lacks the plan's counts");
  // The method that ran must be the one asked for: a row never claims another method's plan.
  if (result.method != row.method) {
    return Crashed(row, exit_text + " but its result says method '" + result.method +
                            "', expected '" + row.method + "'");
  }
  std::error_code ec;
  if (!fs::is_regular_file(w.partial / "plan.json", ec))
    return Crashed(row, exit_text + " but it wrote no " + (w.partial / "plan.json").string());
  row.status = result.status;
  static_cast<BatchOutcome&>(row) = result;
  row.message = base::OneLine(row.message);
  if (row.status != BatchStatus::kFound) row.cf_transitions.reset();
  return row;
}

}  // namespace

// The row of a worker that has ended (stdout/stderr read to their end).
BatchRow WorkerRow(const Worker& w, const BatchOptions& options) {
  BatchRow row = RowOf(w, options);
  if (w.timed_out) {
    row.status = BatchStatus::kTimeout;
    row.message = "stopped after --timeout " + base::ShortestDouble(*options.timeout_s) + " s";
    return row;
  }
  const std::string stderr_line = FirstLine(w.err);
  const std::string stderr_note = stderr_line.empty() ? "" : ": " + stderr_line;
  if (WIFSIGNALED(w.wait_status)) {
    return Crashed(row, "worker killed by " + SignalName(WTERMSIG(w.wait_status)) + stderr_note);
  }
  if (!WIFEXITED(w.wait_status)) return Crashed(row, "worker ended in an unknown way");
  const int code = WEXITSTATUS(w.wait_status);
  if (code != kWorkerExitFound && code != kWorkerExitNotFound && code != kWorkerExitInvalid)
    return Crashed(row, "worker exit status " + std::to_string(code) + stderr_note);
  return RecordRow(w, code, std::move(row), stderr_note);
}

}  // namespace regrasp::app::worker
