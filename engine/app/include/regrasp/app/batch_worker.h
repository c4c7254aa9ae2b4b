// A batch's worker: the process RunBatch (batch.h) starts for each scene, and the protocol
// between the two (docs/formats.md, "The worker protocol"). Both sides use only what is here.
//
// Arguments. The runner starts `WORKER batch-worker SCENE PARTIAL [--method M]`
// (BatchWorkerArguments; WORKER is the regrasp executable, `regrasp batch-worker` a hidden
// command) with stdin from /dev/null, as the leader of its own process group.
//
// The worker (RunBatchWorker) plans SCENE into the directory PARTIAL exactly as
// `regrasp plan SCENE --out PARTIAL [--method M]` does (PlanIntoDirectory, plan_directory.h:
// plan.json, trajectory.csv, plan.lcmlog), prints one result record on stdout and exits with
// the status the record's status calls for (BatchWorkerExitStatus):
//
//   0   found: PARTIAL holds the plan's three files
//   3   exhausted or budget: the same
//   1   invalid: SCENE does not load or cannot be planned as given (InputError), or PARTIAL
//       cannot be written; the record's message says why
//
// Anything else is the runner's `crashed`: another exit status (2 is an internal error, its
// message on stderr), a signal, stdout that is not one result record, a record for another
// scene or method, a record whose status disagrees with the exit status, a planned record
// without PARTIAL/plan.json.
//
// The result record, one line of JSON ending in a newline (BatchWorkerResultJson):
//
//   {"format": "regrasp.batch-worker-result/1", "scene", "status", "method", "message",
//    "cf_transitions", "nodes_start_tree", "nodes_goal_tree", "steps", "wall_time_s"}
//
// `scene` is the scene file's name and `method` the planner method that planned it (both "" in
// an invalid record); `status` found, exhausted, budget or invalid; the rest is the
// outcome a summary row records (BatchOutcome): the planner's message, its counts for planned
// scenes (cf_transitions only when found), wall_time_s the planner's own time; null where there
// is none.
#pragma once

#include <filesystem>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "regrasp/app/batch.h"
#include "regrasp/formats/scene_file.h"
#include "regrasp/planner/scene.h"

namespace regrasp::app {

/// The hidden command a worker is started with: `WORKER batch-worker ...`.
inline constexpr std::string_view kBatchWorkerCommand = "batch-worker";

/// Exit statuses of a worker (the header comment says when).
inline constexpr int kWorkerExitFound = 0;
inline constexpr int kWorkerExitInvalid = 1;
inline constexpr int kWorkerExitNotFound = 3;

/// What one worker is asked to do.
struct BatchWorkerRequest {
  /// SCENE: the scene file, as the batch discovered it.
  std::filesystem::path scene_file;
  /// PARTIAL: the directory the plan files go into (created when missing).
  std::filesystem::path out_dir;
  /// `--method M`: plan with this method instead of the scene file's planner.method.
  std::optional<planner::PlannerMethod> method;
  /// `--spokes N`, `--time-limit none` ...: planner options in place of the scene file's keys
  /// (plan_directory.h OverridePlanner), in the order of formats::kPlannerFlagNames.
  std::vector<formats::PlannerFlag> planner_flags{};

  friend bool operator==(const BatchWorkerRequest&, const BatchWorkerRequest&) = default;
};

/// The worker's arguments after the program name: {"batch-worker", SCENE, PARTIAL}, then
/// {"--method", M} when a method is given, then each planner option and its value.
std::vector<std::string> BatchWorkerArguments(const BatchWorkerRequest& request);

/// The inverse of BatchWorkerArguments for the arguments after "batch-worker": SCENE PARTIAL
/// [--method thesis|contact] [--spokes N] ... (the planner options in their order). Throws
/// InputError "batch-worker: ..." naming what is wrong.
BatchWorkerRequest ParseBatchWorkerArguments(const std::vector<std::string>& args);

/// The result record: the scene, its status and outcome, the method that planned it.
struct BatchWorkerResult : BatchOutcome {
  /// The scene file's name; "" in an invalid record.
  std::string scene;
  /// found, exhausted, budget or invalid.
  BatchStatus status = BatchStatus::kInvalid;
  /// "thesis" or "contact"; "" in an invalid record.
  std::string method;

  friend bool operator==(const BatchWorkerResult&, const BatchWorkerResult&) = default;
};

/// The record's text: one line of JSON (layout above), ending in a newline.
std::string BatchWorkerResultJson(const BatchWorkerResult& result);

/// The inverse of BatchWorkerResultJson. Throws InputError "worker result: <key>: <what is
/// wrong>" for text that is not one record: not JSON, another format, a missing or mistyped
/// key, a status other than the four a worker reports.
BatchWorkerResult ParseBatchWorkerResult(std::string_view text);

/// The exit status of a worker whose record has `status`: 0 found, 3 exhausted or budget,
/// 1 invalid. InternalError for crashed and timeout, which no worker reports.
int BatchWorkerExitStatus(BatchStatus status);

/// The worker: plans request.scene_file into request.out_dir (PlanIntoDirectory), writes the
/// result record to `result` and returns the exit status. Bad input (InputError: the scene file,
/// an unwritable directory) is an `invalid` record with the error's first line as message,
/// never an exception; an InternalError (a bug) propagates.
int RunBatchWorker(const BatchWorkerRequest& request, std::ostream& result);

}  // namespace regrasp::app
