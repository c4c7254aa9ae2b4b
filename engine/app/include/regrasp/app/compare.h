// `regrasp compare`: the same scenes planned with each planner method, side by side
// (docs/batch.md, "regrasp compare").
//
// Every scene file is loaded and validated first (a bad file is one InputError before any
// planning time is spent); then each scene is planned in this process with each method in turn —
// the scene exactly as its file says, with planner.method replaced — by planner::PlanScene, the
// same search `regrasp plan SCENE --method M` runs. The results go to two files:
//
//   DIR/compare.csv  scene,file, then per method M (in the order asked for):
//                    M_status,M_cf_transitions,M_joint_path_deg,M_steps,M_wall_time_s
//   DIR/compare.md   the same as a Markdown table, with the found count per method
//
// One row per scene file, in the order given. `M_status` is found, exhausted, budget or cancelled;
// `M_cf_transitions` and `M_joint_path_deg` (the trajectory's joint-space length,
// PlanStats::joint_path_rad in degrees) are empty unless found; `M_steps` counts the quasi-static
// increments of the search; `M_wall_time_s` is seconds. Everything but the wall times is
// deterministic — as long as no search ends on its scene's time_limit_s (then the status depends
// on the machine; a budget of max_nodes does not).
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "regrasp/planner/plan.h"
#include "regrasp/planner/scene.h"

namespace regrasp::app {

/// The methods of `--methods LIST`: a comma-separated list of "thesis" and "contact"
/// (formats::ParsePlannerMethod), each at most once, in the order given. Throws InputError naming
/// the option and the value, e.g. "--methods thesis,rrt: unknown method 'rrt' (expected thesis or
/// contact)", for an empty list or item, an unknown word or a method listed twice.
std::vector<planner::PlannerMethod> ParseMethodList(std::string_view text);

/// One scene planned with one method.
struct CompareCell {
  planner::PlanStatus status = planner::PlanStatus::kExhausted;
  /// The planner's one-line message.
  std::string message;
  /// CF transitions of the plan (PlanStats::cf_transitions); meaningful when found.
  int cf_transitions = 0;
  /// Joint-space length of the trajectory, radians (PlanStats::joint_path_rad); 0 unless found.
  double joint_path_rad = 0.0;
  /// Quasi-static increments solved by the search.
  long long steps = 0;
  /// The search's wall-clock time, seconds.
  double wall_time_s = 0.0;
};

/// One scene file, planned with every method.
struct CompareRow {
  /// The scene's `name`.
  std::string scene;
  /// The file as given.
  std::string file;
  /// One cell per method, in the order of Comparison::methods.
  std::vector<CompareCell> cells;
};

struct Comparison {
  std::vector<planner::PlannerMethod> methods;
  std::vector<CompareRow> rows;
};

/// Called after each plan: the row so far (its cells up to and including `method_index`).
using CompareProgress = std::function<void(const CompareRow& row, std::size_t method_index)>;

/// Loads every file of `files` (formats::LoadSceneFile), then plans scene by scene, method by
/// method (the order of `methods`), sequentially. `methods` must be non-empty without repeats
/// (ParseMethodList's result). Throws InputError for a file that does not load (naming it, as the
/// scene reader does), for an empty `files` or `methods`; InternalError from the planner is a bug.
Comparison CompareScenes(const std::vector<std::filesystem::path>& files,
                         const std::vector<planner::PlannerMethod>& methods,
                         const CompareProgress& on_plan = {});

/// DIR/compare.csv (layout above): a header line, then one line per row; lines end in "\n",
/// RFC 4180 quoting, numbers in their shortest round-trip text.
std::string CompareCsv(const Comparison& comparison);

/// DIR/compare.md: a title, a line saying what the columns are, one table row per scene (path
/// length in degrees and times with two decimals), then the found count per method and the
/// number of scenes whose statuses differ between the methods.
std::string CompareMarkdown(const Comparison& comparison);

/// Writes out_dir/compare.csv and out_dir/compare.md (each atomically), creating out_dir and its
/// parents when missing. Throws InputError "--out DIR: ..." when out_dir exists and is not a
/// directory or cannot be created, "<file>: cannot write: <reason>" when a file cannot be written.
void WriteCompareFiles(const Comparison& comparison, const std::filesystem::path& out_dir);

}  // namespace regrasp::app
