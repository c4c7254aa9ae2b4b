// A plan (docs/formats.md §3): the path of CF nodes from the start grasp to the goal grasp and the
// trajectory a finger controller is fed — every sample a quasi-static equilibrium the mechanics
// actually solved, with its contacts and balancing forces.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "regrasp/contact/contact.h"
#include "regrasp/mechanics/grasp.h"
#include "regrasp/mechanics/grasp_condition.h"
#include "regrasp/planner/scene.h"

namespace regrasp::planner {

enum class PlanStatus {
  /// A plan from start to goal.
  kFound,
  /// Neither tree can add a node: no plan exists at this resolution.
  kExhausted,
  /// max_nodes or time_limit_s ran out first.
  kBudget,
  /// The caller cancelled the search (PlanOptions::cancel: the daemon's cancel requests and
  /// shutdown, SIGINT).
  kCancelled,
};

/// "found", "exhausted", "budget", "cancelled".
std::string_view ToString(PlanStatus status);
/// The status ToString names `name`; nullopt for any other text.
std::optional<PlanStatus> ParsePlanStatus(std::string_view name);

/// One sample of the trajectory.
struct TrajectorySample {
  /// Seconds from the start at the scene's joint speed: t advances by max_k |dq_k| / speed.
  double t_s = 0.0;
  mechanics::HandObjectState state;
  /// Form or force closure (a stable grasp: mechanics/grasp_condition.h).
  mechanics::GraspCondition grasp = mechanics::GraspCondition::kUnstable;
  std::vector<contact::Contact> contacts;
  /// Force magnitude per contact (units of |g_ext|), balancing g_ext.
  std::vector<double> forces;
};

/// One CF node on the path.
struct PathNode {
  /// The tree the node belongs to: the one grown from the start or from the goal grasp.
  SceneEnd tree = SceneEnd::kStart;
  /// Node id in that tree.
  int node = 0;
  /// ContactFormation::ToString().
  std::string cf;
  mechanics::GraspCondition grasp = mechanics::GraspCondition::kUnstable;
};

/// A planner setting given on the command line in place of the scene's (`regrasp plan --spokes`
/// and friends, docs/formats.md §3 `stats.overrides`): the scene key (`spokes`, `step_deg`,
/// `min_step_deg`, `max_nodes`, `joint_speed_deg_s`) and the value the search ran with, in the
/// key's unit (degrees for the `_deg` keys). The wall-clock budget is not one: like wall_time_s
/// it belongs to the machine.
struct PlannerOverride {
  std::string key;
  double value = 0.0;

  friend bool operator==(const PlannerOverride&, const PlannerOverride&) = default;
};

struct PlanStats {
  int nodes_start_tree = 0;
  int nodes_goal_tree = 0;
  /// CF changes along the path when found: path length - 2 (the shared CF is listed once per
  /// tree).
  int cf_transitions = 0;
  /// Quasi-static increments solved while searching.
  long long steps = 0;
  double wall_time_s = 0.0;
  /// Joint-space length of the trajectory when found: sum over samples of the Euclidean norm of
  /// the joint change, radians. 0 otherwise.
  double joint_path_rad = 0.0;
  /// The planner method that ran: "thesis" or "contact" (scene.h PlannerMethod).
  std::string method = "thesis";
  /// The settings given on the command line in place of the scene's, in the order of the scene
  /// keys (docs/formats.md §1); empty when none was (then plan.json has no `overrides` key).
  std::vector<PlannerOverride> overrides{};
};

struct Plan {
  std::string scene;
  PlanStatus status = PlanStatus::kExhausted;
  /// Why the search ended, one line (e.g. "budget: max_nodes 20000 reached in the start tree").
  std::string message;
  PlanStats stats;
  /// Empty unless kFound.
  std::vector<PathNode> path;
  /// Empty unless kFound. First sample: the start grasp; last: the goal grasp.
  std::vector<TrajectorySample> trajectory;
};

}  // namespace regrasp::planner
