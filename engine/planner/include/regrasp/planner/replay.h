// The replay verifier: a plan is only as good as its forward replay. Driving the fingers from
// each trajectory sample to the next, as a joint controller would, must move the object the way
// the plan says.
//
// ReplayStates() starts from the first state and, for each pair of consecutive samples, moves
// the joints along the straight line between them in `subdivisions` equal increments, each a
// quasi-static increment (mechanics::MoveFingers: the object motion LP, the pose solve, the
// continuity check, halving a failing increment). At every sample it compares the replayed
// configuration with the plan's:
//  - object pose: position within `position_tol` (default kReplayTolerance x R, R the object's
//    bounding radius, at least 1) and angle within position_tol / R. The pose of a quasi-static
//    state is a function of the joints on its branch, so a true plan replays to the pose solve's
//    accuracy (about 1e-10 on the shipped plans); a wrong one is off by far more (the defects
//    found in earlier plans were 0.01 to 1 length units);
//  - contacts: the same feature pairs, among those touching within epsilon / 2 in either
//    configuration (a pair between epsilon / 2 and epsilon in both is not compared: it is
//    entering or leaving the band, and which increment sees it is a matter of resolution);
//  - grasp condition: the same (form closure, force closure).
// The replay goes on from the replayed configuration, not the plan's. It stops at the first
// sample that does not reproduce or where the motion cannot go on (it loses stability, is
// inadmissible, or the pose jumps).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "regrasp/contact/contact_finder.h"
#include "regrasp/geometry/hand.h"
#include "regrasp/mechanics/grasp.h"
#include "regrasp/mechanics/lp.h"
#include "regrasp/planner/plan.h"
#include "regrasp/planner/scene.h"

namespace regrasp::planner {

/// Default replay tolerance, relative to the object's size (position) or in radians (angle).
inline constexpr double kReplayTolerance = 1e-4;

struct ReplayOptions {
  /// Increments per trajectory interval (the plan's steps are this many times coarser).
  int subdivisions = 10;
  /// Allowed object position error (scene length unit); <= 0: kReplayTolerance x R.
  double position_tol = 0.0;
  /// The increments' LP backend and whether a pose Newton cannot solve goes to Ipopt (the
  /// planner replays as it plans: kAuto, Newton only; `regrasp replay` allows Ipopt).
  mechanics::LpBackend lp_backend = mechanics::LpBackend::kAuto;
  bool allow_ipopt = true;
  /// Compare the grasp condition at every sample (true) or at the last one only (false: pose
  /// and touching contacts are still compared at every sample). The planner's check of a
  /// goal-tree move, whose every state it has just classified, uses false.
  bool grasp_at_every_sample = true;
};

enum class ReplayStatus {
  /// Every sample reproduced.
  kReplays,
  /// The replayed configuration differs from the plan's at `sample`.
  kDiverges,
  /// The motion toward `sample` stopped (lost stability, inadmissible, pose failure or jump).
  kStalls,
};

/// "replays", "diverges", "stalls".
std::string_view ToString(ReplayStatus status);

struct ReplayResult {
  ReplayStatus status = ReplayStatus::kReplays;
  /// First sample that did not reproduce (-1 when kReplays).
  int sample = -1;
  /// What differed, one line (empty when kReplays).
  std::string message;
  /// Largest object position error (scene length unit) and angle error (rad) over the samples
  /// compared.
  double max_position_error = 0.0;
  double max_angle_error_rad = 0.0;
  /// Quasi-static increments solved.
  long long steps = 0;
  /// The replayed configuration at the last sample reproduced (the first state when none was).
  /// Replaying states[k..] from it continues this replay exactly.
  mechanics::HandObjectState final_state;
};

/// Replays `states` (the first is the starting configuration). `g_ext_W` as in the scene.
[[nodiscard]] ReplayResult ReplayStates(const geometry::Hand& hand,
                                        const contact::ContactFinder& finder,
                                        const geometry::Vec2& g_ext_W,
                                        const std::vector<mechanics::HandObjectState>& states,
                                        const ReplayOptions& options = {});

/// Replays a plan's trajectory for its scene (`regrasp replay`). A plan with no trajectory
/// replays trivially.
[[nodiscard]] ReplayResult ReplayPlan(const Scene& scene, const Plan& plan,
                                      const ReplayOptions& options = {});

}  // namespace regrasp::planner
