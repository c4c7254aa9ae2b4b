// Output of `regrasp inspect` (docs/formats.md §2): the `regrasp.inspect/1` JSON object and the
// human-readable text; likewise for `regrasp step` and `regrasp replay`. JSON angles are radians
// (keys end in _rad) unless a key says _deg; numbers print with enough digits to round-trip a
// double, so the same report gives the same bytes.
#pragma once

#include <string>

#include "regrasp/planner/inspect.h"
#include "regrasp/planner/plan.h"
#include "regrasp/planner/replay.h"

namespace regrasp::formats {

/// The `regrasp.inspect/1` JSON document, pretty-printed, ending in a newline.
std::string InspectJson(const planner::InspectReport& report);

/// A human-readable report (degrees for joints and angles).
std::string InspectText(const planner::InspectReport& report);

/// `regrasp step --json`: {"format": "regrasp.step/1", "scene", "from", "target_joints_rad",
/// "outcome", "message", "steps", "solves": {"newton", "ipopt"}, "max_residual", "final": GRASP}
/// where GRASP is an inspect grasp object (docs/formats.md §2).
std::string StepJson(const planner::StepReport& report);
std::string StepText(const planner::StepReport& report);

/// `regrasp replay --json`, the replay `result` of `plan` (planner::ReplayPlan), pretty-printed,
/// ending in a newline:
///   {"format": "regrasp.replay/1", "scene", "plan_status": the plan's status,
///    "status": "replays" | "diverges" | "stalls", "sample": the first failing sample or null,
///    "message", "samples": trajectory samples, "steps": quasi-static increments solved,
///    "max_position_error" (scene length unit), "max_angle_error_deg"}.
/// "message" is what differed, without the replay's "sample K: " prefix ("" when it replays); a
/// plan that is not found has nothing to replay: "status": "replays", "samples": 0 and the
/// message "nothing to replay: the plan is <status> (no trajectory)".
std::string ReplayJson(const planner::Plan& plan, const planner::ReplayResult& result);
/// One line:
///   "replays: 41 samples, 400 increments, largest position error 1.2e-07, angle error 3e-06 deg"
///   "diverges at sample 5: the object reaches (...) where the plan has (...)"
///   "stalls at sample 5: the motion from sample 4 stops (lost_stability): ..."
///   "nothing to replay: the plan is exhausted (no trajectory)"
/// Errors are printed with 3 significant digits.
std::string ReplayText(const planner::Plan& plan, const planner::ReplayResult& result);

/// What `regrasp request --json` reports of one request's final status (docs/formats.md §8).
struct RequestSummary {
  std::string request_id;
  /// The request state's name ("found", "exhausted", "budget", "error", "cancelled", ...).
  std::string status;
  int nodes_start_tree = 0;
  int nodes_goal_tree = 0;
  int cf_transitions = 0;
  /// plan_node_t messages received on the channel while waiting.
  int node_messages = 0;
};

/// The `regrasp.request-summary/1` JSON object on one line, ending in a newline; the strings
/// JSON-escaped (a request id may hold any text).
std::string RequestSummaryJson(const RequestSummary& summary);

}  // namespace regrasp::formats
