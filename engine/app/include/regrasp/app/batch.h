// `regrasp batch` and `regrasp batch-merge`: planning many scenes on one machine or a cluster
// (docs/batch.md).
//
// A batch turns a list of scene files into one row per scene in DIR/summary.csv and one folder
// DIR/<scene name>/ per planned scene (plan.json, trajectory.csv, plan.lcmlog and batch-row.json,
// the row as recorded when the scene was planned). The pieces, in the order a batch uses them:
//
//   FindSceneFiles   arguments -> scene files (directories searched for *.yaml, sorted, deduped)
//   LoadBatchScenes  files -> BatchScene (name, SHA-256, or why the scene is an `invalid` row)
//   InShard          the round-robin slice `--shard I/N` takes of that list
//   DecideResume     skip a scene whose folder already records a row for the same file bytes
//                    and planner method (refuse one recorded with another method)
//   RunBatch         plans the rest, each scene in a worker process (crash isolation;
//                    batch_worker.h)
//   SummaryCsv       the rows, written atomically after finished scenes
//   MergeSummaries   `batch-merge`: the shards' rows in the order an unsharded run gives
//
// Nothing here depends on how many scenes run at once: rows are always in discovery order and a
// scene's row depends only on its file, the planner method (`--method`, else the file's
// planner.method) and the engine (wall_time_s aside).
//
// Bad input (a missing argument, a malformed summary, --shard 3/2, a folder in DIR that the batch
// did not write) throws InputError with one line naming the file or option and the value. A scene
// that fails is never an error of the batch: it is a row with its status and message.
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "regrasp/formats/scene_file.h"
#include "regrasp/planner/plan.h"
#include "regrasp/planner/scene.h"

namespace regrasp::app {

// ------------------------------------------------------------------------------------------
// Scene discovery.

/// The scene files named by `args`, in order: a file argument is itself (whatever its
/// extension or content); a directory contributes every regular file ending in `.yaml` below
/// it (recursively, symbolic links to directories not followed), sorted by path component by
/// component in byte order — except files whose top-level `format:` line names another regrasp
/// document (`regrasp.experiment/1`, `regrasp.study/1`, ...: not scenes), which are appended to
/// `not_scenes` when given. Each file is `arg / relative path`, spelled as discovered. A file
/// reached twice (the same file after resolving `.`, `..` and symbolic links) is kept at its
/// first position only.
/// Throws InputError "<arg>: no such file or directory" (or the operating system's reason) for
/// an argument that does not exist or a directory that cannot be read.
std::vector<std::filesystem::path> FindSceneFiles(
    const std::vector<std::string>& args, std::vector<std::filesystem::path>* not_scenes = nullptr);

/// One discovered scene.
struct BatchScene {
  /// 0-based position in the full (unsharded) discovery list.
  int index = 0;
  /// The path as discovered (FindSceneFiles).
  std::filesystem::path file;
  /// The scene file's `name:`; the file stem when the file does not load.
  std::string name;
  /// SHA-256 of the file's bytes; empty when the file cannot be read.
  std::string sha256;
  /// Empty when the scene can be planned; otherwise the message of its `invalid` row: the
  /// loader's one-line error, "scene name X is also used by FILE", or a name that clashes with
  /// the batch's own files in DIR (starting with '.', ending in ".partial", or summary*.csv).
  std::string problem;
  /// The file's planner.method; nullopt when the file does not load.
  std::optional<planner::PlannerMethod> method;
};

/// Reads every file with LoadSceneFile (validating it fully) and hashes its bytes, giving one
/// BatchScene per file with index = position. The second and later scenes with a name already
/// used get a `problem`. Never throws for a bad scene (that is a row); throws InternalError only.
std::vector<BatchScene> LoadBatchScenes(const std::vector<std::filesystem::path>& files);

// ------------------------------------------------------------------------------------------
// Sharding: `--shard I/N`, one of N deterministic slices of the discovery list.

struct Shard {
  /// 0-based slice number, 0 <= index < count (Slurm: $SLURM_ARRAY_TASK_ID with --array=0-(N-1)).
  int index = 0;
  /// Number of slices, >= 1.
  int count = 1;
};

/// Parses "I/N" (decimal, 0 <= I < N <= 100000). Throws InputError naming the value, e.g.
///   "--shard 3/2: I must be in 0..N-1 (I is 0-based: --shard 0/2 and --shard 1/2)".
Shard ParseShard(std::string_view text);

/// True when the scene at discovery index `scene_index` belongs to `shard`: index mod N == I.
/// Round robin, so each slice gets scenes from all over the list (similar sizes together in a
/// directory end up spread over the slices).
bool InShard(int scene_index, Shard shard);

/// "summary.csv" for an unsharded run (N = 1), else "summary-<I>-of-<N>.csv", so that shards
/// may share one DIR.
std::string SummaryFileName(Shard shard);

/// The shard a summary file name stands for: "summary.csv" -> {0, 1},
/// "summary-<I>-of-<N>.csv" -> {I, N}; anything else -> nullopt.
std::optional<Shard> ShardOfSummaryFile(std::string_view file_name);

// ------------------------------------------------------------------------------------------
// Rows and summary.csv.

/// The status column: the planner's three outcomes, then the batch's own.
enum class BatchStatus {
  kFound,      // a plan (worker exit 0)
  kExhausted,  // no plan at this resolution (worker exit 3)
  kBudget,     // max_nodes or time_limit_s ran out (worker exit 3)
  kInvalid,    // the scene fails validation (or its name is taken): never planned
  kCrashed,    // the worker died from a signal, exited 2 or with an unexpected status or output
  kTimeout,    // the worker ran longer than --timeout and was killed
};
inline constexpr int kBatchStatusCount = 6;

/// "found", "exhausted", "budget", "invalid", "crashed", "timeout".
std::string_view ToString(BatchStatus status);
/// The inverse of ToString; nullopt for anything else.
std::optional<BatchStatus> ParseBatchStatus(std::string_view text);

/// What a row (and an atlas cell, atlas.h) records of one scene's plan. A number it does not
/// have is nullopt (an empty CSV cell, JSON null): cf_transitions only for `found`; nodes and
/// steps for found, exhausted and budget; wall_time_s for every row that ran a worker (the
/// planner's own time for planned rows, the worker's run time for crashed and timeout rows).
struct BatchOutcome {
  /// One line: the planner's message, or why the scene is invalid, crashed or timed out.
  std::string message;
  std::optional<int> cf_transitions;
  std::optional<int> nodes_start_tree;
  std::optional<int> nodes_goal_tree;
  std::optional<long long> steps;
  /// Seconds.
  std::optional<double> wall_time_s;

  friend bool operator==(const BatchOutcome&, const BatchOutcome&) = default;
};

/// One row of summary.csv: the scene, its status and its outcome (a base, so that a row's
/// columns are its members: row.message, row.steps).
struct BatchRow : BatchOutcome {
  int index = 0;
  std::string scene;
  std::string file;
  std::string scene_sha256;
  BatchStatus status = BatchStatus::kInvalid;
  /// The planner method the row was planned with (or, for invalid, crashed and timeout rows, was
  /// to be planned with): "thesis" or "contact"; "" when not known (a scene file that does not
  /// load in a batch without --method, a row recorded before methods were).
  std::string method;
  std::string engine_version;

  friend bool operator==(const BatchRow&, const BatchRow&) = default;
};

/// The header line of summary.csv, without its newline (other tools read the columns by name).
inline constexpr std::string_view kSummaryHeader =
    "index,scene,file,scene_sha256,status,message,cf_transitions,nodes_start_tree,"
    "nodes_goal_tree,steps,wall_time_s,method,engine_version";

/// summary.csv: the header, then one line per row in the order given, lines ending in "\n".
/// Fields are quoted as RFC 4180 says (a field holding a comma, a double quote, CR or LF is
/// enclosed in double quotes, its double quotes doubled); wall_time_s is printed in the
/// shortest form that parses back to the same double.
std::string SummaryCsv(const std::vector<BatchRow>& rows);

/// Writes SummaryCsv(rows) to `file` atomically (a temporary file in the same directory, renamed
/// over `file`). Throws InputError "<file>: cannot write: <reason>".
void WriteSummaryFile(const std::filesystem::path& file, const std::vector<BatchRow>& rows);

/// Parses a summary.csv (as SummaryCsv writes it; CRLF line ends accepted too). Throws
/// InputError "<source>:<line>: <column>: <what is wrong>" for a wrong header (a summary written
/// before the method column is one: re-run its batch), a wrong number of fields, an unterminated
/// quote, an unknown status or method, or a malformed number.
std::vector<BatchRow> ParseSummaryCsv(std::string_view text, std::string_view source_name);

/// DIR/<name>/batch-row.json: {"format": "regrasp.batch-row/1", then the row's columns by
/// name, numbers or null}, pretty-printed, ending in a newline.
std::string BatchRowJson(const BatchRow& row);

/// The inverse of BatchRowJson. A row recorded before the method was (no "method" key) reads
/// with method "". Throws InputError "<source>: <what is wrong>".
BatchRow ParseBatchRowJson(std::string_view text, std::string_view source_name);

// ------------------------------------------------------------------------------------------
// Resume.

enum class ResumeAction {
  kPlan,         // nothing recorded: plan the scene
  kSkip,         // DIR/<name>/ records a row for the same file bytes: keep it
  kReplan,       // DIR/<name>/ is the batch's, but stale (`reason` says why): plan, replace it
  kForeign,      // DIR/<name>/ exists and was not written by a batch (no batch-row.json)
  kOtherMethod,  // DIR/<name>/ records a row for the same file bytes planned with another
                 // method (`reason` says which): the batch refuses to start
};

struct ResumeDecision {
  ResumeAction action = ResumeAction::kPlan;
  /// For kReplan: "scene file changed since it was planned", "--force", or what is wrong with
  /// the recorded row; for kOtherMethod: "planned with method thesis, this run plans with
  /// default"; empty otherwise.
  std::string reason;
  /// For kSkip: the recorded row.
  std::optional<BatchRow> recorded;
};

/// What a batch does with a scene whose folder would be `scene_dir`, for a scene file with hash
/// `sha256` that this run plans with `method`. A recorded row counts only when it parses, names
/// the same scene, has a planned status (found, exhausted, budget: crashed, timed-out and invalid
/// scenes are never recorded, so a rerun tries them again), the same hash and a method; with
/// all that but another method than `method` the answer is kOtherMethod, so that one batch
/// directory never mixes the plans of two methods (the scene file's own planner.method is in
/// its hash: only `--method` can make the methods differ). Likewise kOtherMethod when the folder's
/// plan.json records other planner options (its stats.overrides, none when absent) than
/// `overrides`. `force` replans every recorded scene.
ResumeDecision DecideResume(const std::filesystem::path& scene_dir, std::string_view scene_name,
                            std::string_view sha256, planner::PlannerMethod method, bool force,
                            std::span<const planner::PlannerOverride> overrides = {});

// ------------------------------------------------------------------------------------------
// Running a batch.

struct BatchOptions {
  /// DIR: created if missing; an existing non-directory is refused.
  std::filesystem::path out_dir;
  /// Scenes planned at once (child processes), >= 1 (a smaller value is a bug: InternalError).
  int jobs = 1;
  /// Seconds a worker may run before it is stopped (SIGTERM to its process group, SIGKILL
  /// kill_grace_s later) and its row becomes `timeout`; nullopt: no limit (the scene's own
  /// time_limit_s still ends its search); when set, > 0 (else InternalError).
  std::optional<double> timeout_s;
  double kill_grace_s = 2.0;
  /// Re-plan scenes even when their folder records a row for the same bytes (or another method).
  bool force = false;
  /// `--method`: plan every scene with this method (the worker is run with `--method M`);
  /// nullopt: each scene with its own planner.method.
  std::optional<planner::PlannerMethod> method;
  /// Planner options for every scene in place of its file's keys (`--spokes N` ...; the worker
  /// is run with them, batch_worker.h), and what a plan records of them (its stats.overrides,
  /// app::OverridePlanner): a scene folder whose plan.json records other ones is planned with
  /// other settings, refused like another method.
  std::vector<formats::PlannerFlag> planner_flags{};
  std::vector<planner::PlannerOverride> overrides{};
  Shard shard;
  /// The program run for each scene as `WORKER batch-worker SCENE DIR/<name>.partial
  /// [--method M]` (batch_worker.h: the protocol), a path or a name looked up in PATH.
  std::string worker;
  /// The engine_version column of rows planned by this batch.
  std::string engine_version;
};

/// What RunBatch reports while it runs (called on the calling thread, in order).
struct BatchEvent {
  enum class Kind {
    kStarted,   // every decision taken; `total`, `skipped`, `invalid` are set
    kInvalid,   // `row` is an invalid scene's row (one per invalid scene, after kStarted)
    kReplan,    // `scene` is planned again (`message`: why; not said for --force); its old folder
                // goes
    kFinished,  // `row` is final (planned, invalid from the worker, crashed or timeout)
  };
  Kind kind = Kind::kStarted;
  std::string scene;
  std::string message;
  const BatchRow* row = nullptr;
  /// Scenes in this shard; of them already final (skipped, invalid, finished); running now.
  int total = 0;
  int done = 0;
  int running = 0;
  int skipped = 0;
  int invalid = 0;
  /// Rows per status so far (indexed by BatchStatus).
  std::vector<int> counts;
};

struct BatchResult {
  /// The shard's rows in discovery order: skipped, invalid and planned ones. When interrupted,
  /// only the rows of scenes that ended before the stop.
  std::vector<BatchRow> rows;
  int planned = 0;  // scenes given to a worker in this run
  int skipped = 0;  // rows carried over from a previous run
  int invalid = 0;  // rows of scenes that failed validation before any worker ran
  /// Skipped rows whose engine_version differs from options.engine_version.
  int skipped_other_engine = 0;
  bool interrupted = false;
  std::filesystem::path summary_path;
};

/// Plans the scenes of `scenes` that are in options.shard, up to options.jobs at a time, each
/// by a worker process in its own process group whose result record on stdout gives the row
/// (batch_worker.h: exit 0 or 3, planned; 1, invalid, the record's message; 2, any other
/// status, a signal, no record, or a record for another scene or method: crashed, with the
/// first line of the worker's stderr in the message). A worker writes DIR/<name>.partial/,
/// which becomes DIR/<name>/ (with batch-row.json) only when its row is final, so a killed
/// batch never leaves a folder that looks done. Skipped rows keep everything they recorded
/// except index and file, which are this run's. DIR/<summary> (SummaryFileName) is rewritten
/// atomically (temporary file + rename) when the run starts, after finished scenes (at most
/// once a second while scenes are still running: resume relies on the folders, not on it) and
/// at the end.
///
/// When `stop` becomes true (checked at least every 100 ms) the running workers are stopped as
/// for a timeout, their partial folders removed, and the rows finished so far written; the result
/// says `interrupted`.
///
/// Nothing in DIR is removed except the scene folders and partial folders of this shard's
/// scenes. Throws InputError before anything runs when DIR cannot be used, when a scene's folder
/// was not written by a batch (kForeign) or records the scene planned with another method
/// (kOtherMethod; "DIR/<name>: planned with method thesis, this run plans with default: ..."),
/// or when the worker cannot be found.
BatchResult RunBatch(const std::vector<BatchScene>& scenes, const BatchOptions& options,
                     const std::atomic<bool>& stop,
                     const std::function<void(const BatchEvent&)>& on_event);

// ------------------------------------------------------------------------------------------
// batch-merge.

/// One summary file to merge.
struct SummaryInput {
  /// The file, as it will be named in messages.
  std::string source;
  /// From the file name (ShardOfSummaryFile); nullopt for any other name.
  std::optional<Shard> shard;
  std::vector<BatchRow> rows;
};

/// Reads the summaries named by `args`: a file is read as it is; a directory contributes its
/// summary-<I>-of-<N>.csv files (sorted by I) or, when it has none, its summary.csv.
/// Throws InputError for a missing argument, a directory without a summary, a directory holding
/// both summary.csv and shard summaries ("name the files to merge"), or a malformed file.
std::vector<SummaryInput> ReadSummaryInputs(const std::vector<std::string>& args);

struct MergeResult {
  /// Every row, sorted by index.
  std::vector<BatchRow> rows;
  /// One line each: indices missing below the largest one, shards not given, rows planned with
  /// more than one method (shards run with different --method, or scene files that name
  /// different methods: each row says its own in the method column).
  std::vector<std::string> warnings;
};

/// Merges shard summaries into the rows an unsharded run gives. Refuses (InputError, one line):
/// the same index twice; a row whose index does not belong to the shard its file name says; two
/// shard counts; one scene name planned in two rows (an `invalid` row may repeat a name: that is
/// how a name clash is reported); different engine versions unless `allow_mixed_versions`.
MergeResult MergeSummaries(const std::vector<SummaryInput>& inputs, bool allow_mixed_versions);

}  // namespace regrasp::app
