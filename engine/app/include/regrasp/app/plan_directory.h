// Planning one scene into an output directory: what `regrasp plan SCENE --out DIR` does and what
// a batch's worker (batch_worker.h) does for each scene, in one place, so that a batch's scene
// folders hold the very files `regrasp plan` writes (docs/formats.md §3):
//
//   DIR/plan.json        regrasp.plan/1 (formats::PlanJson), written atomically
//   DIR/trajectory.csv   formats::TrajectoryCsv, written atomically
//   DIR/plan.lcmlog      an LCM log: first one REGRASP_PLAN_REQUEST plan_request_t (request id
//                        the scene's name, scene_yaml the scene as planned, formats::SceneYaml;
//                        written into the log only, never published live), then the plan's
//                        broadcast (bus::PlanPublisher): one REGRASP_PLAN_NODE message per
//                        CF-tree node as it is created, the trajectory (when found) and the
//                        final status
//
// Nothing else in DIR is touched, besides the removal of stale temporaries (base/files.h).
#pragma once

#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "regrasp/bus/bus.h"
#include "regrasp/formats/scene_file.h"
#include "regrasp/planner/plan.h"
#include "regrasp/planner/scene.h"

namespace regrasp::app {

/// Makes `dir` a directory (creating it and its parents when missing; base::MakeOutputDirectory).
/// Returns "" when it is one, else the problem, for the caller to prefix with the directory (or
/// the option that named it): "exists and is not a directory", "is a symbolic link; refusing to
/// write through it" or "cannot create directory: <the system's reason>".
std::string CreateOutputDirectory(const std::filesystem::path& dir);

/// What PlanIntoDirectory planned and broadcast.
struct PlannedScene {
  planner::Plan plan;
  /// REGRASP_PLAN_NODE messages published: one per node of the two trees.
  int nodes_published = 0;
};

/// How to run the search beyond the scene's settings (`regrasp plan`'s planner options).
struct PlanRun {
  /// planner::PlanOptions::use_time_limit: false plans without a wall-clock budget
  /// (`--time-limit none`).
  bool use_time_limit = true;
  /// Recorded as the plan's stats.overrides (the settings already applied to the scene).
  std::vector<planner::PlannerOverride> overrides;
};

/// Applies planner options given in place of scene keys (`--spokes 8`, formats::PlannerFlag) to
/// `options`, checked with the scene reader's rules (formats::OverridePlannerOptions); the value
/// `none` of time_limit_s plans without a wall-clock budget. Returns the PlanRun that runs and
/// records them: each flag's number as given, in its key's unit, except the wall-clock budget,
/// which a plan does not record (a search that ends on it says so in its message). Throws
/// InputError "<flag>: <what is wrong>".
PlanRun OverridePlanner(planner::PlannerOptions& options,
                        std::span<const formats::PlannerFlag> flags);

/// Plans `scene` (planner::PlanScene, default PlanOptions besides the node broadcast and `run`) and
/// writes the three files into `dir`, which must exist (CreateOutputDirectory), after removing the
/// stale temporaries of killed writers there (base::RemoveStaleTemporaries). None of the three is
/// written through a symbolic link: a symlink in place of one is refused before planning
/// starts (for plan.lcmlog) or before the files are renamed into place. The broadcast goes to
/// DIR/plan.lcmlog (after the request, which only the log holds) and, when `lcm_url` is not
/// empty, is published live on that LCM URL too; both on `channels`. Throws InputError when a file
/// cannot be written or the URL cannot be opened, InternalError when the plan fails the planner's
/// self-check.
PlannedScene PlanIntoDirectory(const planner::Scene& scene, const std::filesystem::path& dir,
                               const std::string& lcm_url = "", const bus::Channels& channels = {},
                               const PlanRun& run = {});

/// The number of joints of the scene's hand (one per finger link).
std::size_t JointCount(const planner::Scene& scene);

}  // namespace regrasp::app
