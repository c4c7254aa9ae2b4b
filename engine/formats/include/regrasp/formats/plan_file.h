// Output of `regrasp plan` (docs/formats.md §3): the `regrasp.plan/1` document (plan.json), the
// per-sample trajectory table (trajectory.csv) and the `--json` summary printed on stdout; and
// the reader of plan.json (`regrasp replay`).
//
// Every writer is deterministic: the same Plan gives the same bytes (keys in a fixed order,
// numbers printed so that they parse back to the same double). JSON angles are radians (keys end
// in _rad) and the object angle is wrapped to (-pi, pi]; forces are in units of |g_ext|.
//
// A Plan that breaks its own invariants (a sample whose contact and force lists differ in length,
// samples with different joint counts, the same contact listed twice in one sample, a non-finite
// number in the trajectory) is a bug in the planner: the writers throw InternalError.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "regrasp/planner/plan.h"
#include "regrasp/planner/scene.h"

namespace regrasp::formats {

/// The `regrasp.plan/1` document, pretty-printed with 2 spaces, ending in a newline:
///   {"format": "regrasp.plan/1", "scene", "status": "found" | "exhausted" | "budget", "message",
///    "stats": {"nodes_start_tree", "nodes_goal_tree", "cf_transitions", "steps", "wall_time_s",
///              "joint_path_rad", "method": "thesis" | "contact" | ""},
///    "path": [{"tree", "node", "cf", "grasp"}, ...],
///    "trajectory": [{"t", "joints_rad", "object": {"x", "y", "theta_rad"}, "grasp",
///                    "contacts": [CONTACT, ...]}, ...]}
/// with CONTACT as in `regrasp inspect` (docs/formats.md §2, including "force"). `t` is seconds;
/// joint_path_rad radians (PlanStats); method "" only for a plan whose method is not known (one
/// assembled from LCM messages, bus/plan_messages.h).
std::string PlanJson(const planner::Plan& plan);

/// The `regrasp plan --json` summary, pretty-printed with 2 spaces, ending in a newline:
///   {"format": "regrasp.plan-summary/1", "scene", "status", "message", "stats",
///    "path_cfs": [cf string per path node], "samples": number of trajectory samples}.
std::string PlanSummaryJson(const planner::Plan& plan);

/// trajectory.csv: a header row, then one row per trajectory sample:
///   t, q0_rad .. q{n-1}_rad, x, y, theta_rad, then one force column per distinct contact
///   appearing anywhere in the trajectory.
/// A force column is named f_P<hand_polygon>_<kind>_<object feature>_<hand feature>, e.g.
/// `f_P0_ve_v1_e2` (vertex_edge: object vertex 1 on hand edge 2 of the palm) or `f_P1_ev_e3_v1`
/// (edge_vertex: hand vertex 1 of polygon 1 on object edge 3). Columns are sorted by
/// (hand_polygon, kind with vertex_edge first, object_feature, hand_feature); a contact absent from
/// a sample has force 0 there. t is seconds, joints and theta radians (theta wrapped to (-pi, pi]),
/// numbers printed with %.17g. Lines end in "\n". A plan without samples gives the header only:
/// `t,q0_rad,..,q{n-1}_rad,x,y,theta_rad` with n = `joints` (the scene's hand), so the columns
/// are the same whatever the status; `t,x,y,theta_rad` when `joints` is not given. With
/// samples, `joints` (when given) must be their joint count (InternalError otherwise).
/// The scene keys a plan's `stats.overrides` may name, in their order (planner::PlannerOverride).
inline constexpr std::string_view kOverrideKeys[] = {"spokes", "step_deg", "min_step_deg",
                                                     "max_nodes", "joint_speed_deg_s"};
/// `key` is one of kOverrideKeys.
bool IsOverrideKey(std::string_view key);

/// The stats.overrides of a plan.json text (empty when it has none), read as ParsePlanJson reads
/// them, without the rest of the plan. Throws InputError "<source>: ..." for a text that is not
/// a JSON object with `stats`, or bad overrides.
std::vector<planner::PlannerOverride> ReadPlanOverrides(std::string_view text,
                                                        std::string_view source);
/// For messages: "spokes 8, time_limit_s none", or "none" when empty.
std::string OverridesText(const std::vector<planner::PlannerOverride>& overrides);

std::string TrajectoryCsv(const planner::Plan& plan,
                          std::optional<std::size_t> joints = std::nullopt);

/// Writes `out_dir/plan.json` (PlanJson) and `out_dir/trajectory.csv` (TrajectoryCsv), creating
/// out_dir and its parents when needed. Each file is written to a temporary file in out_dir and
/// then renamed over its target, so a reader never sees a half-written file and a failed write
/// leaves the previous files in place. Nothing else in out_dir is created or changed
/// (a temporary file is removed again when its write fails).
/// Stale temporaries in out_dir (base::RemoveStaleTemporaries: those of writers that no longer
/// run) are removed first. Nothing is written through a symbolic link (base/files.h): out_dir,
/// plan.json or trajectory.csv being one is refused.
/// Throws InputError naming the directory or file and the operating system's reason, e.g.
///   "--out out/x: cannot create directory: Permission denied"
///   "--out out/x: exists and is not a directory"
///   "--out out/x: is a symbolic link; refusing to write through it"
///   "out/x/plan.json: cannot write: No space left on device"
///   "out/x/plan.json: is a symbolic link; refusing to write through it".
/// `joints`: the hand's joint count, for the header of a plan without samples (TrajectoryCsv).
void WritePlanFiles(const planner::Plan& plan, const std::filesystem::path& out_dir,
                    std::optional<std::size_t> joints = std::nullopt);

/// Reads a `regrasp.plan/1` document (PlanJson's layout) back into a Plan for `scene`, every
/// key PlanJson writes; keys it does not write are ignored. Two keys came later within
/// regrasp.plan/1 and may be missing, so that files written before them still read:
/// stats.joint_path_rad (then computed from the trajectory, as the planner does) and
/// stats.method (then "", not recorded); when present they are checked (a number >= 0; "thesis",
/// "contact" or ""). Numbers parse to the very doubles
/// PlanJson printed (it prints text that round-trips), so PlanJson of the result is the same text
/// again. Joints are radians (`joints_rad`), the object angle is the written `theta_rad` (wrapped
/// to (-pi, pi]); a contact's `gap` is not in the file and reads as 0.
/// The plan must be for `scene`: its `scene` is scene.name, every sample has one angle per joint
/// of scene.hand and every contact's hand_polygon is one of the hand's polygons. `source` names
/// the document in messages.
/// Throws InputError, one line "<source>: <key path>: <what>, got <value as JSON>":
///   out/plan.json: not a regrasp plan (not JSON: parse error at line 1, column 1: ...)
///   out/plan.json: format: expected "regrasp.plan/1", got "regrasp.inspect/1"
///   out/plan.json: scene: expected "square-0-to-1" (the scene replayed in), got "heptagon-1-to-2"
///   out/plan.json: trajectory[12].object.x: missing
///   out/plan.json: trajectory[12].joints_rad: expected 2 angles (one per joint of the hand),
///     got 3: [...]
///   out/plan.json: trajectory[3].joints_rad[1]: expected a finite number, got "1.5"
/// for: not JSON, not an object, another format, another scene, a missing key, a value of the
/// wrong type or out of its domain (status, method, contact kind, negative counts, lengths or
/// features, a hand polygon the hand does not have), a wrong joint count, a contact listed twice
/// in one sample, a path or trajectory in a plan that is not `found`, or a `found` plan without
/// samples.
planner::Plan ParsePlanJson(std::string_view text, std::string_view source,
                            const planner::Scene& scene);

/// ParsePlanJson of a file (at most 256 MiB); InputError "<path>: cannot read plan file: <reason>"
/// when it cannot be read.
planner::Plan ReadPlanFile(const std::filesystem::path& path, const planner::Scene& scene);

}  // namespace regrasp::formats
