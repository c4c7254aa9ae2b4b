// Reading scene files (docs/formats.md §1, `format: regrasp.scene/1`) into planner::Scene.
//
// Every problem is reported as InputError with one line:
//   "<file>:<line>:<column>: <key.path>: <what is wrong>"
// (line and column 1-based; the key path like `hand.fingers[1].links[0].polygon`). Unknown and
// duplicate keys are errors. Polygons are validated with exact predicates
// (geometry::FindPolygonProblem), and both grasps must be buildable (a finger that cannot reach
// the object is reported at `start` or `goal`).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "regrasp/planner/scene.h"

namespace regrasp::formats {

/// Largest magnitude accepted for any length or coordinate in a scene (scene length unit).
inline constexpr double kMaxSceneCoordinate = 1e6;

/// Reads and validates a scene file. Throws InputError.
planner::Scene LoadSceneFile(const std::filesystem::path& path);

/// Parses and validates scene YAML text; `source_name` stands for the file in messages.
planner::Scene ParseScene(std::string_view yaml_text, std::string_view source_name);

/// The planner method a word names, as the scene key `planner.method` and the `--method` options
/// spell it: "thesis" or "contact" (planner::ToString(PlannerMethod)); nullopt for any other
/// text (case matters). An unknown `planner.method` in a scene file is an InputError like every
/// other bad value: "<file>:<line>:<column>: planner.method: unknown value 'x' (...)".
std::optional<planner::PlannerMethod> ParsePlannerMethod(std::string_view word);

}  // namespace regrasp::formats
