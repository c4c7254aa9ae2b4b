// Quasi-static pose solve (thesis §3.5): given new joint angles, the object pose.
//
// Two solvers behind one problem description:
//  kNewton  the thesis' method: each maintained contact gives one contact geometric equation,
//           gap_i(x, y, theta) = 0 (the contacting vertex stays on the edge's line). The
//           Jacobian of the gaps is W^T (wrench.h). With three independent contacts this is the
//           thesis' 3x3 Newton iteration; with more (consistent) or fewer contacts each step is
//           the least-squares step of smallest norm, so directions no contact constrains (a
//           frictionless slide) do not move. Converged when max |gap_i| <= residual_tol.
//           kIllConditioned when three or more contacts leave a direction (nearly) unconstrained
//           (singular value ratio below 1e-9 on the last iteration; the failure the thesis
//           reports in §5.2) and the gaps did not close; kNoConvergence when the contacts
//           cannot all be kept.
//  kIpopt   the object pose as the minimum of its potential energy U = -g_ext . p_WOo under
//           non-penetration gap_j >= 0 for every nearby feature pair j (every object-vertex /
//           hand-edge and hand-vertex / object-edge pair within `search_radius` at the guess
//           whose projection falls on the edge). At the optimum the multipliers balance g_ext,
//           W lambda + g_ext = 0, so they are the contact forces, and the pairs with a positive
//           multiplier are the maintained contacts.
// SolvePose() runs Newton and falls back to Ipopt when Newton fails; PoseResult says which solver
// answered, the residual, and why a solve failed.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "regrasp/contact/contact.h"
#include "regrasp/geometry/hand.h"
#include "regrasp/geometry/polygon.h"
#include "regrasp/geometry/pose2.h"

namespace regrasp::mechanics {

struct PoseProblem {
  /// Not owned; must outlive the solve.
  const geometry::Hand* hand = nullptr;
  const geometry::ConvexPolygon* object = nullptr;
  /// The new joint angles, radians.
  std::vector<double> joints_rad;
  /// Starting guess (usually the previous pose).
  geometry::Pose2 X_WO_guess;
  /// Contacts to keep (features matter; point, normal and gap are recomputed). Newton needs at
  /// least one.
  std::vector<contact::Contact> maintained;
  /// External force on the object at its centre of gravity, W.
  geometry::Vec2 g_ext_W{0.0, -1.0};
  /// Feature pairs closer than this at the guess enter the Ipopt problem (scene length unit).
  double search_radius = 1.0;
  /// Convergence: largest |gap| of the maintained contacts (scene length unit).
  double residual_tol = 1e-11;
  int max_iterations = 50;
  /// SolvePose: when Newton's pose penetrates a feature it does not keep, try Ipopt (true) or
  /// report kFailed (false: the caller will take a smaller step, as the planner does).
  bool fallback_on_penetration = true;
  /// SolvePose: whether Ipopt may answer at all when Newton fails.
  bool allow_ipopt = true;
};

enum class PoseSolver { kNewton, kIpopt };
enum class PoseStatus { kSolved, kIllConditioned, kNoConvergence, kLostContact, kFailed };

std::string_view ToString(PoseSolver solver);
std::string_view ToString(PoseStatus status);

struct PoseResult {
  PoseStatus status = PoseStatus::kFailed;
  PoseSolver solver = PoseSolver::kNewton;
  geometry::Pose2 X_WO;
  /// Largest |gap| over the maintained contacts (Newton) or largest constraint violation over
  /// all candidate pairs (Ipopt), scene length unit.
  double residual = 0.0;
  int iterations = 0;
  /// Ipopt only: the feature pairs with positive multipliers, with their multipliers (the
  /// contact forces, units of |g_ext|) in `forces`, same order.
  std::vector<contact::Contact> active;
  std::vector<double> forces;
  /// Why the solve failed (empty when kSolved); for a fallback, Newton's reason too.
  std::string message;
};

[[nodiscard]] PoseResult SolvePoseNewton(const PoseProblem& problem);
[[nodiscard]] PoseResult SolvePoseIpopt(const PoseProblem& problem);
/// Newton, and Ipopt when Newton fails or its pose penetrates a feature pair it does not keep
/// (deeper than 1e-9 times the object's size). With four or more maintained contacts that
/// Newton cannot all keep, first Newton on each subset less one contact: of the poses where the
/// dropped contact separates and nothing penetrates, the one nearest X_WO_guess.
[[nodiscard]] PoseResult SolvePose(const PoseProblem& problem);

/// Signed gap of a contact's features at the given poses (positive: apart), and its gradient
/// with respect to the object pose (x, y, theta), which equals the contact's wrench column.
struct ContactGap {
  double gap = 0.0;
  geometry::Vec2 p_WC;
  /// Unit normal into the object, W.
  geometry::Vec2 n_C_W;
};
ContactGap EvaluateGap(const contact::Contact& features, const geometry::ConvexPolygon& object,
                       const geometry::Pose2& X_WO, const geometry::ConvexPolygon& hand_polygon,
                       const geometry::Pose2& X_WH);

}  // namespace regrasp::mechanics
