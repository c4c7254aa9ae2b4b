// `regrasp inspect`: the start and goal grasps of a scene with their contacts, contact formation
// and grasp condition (docs/formats.md §2).
#pragma once

#include <string>
#include <vector>

#include "regrasp/contact/contact.h"
#include "regrasp/contact/contact_finder.h"
#include "regrasp/contact/contact_formation.h"
#include "regrasp/geometry/hand.h"
#include "regrasp/mechanics/grasp.h"
#include "regrasp/mechanics/grasp_condition.h"
#include "regrasp/mechanics/quasi_static.h"
#include "regrasp/planner/scene.h"

namespace regrasp::planner {

/// One configuration as reported to a user.
struct GraspReport {
  mechanics::HandObjectState state;
  std::vector<contact::Contact> contacts;
  /// Force magnitude per contact (same order), units of |g_ext|: the minimum-norm non-negative
  /// balance of g_ext by the touching contacts (contact::Touching; a contact inside epsilon but
  /// apart carries 0) (mechanics/contact_forces.h); all zero when no balance exists.
  std::vector<double> forces;
  contact::ContactFormation cf;
  /// The grasp condition of the touching contacts (mechanics/grasp_condition.h).
  mechanics::GraspCondition grasp = mechanics::GraspCondition::kUnstable;
  /// Deepest hand/object overlap, >= 0 (scene length unit).
  double max_penetration = 0.0;
};

struct InspectReport {
  std::string scene;
  GraspReport start;
  GraspReport goal;
};

/// Builds both grasps. Throws InputError (naming `start` or `goal`) when a grasp cannot be
/// built, e.g. a finger cannot reach the object.
InspectReport InspectScene(const Scene& scene);

/// InspectScene for callers to whom a grasp that cannot be built is an expected outcome (the
/// random scene generator's draws): `problem` is InspectScene's error text (empty when both
/// grasps were built), `report` holds the grasps built.
struct InspectAttempt {
  InspectReport report;
  std::string problem;
  bool ok() const { return problem.empty(); }
};
[[nodiscard]] InspectAttempt TryInspectScene(const Scene& scene);

/// Contacts, CF, grasp condition, balancing forces and penetration of one configuration.
GraspReport DescribeState(const geometry::Hand& hand, const contact::ContactFinder& finder,
                          const geometry::Vec2& g_ext_W, const mechanics::HandObjectState& state);

/// `regrasp step`: from the scene's `start` or `goal` grasp, move the fingers quasi-statically
/// toward target joint angles (mechanics/quasi_static.h).
struct StepReport {
  std::string scene;
  /// The grasp the motion began from.
  SceneEnd from = SceneEnd::kStart;
  std::vector<double> target_joints_rad;
  /// How the motion ended (reached, lost stability, ...: mechanics/quasi_static.h).
  mechanics::MotionOutcome outcome = mechanics::MotionOutcome::kReached;
  std::string message;
  int steps = 0;
  int newton_solves = 0;
  int ipopt_solves = 0;
  double max_residual = 0.0;
  /// The last configuration that passed every check.
  GraspReport final;
};

/// StepScene's largest joint increment: in (0, kMaxStepIncrementDeg] degrees.
inline constexpr double kMaxStepIncrementDeg = 10.0;

/// Why `target_joints_rad` is not a target for `hand`: "expected N angles (one per joint), got
/// M" or "joint k = X deg is outside its limits [lo, hi]" (degrees); empty when it is one.
std::string StepTargetProblem(const geometry::Hand& hand,
                              const std::vector<double>& target_joints_rad);

/// Throws InputError ("StepScene: ...") for an increment outside (0,
/// kMaxStepIncrementDeg] degrees, a target StepTargetProblem refuses, or a grasp that cannot be
/// built (naming it).
StepReport StepScene(const Scene& scene, SceneEnd from,
                     const std::vector<double>& target_joints_rad, double max_increment_rad);

}  // namespace regrasp::planner
