// The batch's worker processes (batch_worker.h).
#include "batch_worker.h"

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

std::string WithoutErrorPrefix(std::string line) {
  constexpr std::string_view kPrefix = "regrasp: error: ";
  if (line.starts_with(kPrefix)) line.erase(0, kPrefix.size());
  return line;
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

// Starts `WORKER plan SCENE --out PARTIAL --json [--method M]`. Returns the error text on failure.
std::string Spawn(Worker& w, const std::string& worker,
                  std::optional<planner::PlannerMethod> method) {
  int out_pipe[2], err_pipe[2];
  if (::pipe2(out_pipe, O_CLOEXEC) != 0)
    return std::string("cannot create a pipe: ") + std::strerror(errno);
  if (::pipe2(err_pipe, O_CLOEXEC) != 0) {
    const int error = errno;
    ::close(out_pipe[0]);
    ::close(out_pipe[1]);
    return std::string("cannot create a pipe: ") + std::strerror(error);
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, out_pipe[1], 1);
  posix_spawn_file_actions_adddup2(&actions, err_pipe[1], 2);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  posix_spawnattr_setflags(&attr,
                           POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  posix_spawnattr_setpgroup(&attr, 0);
  sigset_t none, defaults;
  sigemptyset(&none);
  posix_spawnattr_setsigmask(&attr, &none);
  sigemptyset(&defaults);
  for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGPIPE, SIGCHLD}) sigaddset(&defaults, sig);
  posix_spawnattr_setsigdefault(&attr, &defaults);

  const std::string file = w.scene->file.string();
  const std::string partial = w.partial.string();
  std::vector<std::string> args = {worker, "plan", file, "--out", partial, "--json"};
  if (method) {
    args.push_back("--method");
    args.emplace_back(planner::ToString(*method));
  }
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const int rc = ::posix_spawnp(&w.pid, worker.c_str(), &actions, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  ::close(out_pipe[1]);
  ::close(err_pipe[1]);
  if (rc != 0) {
    ::close(out_pipe[0]);
    ::close(err_pipe[0]);
    w.pid = -1;
    return "cannot start the worker " + worker + ": " + std::strerror(rc);
  }
  w.out_fd = out_pipe[0];
  w.err_fd = err_pipe[0];
  for (int fd : {w.out_fd, w.err_fd}) ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK);
  w.started = Clock::now();
  return "";
}

void SignalGroup(const Worker& w, int sig) {
  if (w.pid > 0) ::kill(-w.pid, sig);
}

// The row of a worker that has ended (stdout/stderr read to their end).
BatchRow WorkerRow(const Worker& w, const BatchOptions& options) {
  const BatchScene& s = *w.scene;
  BatchRow row;
  row.index = s.index;
  row.scene = s.name;
  row.file = s.file.string();
  row.scene_sha256 = s.sha256;
  row.method = MethodOf(s, options);
  row.engine_version = options.engine_version;
  row.wall_time_s = std::chrono::duration<double>(Clock::now() - w.started).count();
  const std::string stderr_line = WithoutErrorPrefix(FirstLine(w.err));
  const std::string stderr_note = stderr_line.empty() ? "" : ": " + stderr_line;
  auto crashed = [&](const std::string& why) {
    row.status = BatchStatus::kCrashed;
    row.message = base::OneLine(why);
    return row;
  };
  if (w.timed_out) {
    row.status = BatchStatus::kTimeout;
    row.message = "stopped after --timeout " + base::ShortestDouble(*options.timeout_s) + " s";
    return row;
  }
  if (WIFSIGNALED(w.wait_status)) {
    return crashed("worker killed by " + SignalName(WTERMSIG(w.wait_status)) + stderr_note);
  }
  if (!WIFEXITED(w.wait_status)) return crashed("worker ended in an unknown way");
  const int code = WEXITSTATUS(w.wait_status);
  if (code == 1) {
    row.status = BatchStatus::kInvalid;
    row.message =
        stderr_line.empty() ? "worker exit 1 (invalid input) without a message" : stderr_line;
    row.wall_time_s.reset();
    return row;
  }
  if (code != 0 && code != 3)
    return crashed("worker exit status " + std::to_string(code) + stderr_note);

  // Exit 0 or 3: the regrasp.plan-summary/1 object on stdout gives the row.
  const nlohmann::json j = nlohmann::json::parse(w.out, nullptr, /*allow_exceptions=*/false);
  const std::string exit_text = "worker exit status " + std::to_string(code);
  if (j.is_discarded() || !j.is_object() || j.value("format", "") != "regrasp.plan-summary/1") {
    return crashed(exit_text + " but no regrasp.plan-summary/1 JSON on its stdout" + stderr_note);
  }
  const std::string scene = j.value("scene", "");
  if (scene != s.name) return crashed(exit_text + " but its summary is for scene '" + scene + "'");
  const auto status = ParseBatchStatus(j.value("status", ""));
  if (!status || !IsPlanned(*status) || (code == 0) != (*status == BatchStatus::kFound)) {
    return crashed(exit_text + " with summary status '" + j.value("status", "") + "'");
  }
  const nlohmann::json stats = j.value("stats", nlohmann::json::object());
  auto count = [&](const char* key) -> std::optional<long long> {
    if (!stats.contains(key) || !stats[key].is_number_integer() ||
        stats[key].get<long long>() < 0) {
      return std::nullopt;
    }
    return stats[key].get<long long>();
  };
  const auto nodes_start = count("nodes_start_tree"), nodes_goal = count("nodes_goal_tree");
  const auto transitions = count("cf_transitions"), steps = count("steps");
  if (!nodes_start || !nodes_goal || !transitions || !steps || !stats.contains("wall_time_s") ||
      !stats["wall_time_s"].is_number()) {
    return crashed(exit_text + " but its summary lacks stats");
  }
  // The method that ran must be the one asked for: a row never claims another method's plan.
  const std::string method = stats.contains("method") && stats["method"].is_string()
                                 ? stats["method"].get<std::string>()
                                 : std::string();
  if (method != row.method) {
    return crashed(exit_text + " but its summary says method '" + method + "', expected '" +
                   row.method + "'");
  }
  std::error_code ec;
  if (!fs::is_regular_file(w.partial / "plan.json", ec)) {
    return crashed(exit_text + " but it wrote no " + (w.partial / "plan.json").string());
  }
  row.status = *status;
  row.message = base::OneLine(j.value("message", ""));
  if (row.status == BatchStatus::kFound) row.cf_transitions = static_cast<int>(*transitions);
  row.nodes_start_tree = static_cast<int>(*nodes_start);
  row.nodes_goal_tree = static_cast<int>(*nodes_goal);
  row.steps = *steps;
  row.wall_time_s = stats["wall_time_s"].get<double>();
  return row;
}

}  // namespace regrasp::app::worker
