// regrasp batch | batch-merge | atlas | compare: many scenes at once (docs/batch.md). The work is
// in app/batch.h, app/atlas.h and app/compare.h; this file parses options, installs the stop
// signals, draws the progress and prints the final tables.
#include <signal.h>

#include <array>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "../common/progress_line.h"
#include "../common/stop_signals.h"
#include "commands.h"
#include "regrasp/app/atlas.h"
#include "regrasp/app/batch.h"
#include "regrasp/app/compare.h"
#include "regrasp/base/check.h"
#include "regrasp/base/files.h"
#include "regrasp/base/version.h"
#include "regrasp/formats/plan_file.h"
#include "regrasp/formats/scene_file.h"

namespace {

namespace fs = std::filesystem;
using regrasp::app::BatchEvent;
using regrasp::app::BatchRow;
using regrasp::app::BatchStatus;
using regrasp::base::InputError;
using regrasp::cli::kExitOk;
using regrasp::cli::kExitStopped;

void InstallStopSignals() { regrasp::cli::InstallStopSignals({SIGINT, SIGTERM, SIGHUP}); }

// The program each scene is planned by: this very executable (/proc/self/exe runs the same
// file even if it is rebuilt meanwhile, so every row comes from one engine), or the one named
// by REGRASP_BATCH_WORKER (a hook for wrappers and tests).
std::string WorkerProgram() {
  const char* env = std::getenv("REGRASP_BATCH_WORKER");
  return env && *env ? env : "/proc/self/exe";
}

// --jobs: 1..1024 (checked by its option), default the CPUs this process may use.
int Jobs(std::optional<int> jobs) { return jobs.value_or(regrasp::cli::AvailableCpus()); }

// The checks of --jobs and --timeout (batch and atlas).
CLI::Validator JobsCheck() { return regrasp::cli::IntegerRange(1, 1024); }
CLI::Validator TimeoutCheck() {
  return regrasp::cli::PositiveNumber(1e9, "must be a number of seconds > 0");
}

std::string RowDetail(const BatchRow& r) {
  const std::string status(regrasp::app::ToString(r.status));
  std::string d = status;
  if (r.cf_transitions) d += ", " + std::to_string(*r.cf_transitions) + " CF transitions";
  if (r.nodes_start_tree && r.nodes_goal_tree) {
    d +=
        ", nodes " + std::to_string(*r.nodes_start_tree) + "+" + std::to_string(*r.nodes_goal_tree);
  }
  if (r.wall_time_s) d += ", " + regrasp::cli::Seconds(*r.wall_time_s);
  if (r.status != BatchStatus::kFound && r.status != BatchStatus::kExhausted &&
      !r.message.empty()) {
    // The message may begin with the status ("budget: max_nodes 200 reached ..."): said once.
    d += ": " + regrasp::cli::WithoutState(status, r.message);
  }
  return d;
}

// Progress on stderr (ProgressLine): a bar rewritten in place on a terminal, else one line per
// scene.
class Progress {
 public:
  Progress(std::string command, std::string preamble)
      : command_(std::move(command)), preamble_(std::move(preamble)) {}

  void operator()(const BatchEvent& e) {
    switch (e.kind) {
      case BatchEvent::Kind::kStarted: {
        std::cerr << preamble_;
        std::ostringstream line;
        line << command_ << ": " << e.total << " scene" << (e.total == 1 ? "" : "s");
        if (e.skipped) line << ", " << e.skipped << " already planned (skipped)";
        if (e.invalid) line << ", " << e.invalid << " invalid";
        line << ", " << (e.total - e.skipped - e.invalid) << " to plan";
        line_.Line(line.str());
        break;
      }
      case BatchEvent::Kind::kInvalid:
        line_.Line(e.row->file + ": invalid: " + e.row->message);
        break;
      case BatchEvent::Kind::kReplan:
        line_.Line(e.scene + ": " + e.message + ": planning it again");
        break;
      case BatchEvent::Kind::kFinished: {
        if (line_.tty()) {
          // On a terminal only the scenes that did not plan get a line of their own.
          if (e.row->status == BatchStatus::kInvalid || e.row->status == BatchStatus::kCrashed ||
              e.row->status == BatchStatus::kTimeout) {
            line_.Line(e.scene + ": " + RowDetail(*e.row));
          }
        } else {
          line_.Line(Counter(e) + " " + e.scene + ": " + RowDetail(*e.row));
        }
        break;
      }
    }
    if (line_.tty()) Bar(e);
  }

  /// Clears the bar before the final output.
  void End() { line_.End(); }

 private:
  static std::string Counter(const BatchEvent& e) {
    const int width = static_cast<int>(std::to_string(e.total).size());
    char buf[64];
    std::snprintf(buf, sizeof buf, "[%*d/%d]", width, e.done, e.total);
    return buf;
  }

  void Bar(const BatchEvent& e) {
    std::ostringstream bar;
    bar << Counter(e) << " " << (e.total ? 100 * e.done / e.total : 100) << "%";
    for (int k = 0; k < regrasp::app::kBatchStatusCount; ++k) {
      if (e.counts[k])
        bar << " " << regrasp::app::ToString(static_cast<BatchStatus>(k)) << " " << e.counts[k];
    }
    if (e.running) bar << " | " << e.running << " running";
    line_.Bar(bar.str());
  }

  std::string command_;
  std::string preamble_;
  regrasp::cli::ProgressLine line_;
};

// The final table of rows per status, on stdout.
void PrintStatusTable(const std::vector<BatchRow>& rows) {
  std::array<int, regrasp::app::kBatchStatusCount> counts{};
  for (const BatchRow& r : rows) ++counts[static_cast<int>(r.status)];
  std::printf("%-10s %7s\n", "status", "scenes");
  for (int k = 0; k < regrasp::app::kBatchStatusCount; ++k) {
    std::printf("%-10s %7d\n",
                std::string(regrasp::app::ToString(static_cast<BatchStatus>(k))).c_str(),
                counts[k]);
  }
  std::printf("%-10s %7zu\n", "total", rows.size());
}

// Runs the batch with progress and the stop signals; prints the interruption notice.
regrasp::app::BatchResult RunWithProgress(const std::vector<regrasp::app::BatchScene>& scenes,
                                          const regrasp::app::BatchOptions& options,
                                          const std::string& command,
                                          const std::string& preamble = "") {
  Progress progress(command, preamble);
  InstallStopSignals();
  const regrasp::app::BatchResult result =
      regrasp::app::RunBatch(scenes, options, regrasp::cli::StopRequested(),
                             [&progress](const BatchEvent& e) { progress(e); });
  progress.End();
  return result;
}

void PrintPlannedSkipped(const regrasp::app::BatchResult& result) {
  std::printf("%d planned now, %d skipped (planned before; --force plans them again), %d invalid\n",
              result.planned, result.skipped, result.invalid);
  if (result.skipped_other_engine) {
    std::printf(
        "note: %d skipped row(s) were planned by another engine version (see engine_version)\n",
        result.skipped_other_engine);
  }
}

// The scene files of `inputs` (directories searched for *.yaml) for a command writing into
// `out_dir`, which must be a directory if it exists; files of another regrasp format go to
// `not_scenes`. InputError when `out_dir` is a file or no scene file is found.
std::vector<fs::path> SceneFilesInto(const std::vector<std::string>& inputs,
                                     const std::string& out_dir,
                                     std::vector<fs::path>* not_scenes) {
  std::error_code ec;
  if (fs::exists(out_dir, ec) && !fs::is_directory(out_dir, ec)) {
    throw InputError("--out " + out_dir + ": exists and is not a directory");
  }
  std::vector<fs::path> files = regrasp::app::FindSceneFiles(inputs, not_scenes);
  if (files.empty()) {
    throw InputError("no scene files found (directories are searched for *.yaml files)");
  }
  return files;
}

int RunBatchCommand(const std::vector<std::string>& inputs, const std::string& out_dir,
                    std::optional<int> jobs, const std::string& shard_text,
                    std::optional<double> timeout_s, bool force, const std::string& method,
                    const regrasp::cli::PlannerFlags& flags) {
  regrasp::app::BatchOptions options;
  options.out_dir = out_dir;
  options.jobs = Jobs(jobs);
  options.timeout_s = timeout_s;
  options.force = force;
  options.method = regrasp::cli::MethodOption(method);
  options.overrides = regrasp::cli::CheckPlannerFlags(flags);
  options.planner_flags = regrasp::cli::GivenPlannerFlags(flags);
  if (!shard_text.empty()) options.shard = regrasp::app::ParseShard(shard_text);
  options.worker = WorkerProgram();
  options.engine_version = std::string(regrasp::base::EngineVersion());
  std::vector<fs::path> not_scenes;
  const std::vector<fs::path> files = SceneFilesInto(inputs, out_dir, &not_scenes);
  // Every shard reads the whole list: indices and name clashes must not depend on the slice.
  const std::vector<regrasp::app::BatchScene> scenes = regrasp::app::LoadBatchScenes(files);
  // Said once the batch has started (after every check that can refuse it).
  std::string preamble;
  if (!not_scenes.empty()) {
    preamble += "regrasp batch: left out " + std::to_string(not_scenes.size()) +
                " file(s) of another regrasp format (not scenes), e.g. " +
                not_scenes.front().string() + "\n";
  }
  if (options.method) {
    preamble += "regrasp batch: every scene planned with method " +
                std::string(regrasp::planner::ToString(*options.method)) + " (--method)\n";
  }
  if (!options.overrides.empty()) {
    preamble += "regrasp batch: every scene planned with " +
                regrasp::formats::OverridesText(options.overrides) + " (planner options)\n";
  }
  if (!flags.time_limit.empty()) {
    preamble +=
        "regrasp batch: every scene planned " +
        (flags.time_limit == "none" ? std::string("without a wall-clock budget")
                                    : "with a wall-clock budget of " + flags.time_limit + " s") +
        " (--time-limit)\n";
  }
  if (options.shard.count > 1) {
    int mine = 0;
    for (const auto& s : scenes) mine += regrasp::app::InShard(s.index, options.shard) ? 1 : 0;
    preamble += "regrasp batch: shard " + std::to_string(options.shard.index) + "/" +
                std::to_string(options.shard.count) + " takes " + std::to_string(mine) + " of " +
                std::to_string(scenes.size()) + " scenes\n";
  }
  const regrasp::app::BatchResult result =
      RunWithProgress(scenes, options, "regrasp batch", preamble);
  if (result.interrupted) {
    std::cerr << "regrasp batch: interrupted: " << result.rows.size() << " rows kept in "
              << result.summary_path.string() << "; run the same command again to resume\n";
    return kExitStopped;
  }
  PrintStatusTable(result.rows);
  PrintPlannedSkipped(result);
  std::printf("wrote %s\n", result.summary_path.string().c_str());
  return kExitOk;
}

int RunMergeCommand(const std::vector<std::string>& inputs, const std::string& out_dir,
                    bool allow_mixed) {
  std::error_code ec;
  if (fs::exists(out_dir, ec) && !fs::is_directory(out_dir, ec)) {
    throw InputError("--out " + out_dir + ": exists and is not a directory");
  }
  const std::vector<regrasp::app::SummaryInput> summaries = regrasp::app::ReadSummaryInputs(inputs);
  const fs::path target = fs::path(out_dir) / "summary.csv";
  for (const auto& s : summaries) {
    if (fs::exists(target, ec) && fs::equivalent(s.source, target, ec)) {
      throw InputError("--out " + out_dir + ": " + target.string() +
                       " is one of the summaries being merged; choose another --out");
    }
  }
  // An existing summary.csv is replaced only when it is a batch summary (its header says so).
  if (fs::exists(target, ec)) {
    std::string first_line;
    std::ifstream in(target);
    std::getline(in, first_line);
    if (!first_line.empty() && first_line.back() == '\r') first_line.pop_back();
    if (first_line != regrasp::app::kSummaryHeader) {
      throw InputError(target.string() + ": exists and is not a batch summary; not replacing it");
    }
  }
  const regrasp::app::MergeResult merged = regrasp::app::MergeSummaries(summaries, allow_mixed);
  for (const std::string& w : merged.warnings)
    std::cerr << "regrasp batch-merge: warning: " << w << "\n";
  if (const std::string problem = regrasp::base::MakeOutputDirectory(out_dir); !problem.empty())
    throw InputError("--out " + out_dir + ": " + problem);
  regrasp::app::WriteSummaryFile(target, merged.rows);
  PrintStatusTable(merged.rows);
  std::printf("merged %zu summaries into %s (plan folders stay where each shard wrote them)\n",
              summaries.size(), target.string().c_str());
  return kExitOk;
}

int RunAtlasCommand(const std::string& scene_path, const std::string& out_dir,
                    std::optional<int> jobs, std::optional<double> timeout_s, bool force,
                    const regrasp::cli::PlannerFlags& flags) {
  regrasp::app::BatchOptions options;
  options.overrides = regrasp::cli::CheckPlannerFlags(flags);
  options.planner_flags = regrasp::cli::GivenPlannerFlags(flags);
  options.out_dir = fs::path(out_dir) / "runs";
  options.jobs = Jobs(jobs);
  options.timeout_s = timeout_s;
  options.force = force;
  options.worker = WorkerProgram();
  options.engine_version = std::string(regrasp::base::EngineVersion());
  std::error_code ec;
  if (fs::exists(out_dir, ec) && !fs::is_directory(out_dir, ec)) {
    throw InputError("--out " + out_dir + ": exists and is not a directory");
  }
  const regrasp::planner::Scene scene = regrasp::formats::LoadSceneFile(scene_path);
  const std::vector<fs::path> files =
      regrasp::app::WriteAtlasScenes(scene, fs::path(out_dir) / "scenes");
  const std::vector<regrasp::app::BatchScene> scenes = regrasp::app::LoadBatchScenes(files);
  const regrasp::app::BatchResult result = RunWithProgress(scenes, options, "regrasp atlas");
  if (result.interrupted) {
    std::cerr
        << "regrasp atlas: interrupted: " << result.rows.size() << " of " << scenes.size()
        << " plans kept in " << options.out_dir.string()
        << "; run the same command again to resume (atlas.json is written when all are done)\n";
    return kExitStopped;
  }
  regrasp::app::Atlas atlas = regrasp::app::MakeAtlas(scene, scene_path, result.rows,
                                                      std::string(regrasp::base::EngineVersion()));
  regrasp::app::WriteAtlasFiles(atlas, out_dir);
  std::cout << regrasp::app::AtlasText(atlas);
  PrintPlannedSkipped(result);
  std::printf("wrote %s and %s\n", (fs::path(out_dir) / "atlas.json").string().c_str(),
              (fs::path(out_dir) / "atlas.csv").string().c_str());
  return kExitOk;
}

// `compare`: plans every scene with every method in this process, one progress line per plan on
// stderr, then writes DIR/compare.csv and DIR/compare.md and prints the Markdown table.
int RunCompareCommand(const std::vector<std::string>& inputs, const std::string& out_dir,
                      const std::string& methods_text) {
  const std::vector<regrasp::planner::PlannerMethod> methods =
      regrasp::app::ParseMethodList(methods_text);
  std::vector<fs::path> not_scenes;
  const std::vector<fs::path> files = SceneFilesInto(inputs, out_dir, &not_scenes);
  if (!not_scenes.empty()) {
    std::cerr << "regrasp compare: left out " << not_scenes.size()
              << " file(s) of another regrasp format (not scenes), e.g. "
              << not_scenes.front().string() << "\n";
  }
  const std::size_t total = files.size() * methods.size();
  std::size_t done = 0;
  const regrasp::app::Comparison comparison = regrasp::app::CompareScenes(
      files, methods, [&](const regrasp::app::CompareRow& row, std::size_t k) {
        const regrasp::app::CompareCell& c = row.cells[k];
        std::ostringstream line;
        line << "[" << ++done << "/" << total << "] " << row.scene << " "
             << regrasp::planner::ToString(methods[k]) << ": "
             << regrasp::planner::ToString(c.status);
        if (c.status == regrasp::planner::PlanStatus::kFound)
          line << ", " << c.cf_transitions << " CF transitions";
        line << ", " << c.steps << " steps, " << regrasp::cli::Seconds(c.wall_time_s);
        std::cerr << line.str() << "\n";
      });
  regrasp::app::WriteCompareFiles(comparison, out_dir);
  std::cout << regrasp::app::CompareMarkdown(comparison);
  std::printf("wrote %s and %s\n", (fs::path(out_dir) / "compare.csv").string().c_str(),
              (fs::path(out_dir) / "compare.md").string().c_str());
  return kExitOk;
}

}  // namespace

namespace regrasp::cli {

void AddBatchCommands(CLI::App& app, Commands& out) {
  struct Options {
    std::vector<std::string> inputs;
    std::string out_dir;
    std::optional<int> jobs;
    std::string shard;
    std::optional<double> timeout_s;
    bool force = false;
    bool allow_mixed = false;
    std::string scene_path;
    std::string method;
    std::string methods = "thesis,contact";
    regrasp::cli::PlannerFlags planner;
  };
  auto o = std::make_shared<Options>();

  CLI::App* batch = app.add_subcommand(
      "batch",
      "Plan many scenes, each in its own process: DIR/<scene>/ and one row per scene in "
      "DIR/summary.csv; resumable; exit 0 when the batch ran, 3 when interrupted");
  batch->add_option("SCENE_OR_DIR", o->inputs, "Scene files, or directories searched for *.yaml")
      ->required();
  batch->add_option("--out", o->out_dir, "Output directory DIR (created if missing)")->required();
  batch
      ->add_option("--jobs", o->jobs,
                   "Scenes planned at once (default: the CPUs this process may use)")
      ->check(JobsCheck());
  batch->add_option(
      "--shard", o->shard,
      "Plan only slice I of N (0-based; scenes whose index mod N is I); the summary is "
      "DIR/summary-I-of-N.csv");
  batch
      ->add_option("--timeout", o->timeout_s,
                   "Seconds a scene may take before it is killed (row: timeout)")
      ->check(TimeoutCheck());
  batch->add_flag("--force", o->force, "Plan every scene again, even those already planned");
  batch->add_option(
      "--method", o->method,
      "Planner method for every scene, thesis or contact (overrides each scene's "
      "planner.method; recorded per row; a DIR planned with another method is refused)");
  regrasp::cli::AddPlannerFlags(batch, o->planner);

  CLI::App* merge = app.add_subcommand(
      "batch-merge",
      "Merge the summaries of batch shards into DIR/summary.csv (rows in the order "
      "of an unsharded run; plan folders are not copied)");
  merge
      ->add_option("SUMMARY_OR_DIR", o->inputs,
                   "Shard output directories or summary files (summary.csv, summary-I-of-N.csv)")
      ->required();
  merge->add_option("--out", o->out_dir, "Directory for the merged summary.csv")->required();
  merge->add_flag("--allow-mixed-versions", o->allow_mixed,
                  "Merge rows from different engine versions");

  CLI::App* atlas = app.add_subcommand(
      "atlas",
      "Plan every ordered pair of resting edges of the scene's object; writes "
      "DIR/atlas.json, DIR/atlas.csv and prints the edge-to-edge matrix; resumable");
  atlas
      ->add_option("OBJECT_SCENE", o->scene_path,
                   "Scene file (its object, hand and planner settings)")
      ->required();
  atlas->add_option("--out", o->out_dir, "Output directory DIR (created if missing)")->required();
  atlas->add_option("--jobs", o->jobs, "Plans run at once (default: the CPUs this process may use)")
      ->check(JobsCheck());
  atlas
      ->add_option("--timeout", o->timeout_s,
                   "Seconds a plan may take before it is killed (cell: timeout)")
      ->check(TimeoutCheck());
  atlas->add_flag("--force", o->force, "Plan every cell again");
  regrasp::cli::AddPlannerFlags(atlas, o->planner);

  CLI::App* compare = app.add_subcommand(
      "compare",
      "Plan every scene with each planner method (in this process, one after another); "
      "writes DIR/compare.csv and DIR/compare.md; exit 0 when it ran");
  compare->add_option("SCENE_OR_DIR", o->inputs, "Scene files, or directories searched for *.yaml")
      ->required();
  compare->add_option("--out", o->out_dir, "Output directory DIR (created if missing)")->required();
  compare->add_option("--methods", o->methods, "Comma-separated planner methods, in column order")
      ->capture_default_str();

  out.push_back({batch, [o] {
                   return RunBatchCommand(o->inputs, o->out_dir, o->jobs, o->shard, o->timeout_s,
                                          o->force, o->method, o->planner);
                 }});
  out.push_back({merge, [o] { return RunMergeCommand(o->inputs, o->out_dir, o->allow_mixed); }});
  out.push_back({atlas, [o] {
                   return RunAtlasCommand(o->scene_path, o->out_dir, o->jobs, o->timeout_s,
                                          o->force, o->planner);
                 }});
  out.push_back({compare, [o] { return RunCompareCommand(o->inputs, o->out_dir, o->methods); }});
}

}  // namespace regrasp::cli
