// The problem a scene file describes (docs/formats.md §1). Definition structs with the thesis'
// defaults; formats/scene_file.h reads them from YAML (degrees there, radians here).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "regrasp/geometry/hand.h"
#include "regrasp/geometry/pose2.h"
#include "regrasp/geometry/vec2.h"
#include "regrasp/mechanics/grasp.h"

namespace regrasp::planner {

/// Which moves the planner grows its trees with (scene key `planner.method`).
enum class PlannerMethod {
  /// The thesis' move set (§4.4: spokes in the first two joints, the compliant edge search;
  /// straight-line connections), with the forward-validity checks: the reproduction of the
  /// thesis and the baseline (`planner.method: thesis`).
  kThesis,
  /// The default: the thesis' moves plus contact-constrained moves (rolls and slides that keep
  /// chosen contacts, followed by continuation on the contact constraints,
  /// mechanics/contact_family.h), released contacts, re-closed fingers and spokes in the full
  /// joint space (planner.h). It finds what the thesis method misses (the heptagon's roll, most
  /// of the feasibility corpus' reachable pairs) at several times the cost per node (README
  /// "Planner methods").
  kContact,
};

/// "thesis" or "contact" (docs/formats.md §1).
std::string_view ToString(PlannerMethod method);

/// Planner parameters (scene key `planner`). Defaults are the thesis program's constants, and
/// the contact method.
struct PlannerOptions {
  PlannerMethod method = PlannerMethod::kContact;
  /// Joint-velocity directions tried around the unit circle (thesis SPOKES).
  int spokes = 12;
  /// Distance under which two features are in contact (thesis EPSILON), scene length unit.
  double contact_epsilon = 0.05;
  /// Joint increment while exploring, radians.
  double step_rad = geometry::DegToRad(1.5);
  /// Halving of an illegal increment stops below this, radians (thesis LDIFF).
  double min_step_rad = geometry::DegToRad(0.005);
  /// Node budget per tree.
  int max_nodes = 20000;
  /// Wall-clock budget, seconds.
  double time_limit_s = 30.0;
  /// Joint speed for the output trajectory's time axis, radians per second.
  double joint_speed_rad_s = geometry::DegToRad(10.0);
};

struct Scene {
  /// Plain file name [A-Za-z0-9._-]+, used in output and channel names.
  std::string name = "scene";
  std::string description;
  /// External force on the object at its centre of gravity, world frame (g_ext).
  geometry::Vec2 g_ext_W{0.0, -1.0};
  geometry::HandDef hand = geometry::ThesisHand();
  /// Object outline in O (origin at the centre of gravity), CCW, convex.
  std::vector<geometry::Vec2> object;
  mechanics::GraspDef start{1, 0.0};
  mechanics::GraspDef goal{2, 0.0};
  PlannerOptions planner;
};

/// The two ends of a reconfiguration: the scene's start grasp (the root of the start tree) and
/// its goal grasp (the root of the goal tree).
enum class SceneEnd { kStart, kGoal };

/// "start", "goal".
std::string_view ToString(SceneEnd end);
/// The end ToString names `name`; nullopt for any other text.
std::optional<SceneEnd> ParseSceneEnd(std::string_view name);
/// The scene's grasp at `end`.
const mechanics::GraspDef& GraspAt(const Scene& scene, SceneEnd end);

}  // namespace regrasp::planner
