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
#include <span>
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

/// A planner setting given on the command line in place of the scene key `planner.<key>`
/// (docs/formats.md §6), e.g. {"max_nodes", "--max-nodes", "50"}.
struct PlannerFlag {
  /// The scene key it replaces, one of kPlannerFlagNames: spokes, step_deg, min_step_deg,
  /// max_nodes, time_limit_s or joint_speed_deg_s (`--method` has its own option check).
  std::string key;
  /// The option that gave it, which names it in messages ("--max-nodes").
  std::string flag;
  /// The option's text, read exactly as the scene reader reads the key's value.
  std::string value;

  friend bool operator==(const PlannerFlag&, const PlannerFlag&) = default;
};

/// The command-line option of each scene key a PlannerFlag may replace, in the keys' order.
struct PlannerFlagName {
  std::string_view key;
  std::string_view flag;
};
inline constexpr PlannerFlagName kPlannerFlagNames[] = {{"spokes", "--spokes"},
                                                        {"step_deg", "--step-deg"},
                                                        {"min_step_deg", "--min-step-deg"},
                                                        {"max_nodes", "--max-nodes"},
                                                        {"time_limit_s", "--time-limit"},
                                                        {"joint_speed_deg_s", "--joint-speed"}};

/// `options` (a scene's planner settings) with `flags` applied in order, each value checked
/// by the scene reader's own rules for its key (the same ranges and wording), and min_step_deg
/// <= step_deg checked again on the result. Throws InputError "<flag>: <what is wrong>", e.g.
/// "--max-nodes: must be an integer in [1, 10000000], got 0"; InternalError for a key that is
/// not one of the above.
planner::PlannerOptions OverridePlannerOptions(planner::PlannerOptions options,
                                               std::span<const PlannerFlag> flags);

}  // namespace regrasp::formats
