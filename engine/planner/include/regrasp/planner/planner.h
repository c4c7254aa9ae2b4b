// The CF-tree planner (thesis ch. 4): two trees grown from the start and the goal grasp until
// they share a contact formation, then stitched into one trajectory. The thesis method grows them
// one row at a time; the contact method grows them toward each other (below).
//
// Expanding a node (§4.4):
//  - force closure: for each of `spokes` joint-velocity directions (cos a_k, sin a_k),
//    a_k = 2 pi k / spokes, in the plane of the first two fingers' joint 0, step the fingers by
//    step_rad, each step a quasi-static increment (mechanics::QuasiStaticStep), until the CF or
//    the grasp condition changes (a child), the motion loses stability or is inadmissible, or a
//    joint limit is met; an illegal step (pose solve failure, penetration deeper than epsilon)
//    is halved, down to min_step_rad (poses by Newton; Ipopt only if ipopt_last_resort);
//  - form closure: the compliant edge search — for each of the first two fingers and both
//    directions, the finger moves by one step while the other is opened by one step and then
//    closed back onto the object (mechanics::CloseFinger), until the CF or grasp changes.
//  A child must be a legal grasp (the program's rejections): at least three contacts, a palm
//  contact, no finger contact within epsilon of a palm contact, form or force closure.
// The contact method (scene.h PlannerMethod::kContact, the default) adds, at every node, in
// force and form closure alike:
//  - contact-constrained moves: the node's touching contacts (and, with four or more, each set
//    less one: a released contact) are kept touching while the family they leave is cut to a
//    curve: by rolling about a palm vertex (its palm x pinned), by sliding at a fixed angle, or
//    by holding moving joints still (one finger moves while the others hold), every combination
//    that leaves one free direction; joints that move no kept contact hold. The curve is followed
//    by continuation on the contact equations (mechanics/contact_family.h) in increments of
//    kFamilyIncrement of a step, each confirmed by the quasi-static step: the move ends where the
//    CF or grasp condition changes, where a contact in the epsilon band comes to touch (landed on
//    exactly), where the mechanics leave the curve (a kept contact releases), and — with four or
//    more kept — where letting go of a further kept contact becomes possible (CfNode::releasable
//    grows: a flat finger's end whose force the others can take over; its release moves start
//    there, e.g. just past a balance angle, docs/physics.md);
//  - a finger that touches nothing is re-closed onto the object (object still);
//  - spokes also along every other joint and joint pair (multi-link fingers).
//  Its nodes are also told apart by their touching and releasable contacts (cf_tree.h), a
//  node's children enter the tree shortest move (joint path) first, so that which of two nearby
//  entries into one CF the tree keeps does not depend on how the problem is described. Its trees
//  grow toward each other: the next node expanded, of either tree, is the one whose
//  configuration is nearest to the other tree's nodes (object rotation in rad, translation over
//  the object's bounding radius and the joint angles in rad, Euclidean); each child that enters
//  is tried at once for a connection with the other tree's entries into its CF (the shallowest
//  first), and a goal-tree child's reversal is replayed only once it is known not to be a
//  duplicate. Its connections halve a piece whose pose solve fails or jumps (down to
//  min_step_rad), and a found plan is shortened: inside each CF a stretch is replaced by the
//  straight joint line between its ends where that line stays in the CF (every state
//  re-solved), kept when the whole shortened plan replays forward.
// Connecting (§4.5): after each row (the contact method: as each node enters), for each CF in
// both trees, the straight joint-space line between the two entry configurations is followed
// quasi-statically; it connects if it stays in that CF and ends at the other tree's
// configuration. The plan is start root -> shared CF
// (start tree) -> shared CF (goal tree) -> goal root, the goal side played in reverse.
// Forward validity (docs/physics.md): frictionless quasi-static motion is NOT reversible in
// general — a push reversed is a retreat that nothing follows on a horizontal palm. So a goal-tree
// move enters the tree only when its reversal replays (planner/replay.h, at the increments it was
// grown with), and a connection is accepted only when the whole stitched plan replays forward
// in ten times finer increments; otherwise the next connection is tried. The contact method
// also grows from (and connects to) a goal-tree node only when its move reverses at that finer
// resolution, and from a start-tree node only when its path from the start grasp replays
// forward at it (each move replayed once, continuing from its parent's replay): a move checked
// only at its own increments can step over a moment where the object is locked and a finger
// would push into it, and every plan through it would fail its replay.
// Ends: `found`; `exhausted` when neither tree can add a node (the contact method: every node
// of both trees has been expanded); `budget` when max_nodes (per
// tree) or time_limit_s runs out. Before a found plan is returned every trajectory sample is
// re-verified (penetration, contacts, at least three, force only on touching contacts,
// equilibrium, joint limits, continuity); a failure there is a bug and throws InternalError.
#pragma once

#include <atomic>
#include <functional>

#include "regrasp/mechanics/lp.h"
#include "regrasp/planner/cf_tree.h"
#include "regrasp/planner/plan.h"
#include "regrasp/planner/scene.h"

namespace regrasp::planner {

struct PlanOptions {
  mechanics::LpBackend lp_backend = mechanics::LpBackend::kAuto;
  /// When false, only max_nodes bounds the search (tests end on node counts, never on time).
  bool use_time_limit = true;
  /// Try Ipopt's pose solve when Newton still fails at the smallest step. Off by default: on
  /// the heptagon it quadruples the planning time (15.4 s against 3.9 s) and yields the same
  /// plan, because a step Newton cannot take at 0.005 deg is a real dead end there.
  bool ipopt_last_resort = false;
  /// The contact method's plan shortening (shortcuts inside each CF, kept when the whole plan
  /// replays); false writes the stitched plan as the trees found it. No effect on the thesis
  /// method, which never shortens.
  bool shorten = true;
  /// Called for every node as it enters a tree (the two roots first), with the tree (0 start,
  /// 1 goal). Used to broadcast the search (bus/plan_messages.h); must not throw.
  std::function<void(int tree, const CfNode& node)> on_node;
  /// Called as a node is expanded (its moves tried), before its children enter: the thesis
  /// method row by row, the contact method in the order its growth picks them. Must not throw.
  std::function<void(int tree, const CfNode& node)> on_expand;
  /// When set and true, the search stops at its next check and ends as `cancelled` (the
  /// daemon's cancel requests and shutdown).
  const std::atomic<bool>* cancel = nullptr;
};

/// Plans the scene. Throws InputError when a grasp cannot be built (as inspect does).
[[nodiscard]] Plan PlanScene(const Scene& scene, const PlanOptions& options = {});

}  // namespace regrasp::planner
