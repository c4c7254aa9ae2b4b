// CF trees (thesis §4.4-4.5). A node is a contact formation entered at a configuration; a child
// is added where a motion from its parent reached a new CF or moved between form and force
// closure. Nodes live in a vector and refer to their parent by index.
//
// Duplicate detection (the thesis program's checks against parent, ancestors and siblings,
// made tree-wide): a node is a duplicate when the tree already holds the same (CF, grasp
// condition, touching and releasable contacts) at about the same configuration — every joint
// within `joint_tol_rad` and the object within `position_tol` and `joint_tol_rad` of rotation.
// The same CF entered far from its earlier entries is kept (a CF region can be entered at
// several places): the tree keeps the entry added first (breadth-first growth: the shallowest).
#pragma once

#include <string>
#include <unordered_map>
#include <vector>

#include "regrasp/contact/contact_formation.h"
#include "regrasp/mechanics/grasp.h"
#include "regrasp/mechanics/grasp_condition.h"

namespace regrasp::planner {

struct CfNode {
  int id = 0;
  /// Index of the parent node, -1 for the root.
  int parent = -1;
  /// Depth in the tree (the thesis method's breadth-first row): root 0, its children 1, ...
  int row = 0;
  contact::ContactFormation cf;
  mechanics::GraspCondition grasp = mechanics::GraspCondition::kUnstable;
  /// The configuration where the node's CF was entered.
  mechanics::HandObjectState state;
  /// How it was reached: "root", "spoke K" (joint-velocity direction K), or
  /// "edge F+" / "edge F-" (compliant edge search pushing with finger F).
  std::string move = "root";
  /// The quasi-static states from the parent's state (excluded) to this node's (included).
  std::vector<mechanics::HandObjectState> segment;
  /// The features of the contacts touching at `state` (contact::Touching), sorted; empty when
  /// the planner does not distinguish them (the thesis method). Part of the duplicate test.
  std::vector<contact::FeatureKey> touching;
  /// Of `touching`, the contacts the grasp could let go of and stay stable (with four or more
  /// touching: the grasp of the others is not unstable), sorted; empty for the thesis method.
  /// Part of the duplicate test: a family that keeps a finger flat reaches a new node where
  /// letting go of one end becomes possible.
  std::vector<contact::FeatureKey> releasable;
};

class CfTree {
 public:
  struct Tolerance {
    double joint_tol_rad = 0.0;
    double position_tol = 0.0;
  };
  CfTree(CfNode root, Tolerance tolerance);

  int size() const { return static_cast<int>(nodes_.size()); }
  const CfNode& node(int id) const { return nodes_.at(static_cast<std::size_t>(id)); }
  const std::vector<CfNode>& nodes() const { return nodes_; }

  /// The nodes holding (cf, grasp), in the order they were added.
  const std::vector<int>& Find(const contact::ContactFormation& cf,
                               mechanics::GraspCondition grasp) const;
  /// Whether `node` duplicates one already in the tree (see above).
  bool IsDuplicate(const CfNode& node) const;
  /// Adds `node` under node.parent (id and row are set here) unless it is a duplicate; returns
  /// the new id, or -1.
  int Add(CfNode node);
  /// Ids of the nodes in one row, in the order they were added.
  std::vector<int> Row(int row) const;
  /// Ids from the root to `id`, both included.
  std::vector<int> PathFromRoot(int id) const;

 private:
  static std::string Key(const contact::ContactFormation& cf, mechanics::GraspCondition grasp);
  std::vector<CfNode> nodes_;
  Tolerance tolerance_;
  std::unordered_map<std::string, std::vector<int>> index_;
};

/// The states from the root of `tree` down to node `id`: the root's state, then each node's
/// segment in order (the last is node id's state).
std::vector<mechanics::HandObjectState> StatesFromRoot(const CfTree& tree, int id);

/// A move played backward: `child`'s segment reversed without its last state (child.state, where
/// the reversed move starts), then `parent_state`. `child.segment` must not be empty.
std::vector<mechanics::HandObjectState> ReversedMove(
    const CfNode& child, const mechanics::HandObjectState& parent_state);

/// The states of a plan through a shared CF (thesis §4.5): StatesFromRoot(start, a), the
/// connecting line (its states after a's, ending at b's), then the goal tree's moves from node
/// `b` up to its root, each a ReversedMove (the planner checks that they replay forward). The
/// first state is start's root state and the last goal's root state.
std::vector<mechanics::HandObjectState> Stitch(const CfTree& start, int a,
                                               const std::vector<mechanics::HandObjectState>& line,
                                               const CfTree& goal, int b);

}  // namespace regrasp::planner
