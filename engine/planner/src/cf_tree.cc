#include "regrasp/planner/cf_tree.h"

#include <algorithm>
#include <cmath>

#include "regrasp/base/check.h"

namespace regrasp::planner {

std::string CfTree::Key(const contact::ContactFormation& cf, mechanics::GraspCondition grasp) {
  return std::string(mechanics::ToString(grasp)) + "|" + cf.ToString();
}

CfTree::CfTree(CfNode root, Tolerance tolerance) : tolerance_(tolerance) {
  REGRASP_DEMAND(tolerance.joint_tol_rad >= 0.0 && tolerance.position_tol >= 0.0);
  root.id = 0;
  root.parent = -1;
  root.row = 0;
  index_[Key(root.cf, root.grasp)].push_back(0);
  nodes_.push_back(std::move(root));
}

const std::vector<int>& CfTree::Find(const contact::ContactFormation& cf,
                                     mechanics::GraspCondition grasp) const {
  static const std::vector<int> kNone;
  const auto it = index_.find(Key(cf, grasp));
  return it == index_.end() ? kNone : it->second;
}

bool CfTree::IsDuplicate(const CfNode& node) const {
  for (int id : Find(node.cf, node.grasp)) {
    const CfNode& other = nodes_[static_cast<std::size_t>(id)];
    if (other.touching != node.touching || other.releasable != node.releasable) continue;
    const mechanics::HandObjectState& s = other.state;
    bool near = geometry::Distance(s.X_WO.translation(), node.state.X_WO.translation()) <=
                    tolerance_.position_tol &&
                std::abs(geometry::WrapAngle(s.X_WO.angle_rad() - node.state.X_WO.angle_rad())) <=
                    tolerance_.joint_tol_rad;
    for (std::size_t k = 0; near && k < s.joints_rad.size(); ++k)
      near = std::abs(s.joints_rad[k] - node.state.joints_rad[k]) <= tolerance_.joint_tol_rad;
    if (near) return true;
  }
  return false;
}

int CfTree::Add(CfNode node) {
  REGRASP_DEMAND(0 <= node.parent && node.parent < size());
  if (IsDuplicate(node)) return -1;
  node.id = size();
  node.row = nodes_[static_cast<std::size_t>(node.parent)].row + 1;
  index_[Key(node.cf, node.grasp)].push_back(node.id);
  nodes_.push_back(std::move(node));
  return nodes_.back().id;
}

std::vector<int> CfTree::Row(int row) const {
  std::vector<int> ids;
  for (const CfNode& n : nodes_)
    if (n.row == row) ids.push_back(n.id);
  return ids;
}

std::vector<int> CfTree::PathFromRoot(int id) const {
  std::vector<int> path;
  for (int at = id; at >= 0; at = node(at).parent) path.push_back(at);
  std::reverse(path.begin(), path.end());
  return path;
}

std::vector<mechanics::HandObjectState> StatesFromRoot(const CfTree& tree, int id) {
  std::vector<mechanics::HandObjectState> states = {tree.node(0).state};
  for (int x : tree.PathFromRoot(id)) {
    if (x == 0) continue;
    const auto& seg = tree.node(x).segment;
    states.insert(states.end(), seg.begin(), seg.end());
  }
  return states;
}

std::vector<mechanics::HandObjectState> ReversedMove(
    const CfNode& child, const mechanics::HandObjectState& parent_state) {
  REGRASP_DEMAND(!child.segment.empty());
  std::vector<mechanics::HandObjectState> states(child.segment.rbegin() + 1, child.segment.rend());
  states.push_back(parent_state);
  return states;
}

std::vector<mechanics::HandObjectState> Stitch(const CfTree& start, int a,
                                               const std::vector<mechanics::HandObjectState>& line,
                                               const CfTree& goal, int b) {
  std::vector<mechanics::HandObjectState> states = StatesFromRoot(start, a);
  states.insert(states.end(), line.begin(), line.end());
  for (int x = b; x != 0; x = goal.node(x).parent) {
    const auto back = ReversedMove(goal.node(x), goal.node(goal.node(x).parent).state);
    states.insert(states.end(), back.begin(), back.end());
  }
  return states;
}

}  // namespace regrasp::planner
