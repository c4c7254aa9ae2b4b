// Quasi-static finger motion (thesis §3.5-3.6): move the fingers from a configuration toward
// target joint angles in small increments. Each increment:
//   1. find the contacts (contact::ContactFinder) at the current configuration;
//   2. solve the object motion LP (object_motion.h) for the increment's joint velocity: stop if
//      the motion loses stability or is kinematically inadmissible. The LP is gap-aware: each
//      contact's normal velocity is (J_n dq)_i - gap_i, so a contact in the epsilon band that is
//      still apart resists only once the increment has closed its gap;
//   3. solve the object pose at the new joint angles keeping the LP's maintained contacts
//      (pose_solve.h: Newton for three, Ipopt otherwise or when Newton fails); when that solve
//      fails, once more keeping every contact touching at the start as well (the LP judges
//      tightness to first order; a finger lying flat on an edge — two contacts with one
//      normal — can hold a contact the LP called slack);
//   4. check continuity: the solved pose change must agree with the first-order prediction
//      (the LP's twist nu, which closes the maintained contacts' gaps) to within 25 % of the
//      predicted motion plus 1e-6 of the object's size, where
//      motion is measured as |(dx, dy)| + R |dtheta| (R the object's bounding radius). The
//      error of a true step is second order in the increment, so a smaller increment passes;
//      a pose from another root of the contact equations (a jump across a balance point)
//      does not, at any increment;
//   5. check the new configuration: no penetration deeper than contact epsilon, every
//      maintained contact still within epsilon, joint limits held. A maintained contact whose
//      vertex has slid past the end of its edge (the contact finder no longer lists it) goes on
//      at that corner as the other polygon's vertex on the other polygon's edge there (thesis
//      §3.3's point-to-point case, met in motion): among the contacts of the other kind
//      between the same two polygons within epsilon of its point, the one whose normal is
//      nearest its own (no switch when the best two are within a cosine of 1e-6 of each
//      other). The pose is solved again keeping the switched contacts and must pass steps 4
//      and 5 itself.
// The result is the last configuration that passed, with why the motion stopped.
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "regrasp/contact/contact_finder.h"
#include "regrasp/geometry/hand.h"
#include "regrasp/mechanics/grasp.h"
#include "regrasp/mechanics/lp.h"
#include "regrasp/mechanics/pose_solve.h"

namespace regrasp::mechanics {

struct MotionOptions {
  /// Largest joint increment per step (any joint), radians.
  double max_increment_rad = geometry::DegToRad(0.1);
  LpBackend lp_backend = LpBackend::kClp;
  /// Whether the pose solve may fall back to Ipopt when Newton fails (pose_solve.h).
  bool allow_ipopt = true;
  /// Upper bound on the number of increments (a bug guard; the motion needs
  /// max |target - start| / max_increment_rad of them).
  int max_steps = 1000000;
};

enum class MotionOutcome {
  /// The target joint angles were reached.
  kReached,
  /// The object motion LP was infeasible: no non-negative forces balance g_ext.
  kLostStability,
  /// The LP was unbounded: the fingers would have to penetrate (form closure squeezed).
  kInadmissible,
  /// The pose solve failed (or found the object no longer held), or its answer penetrated or
  /// lost a maintained contact.
  kPoseFailed,
  /// The target lies outside the joint limits.
  kJointLimit,
  /// The solved pose is not where the first-order motion leads (step 4): a smaller increment
  /// may pass; if none does, the object would jump (it passes an unstable pose).
  kDiscontinuous,
};

std::string_view ToString(MotionOutcome outcome);

struct MotionResult {
  MotionOutcome outcome = MotionOutcome::kReached;
  /// The last configuration that passed every check.
  HandObjectState state;
  /// Increments taken successfully.
  int steps = 0;
  /// Which pose solver answered each step (counts).
  int newton_solves = 0;
  int ipopt_solves = 0;
  /// Largest pose-solve residual seen (scene length unit).
  double max_residual = 0.0;
  /// Why the motion stopped early (empty when kReached).
  std::string message;
};

/// One increment from `from` to joint angles `q_next` (steps 1-4 above). outcome kReached means
/// the step was accepted; any other outcome leaves `state` = `from`.
struct StepResult {
  MotionOutcome outcome = MotionOutcome::kReached;
  HandObjectState state;
  /// Contacts at the new state (when accepted).
  std::vector<contact::Contact> contacts;
  PoseSolver solver = PoseSolver::kNewton;
  double residual = 0.0;
  std::string message;
};
struct StepOptions {
  LpBackend lp_backend = LpBackend::kClp;
  /// See PoseProblem.
  bool fallback_on_penetration = true;
  bool allow_ipopt = true;
  /// The contacts at `from` when the caller already has them (the previous step's
  /// StepResult::contacts); found here when null.
  const std::vector<contact::Contact>* contacts_at_from = nullptr;
};

/// kLostStability and kInadmissible come from the LP (first order, whatever the step size);
/// kPoseFailed — including a pose solve that finds the object no longer held — may succeed with
/// a smaller step.
[[nodiscard]] StepResult QuasiStaticStep(const geometry::Hand& hand,
                                         const contact::ContactFinder& finder,
                                         const geometry::Vec2& g_ext_W, const HandObjectState& from,
                                         std::span<const double> q_next,
                                         const StepOptions& options = {});

/// Moves from `start` toward `target_joints_rad` along the straight joint-space line. An
/// increment whose pose solve fails or leaves the first-order motion (kPoseFailed,
/// kDiscontinuous) is retried as two halves, recursively down to 1/64 of max_increment_rad.
[[nodiscard]] MotionResult MoveFingers(const geometry::Hand& hand,
                                       const contact::ContactFinder& finder,
                                       const geometry::Vec2& g_ext_W, const HandObjectState& start,
                                       std::span<const double> target_joints_rad,
                                       const MotionOptions& options = {});

}  // namespace regrasp::mechanics
