// Output of `regrasp inspect` (formats.md §2): the `regrasp.inspect/1` JSON object and the
// human-readable text. JSON angles are radians (keys end in _rad); numbers print with enough
// digits to round-trip a double, so the same report gives the same bytes.
#pragma once

#include <string>

#include "regrasp/planner/inspect.h"

namespace regrasp::io {

/// The `regrasp.inspect/1` JSON document, pretty-printed, ending in a newline.
std::string InspectJson(const planner::InspectReport& report);

/// A human-readable report (degrees for joints and angles).
std::string InspectText(const planner::InspectReport& report);

/// `regrasp step --json`: {"format": "regrasp.step/1", "scene", "from", "target_joints_rad",
/// "outcome", "message", "steps", "solves": {"newton", "ipopt"}, "max_residual", "final": GRASP}
/// where GRASP is an inspect grasp object (formats.md §2).
std::string StepJson(const planner::StepReport& report);
std::string StepText(const planner::StepReport& report);

}  // namespace regrasp::io
