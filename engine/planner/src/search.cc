// The search's two growth loops and its end states (search.h): the thesis' row-by-row growth,
// the contact method's best-first growth, stitching a plan from the two trees, and the found,
// exhausted and budget results.
#include "search.h"

namespace regrasp::planner::detail {

Plan Search::Run() {
  Plan plan;
  plan.scene = scene_.name;
  CfNode start_root, goal_root;
  start_root.state = Root(scene_.start, "start");
  goal_root.state = Root(scene_.goal, "goal");
  for (CfNode* root : {&start_root, &goal_root}) {
    const auto contacts =
        finder_.Find(root->state.X_WO, hand_.PolygonPoses(root->state.joints_rad));
    const Description d = Describe(root->state, contacts);
    root->cf = d.cf;
    root->grasp = d.grasp;
    if (!d.legal) {
      plan.status = PlanStatus::kExhausted;
      plan.message = std::string(root == &start_root ? "start" : "goal") +
                     " grasp is not a legal stable grasp (" +
                     std::string(mechanics::ToString(d.grasp)) + ", " + d.cf.ToString() + ")";
      return Finish(plan, CfTree(start_root, Tolerance()), CfTree(goal_root, Tolerance()));
    }
  }
  if (scene_.planner.method != PlannerMethod::kThesis) {
    for (CfNode* root : {&start_root, &goal_root}) SetTouching(root);
  }
  CfTree trees[2] = {CfTree(start_root, Tolerance()), CfTree(goal_root, Tolerance())};
  if (options_.on_node) {
    options_.on_node(0, trees[0].node(0));
    options_.on_node(1, trees[1].node(0));
  }
  if (scene_.planner.method == PlannerMethod::kThesis) return GrowByRows(std::move(plan), trees);
  return GrowBestFirst(std::move(plan), trees);
}

std::optional<Plan> Search::TryConnect(const Plan& plan_so_far, const CfTree (&trees)[2], int a_id,
                                       int b_id) {
  tried_.insert({a_id, b_id});
  const CfNode& a = trees[0].node(a_id);
  const CfNode& b = trees[1].node(b_id);
  const auto line = Connect(a, b);
  if (!line) {
    ++failed_connections_;
    return std::nullopt;
  }
  if (scene_.planner.method != PlannerMethod::kThesis && b.id != 0 &&
      !GoalMoveReversesFinely(trees[1], b.id)) {
    // Its own move is the first of the goal tree's part a plan plays; it would fail there.
    ++failed_replays_;
    last_replay_failure_ = "goal-tree node " + std::to_string(b.id) +
                           "'s move does not reverse at the replay's resolution";
    return std::nullopt;
  }
  const std::vector<HandObjectState> states = Stitch(trees[0], a.id, *line, trees[1], b.id);
  // Forward validity: the goal tree's segments were grown backward in time; the stitched
  // motion must be what the mechanics do when the fingers are driven forward along it.
  // The start tree's part, root to a, is replayed move by move, each move once (PrefixOf); the
  // rest continues from where that replay got to (the same replay as the whole).
  const PrefixReplay& prefix = PrefixOf(trees[0], a.id);
  ReplayResult replay = prefix.result;
  if (replay.status == ReplayStatus::kReplays) {
    std::vector<HandObjectState> rest = {replay.final_state};
    rest.insert(rest.end(), states.begin() + static_cast<std::ptrdiff_t>(prefix.samples),
                states.end());
    replay = ReplayStates(hand_, finder_, scene_.g_ext_W, rest, PlannerReplayOptions());
    steps_ += replay.steps;
  }
  if (replay.status != ReplayStatus::kReplays) {
    ++failed_replays_;
    last_replay_failure_ = replay.message;
    return std::nullopt;
  }
  std::vector<HandObjectState> plan_states = states;
  if (scene_.planner.method != PlannerMethod::kThesis && options_.shorten) {
    // Plan quality: the shortcut plan, if it has fewer samples and replays forward as a
    // whole (its joint path is never longer: each replaced stretch becomes the straight
    // line between its ends).
    std::vector<HandObjectState> shorter = Shorten(states);
    if (shorter.size() < states.size()) {
      const ReplayResult r =
          ReplayStates(hand_, finder_, scene_.g_ext_W, shorter, PlannerReplayOptions());
      steps_ += r.steps;
      if (r.status == ReplayStatus::kReplays) plan_states = std::move(shorter);
    }
  }
  Plan plan = plan_so_far;
  const std::vector<int> up = trees[0].PathFromRoot(a.id);
  for (int id : up)
    plan.path.push_back(
        {SceneEnd::kStart, id, trees[0].node(id).cf.ToString(), trees[0].node(id).grasp});
  for (int x = b.id; x >= 0; x = trees[1].node(x).parent)
    plan.path.push_back(
        {SceneEnd::kGoal, x, trees[1].node(x).cf.ToString(), trees[1].node(x).grasp});
  plan.trajectory = Sample(plan_states);
  Verify(plan.trajectory, trees[0].node(0).state, trees[1].node(0).state);
  plan.status = PlanStatus::kFound;
  plan.message = "found: the trees meet in " + a.cf.ToString();
  if (failed_connections_ > 0 || failed_replays_ > 0)
    plan.message += " (before: " + std::to_string(failed_connections_) +
                    " straight-line connections through shared CFs failed, " +
                    std::to_string(failed_replays_) + " stitched plans did not replay forward)";
  return Finish(plan, trees[0], trees[1]);
}

// The thesis' growth (§4.5): connect through every CF both trees hold (in the start tree's node
// order), then grow one row of each tree; exhausted when neither adds a node.
Plan Search::GrowByRows(Plan plan, CfTree (&trees)[2]) {
  bool growing[2] = {true, true};
  for (int row = 0;; ++row) {
    std::vector<std::pair<int, int>> pairs;
    for (const CfNode& a : trees[0].nodes())
      for (int b_id : trees[1].Find(a.cf, a.grasp))
        if (!tried_.count({a.id, b_id})) pairs.push_back({a.id, b_id});
    for (const auto& [a_id, b_id] : pairs) {
      if (OutOfTime()) return OutOfTimeBudget(plan, trees[0], trees[1]);
      if (std::optional<Plan> found = TryConnect(plan, trees, a_id, b_id)) return std::move(*found);
    }
    if (!growing[0] && !growing[1]) return Exhausted(std::move(plan), trees);
    for (int t = 0; t < 2; ++t) {
      if (!growing[t]) continue;
      bool added = false;
      for (int id : trees[t].Row(row)) {
        const CfNode parent = trees[t].node(id);
        if (options_.on_expand) options_.on_expand(t, parent);
        for (CfNode& child : Expand(parent)) {
          if (t == 1 && !ReversalReplays(parent, child)) {
            ++irreversible_moves_;
            continue;
          }
          const int added_id = trees[t].Add(std::move(child));
          if (added_id >= 0) {
            added = true;
            if (options_.on_node) options_.on_node(t, trees[t].node(added_id));
          }
          if (trees[t].size() >= scene_.planner.max_nodes)
            return NodeBudget(std::move(plan), trees, t);
        }
        if (OutOfTime()) return OutOfTimeBudget(plan, trees[0], trees[1]);
      }
      growing[t] = added;
    }
  }
}

void Search::OrderChildren(const CfNode& parent, std::vector<CfNode>* children) {
  auto length = [&](const CfNode& c) {
    double sum = 0.0;
    const HandObjectState* prev = &parent.state;
    for (const HandObjectState& s : c.segment) {
      sum += JointDistance(s.joints_rad, prev->joints_rad);
      prev = &s;
    }
    return sum;
  };
  // Secondary keys, for moves of equal length (two spokes that take the same increments): how
  // far the move turns and then shifts the object, which no description changes either.
  auto turn = [&](const CfNode& c) {
    return std::abs(geometry::WrapAngle(c.state.X_WO.angle_rad() - parent.state.X_WO.angle_rad()));
  };
  auto shift = [&](const CfNode& c) {
    return geometry::Distance(c.state.X_WO.translation(), parent.state.X_WO.translation());
  };
  struct Key {
    double length, turn, shift;
    std::size_t index;
  };
  std::vector<Key> keys;
  for (std::size_t i = 0; i < children->size(); ++i) {
    const CfNode& c = (*children)[i];
    keys.push_back({length(c), turn(c), shift(c), i});
  }
  // Sorts [lo, hi) by `value`, then treats values within kMoveLengthTie (relative) of a run's
  // first as one value (they differ by round-off only: the same number of equal increments)
  // and hands each such run to `within`. Every sort is by a plain `<`, a strict weak order.
  using It = std::vector<Key>::iterator;
  auto banded = [](It lo, It hi, double Key::*value, const auto& within) {
    std::stable_sort(lo, hi, [value](const Key& x, const Key& y) { return x.*value < y.*value; });
    for (It run = lo; run != hi;) {
      It end = run + 1;
      while (end != hi &&
             (*end).*value - (*run).*value <= kMoveLengthTie * std::max(1e-300, (*run).*value))
        ++end;
      within(run, end);
      run = end;
    }
  };
  banded(keys.begin(), keys.end(), &Key::length, [&](It lo, It hi) {
    banded(lo, hi, &Key::turn, [](It l, It h) {
      std::stable_sort(l, h, [](const Key& x, const Key& y) { return x.shift < y.shift; });
    });
  });
  std::vector<CfNode> ordered;
  for (const Key& k : keys) ordered.push_back(std::move((*children)[k.index]));
  *children = std::move(ordered);
}

double Search::Separation(const HandObjectState& a, const HandObjectState& b) const {
  const double R = std::max(1.0, finder_.object().BoundingRadius());
  const double dtheta = geometry::WrapAngle(a.X_WO.angle_rad() - b.X_WO.angle_rad());
  const double dp = geometry::Distance(a.X_WO.translation(), b.X_WO.translation()) / R;
  const double dq = JointDistance(a.joints_rad, b.joints_rad);
  return std::sqrt(dtheta * dtheta + dp * dp + dq * dq);
}

// Separations (dimensionless: radians and sizes) closer than this are one value when the
// growth picks the next node to expand; far above round-off (1e-16 relative), far below the
// difference one planner step makes (1.5 deg = 0.026).
constexpr double kSeparationTie = 1e-9;

namespace {

// The contact method's frontier (GrowBestFirst): per node of each tree, its separation from the
// nearest node of the other tree, and whether it has been expanded.
struct Frontier {
  std::vector<double> nearest[2];
  std::vector<bool> expanded[2];

  // Node id of tree t enters: its own separation, and the other tree's nodes' updated.
  template <class Separation>
  void Enter(const CfTree (&trees)[2], int t, int id, const Separation& separation) {
    const CfNode& n = trees[t].node(id);
    double d = std::numeric_limits<double>::infinity();
    for (const CfNode& m : trees[1 - t].nodes()) {
      const double sep = separation(n.state, m.state);
      d = std::min(d, sep);
      auto& other = nearest[1 - t][static_cast<std::size_t>(m.id)];
      other = std::min(other, sep);
    }
    nearest[t].push_back(d);
    expanded[t].push_back(false);
  }

  // The next node to expand, (tree, id), or (-1, -1) when every node is expanded: the smallest
  // separation, then the first node (start tree first, then by id) within a relative
  // kSeparationTie of it — separations that differ only by round-off (a mirrored or rotated
  // description of the same problem) are a tie, broken by the trees' own order.
  std::pair<int, int> Next() const {
    double least = std::numeric_limits<double>::infinity();
    for (int u = 0; u < 2; ++u)
      for (std::size_t k = 0; k < nearest[u].size(); ++k)
        if (!expanded[u][k]) least = std::min(least, nearest[u][k]);
    for (int u = 0; u < 2; ++u)
      for (std::size_t k = 0; k < nearest[u].size(); ++k)
        if (!expanded[u][k] && nearest[u][k] <= least + kSeparationTie * std::max(1.0, least))
          return {u, static_cast<int>(k)};
    return {-1, -1};
  }
};

}  // namespace

// The gates on growing from node id of tree t (counted when closed). A goal-tree move entered
// on its reversal at its own increments; before the tree grows from it, also at the plan's
// replay resolution. One that reverses only coarsely steps over a moment where the object is
// locked and a finger would push into it: every plan through it (its subtree's) would fail its
// replay, so it is not grown from. (Checked here, not on entry: most goal-tree nodes are never
// expanded, and the check costs ten times the coarse one.) Likewise a start-tree node whose
// path from the start grasp does not replay forward at that resolution: every plan through it
// would fail there.
bool Search::MayGrowFrom(const CfTree (&trees)[2], int t, int id) {
  if (t == 1 && id != 0 && !GoalMoveReversesFinely(trees[1], id)) {
    ++irreversible_moves_;
    return false;
  }
  if (t == 0 && id != 0 && PrefixOf(trees[0], id).result.status != ReplayStatus::kReplays) {
    ++unreplayable_moves_;
    return false;
  }
  return true;
}

// The contact method's growth: the trees grow toward each other. The next node expanded (of
// either tree) is the one nearest to the other tree (Separation to its nearest node; the tree
// and id break ties); a node's children are tried for a connection to the other tree's entries
// into the same CF as they enter (the shallowest first). Exhausted when every node of both
// trees has been expanded (or found unable to carry a plan: the gates below).
Plan Search::GrowBestFirst(Plan plan, CfTree (&trees)[2]) {
  Frontier frontier;
  auto separation = [this](const HandObjectState& a, const HandObjectState& b) {
    return Separation(a, b);
  };
  frontier.nearest[0].push_back(std::numeric_limits<double>::infinity());
  frontier.expanded[0].push_back(false);
  frontier.Enter(trees, 1, 0, separation);
  // Connections of a new node of tree t to the other tree's entries into its CF.
  auto connect = [&](int t, int id) -> std::optional<Plan> {
    const CfNode& n = trees[t].node(id);
    std::vector<int> others = trees[1 - t].Find(n.cf, n.grasp);
    std::stable_sort(others.begin(), others.end(), [&](int x, int y) {
      return trees[1 - t].node(x).row < trees[1 - t].node(y).row;
    });
    for (int m : others) {
      const int a_id = t == 0 ? id : m;
      const int b_id = t == 0 ? m : id;
      if (tried_.count({a_id, b_id})) continue;
      if (OutOfTime()) return OutOfTimeBudget(plan, trees[0], trees[1]);
      if (std::optional<Plan> found = TryConnect(plan, trees, a_id, b_id)) return found;
    }
    return std::nullopt;
  };
  if (std::optional<Plan> done = connect(0, 0)) return std::move(*done);
  for (;;) {
    const auto [t, id] = frontier.Next();
    if (t < 0) return Exhausted(std::move(plan), trees);
    frontier.expanded[t][static_cast<std::size_t>(id)] = true;
    const CfNode parent = trees[t].node(id);
    if (!MayGrowFrom(trees, t, id)) {
      if (OutOfTime()) return OutOfTimeBudget(plan, trees[0], trees[1]);
      continue;
    }
    if (options_.on_expand) options_.on_expand(t, parent);
    std::vector<CfNode> children = Expand(parent);
    OrderChildren(parent, &children);
    for (CfNode& child : children) {
      SetTouching(&child);
      if (trees[t].IsDuplicate(child)) continue;
      // The goal tree grows backward in time: a plan plays its moves reversed. A move whose
      // reversal the mechanics do not follow (a push reversed is a retreat nothing follows on
      // a frictionless palm) cannot be on any plan; it is not added.
      if (t == 1 && !ReversalReplays(parent, child)) {
        ++irreversible_moves_;
        continue;
      }
      const int added_id = trees[t].Add(std::move(child));
      REGRASP_DEMAND(added_id >= 0);
      frontier.Enter(trees, t, added_id, separation);
      if (options_.on_node) options_.on_node(t, trees[t].node(added_id));
      if (std::optional<Plan> done = connect(t, added_id)) return std::move(*done);
      if (trees[t].size() >= scene_.planner.max_nodes) return NodeBudget(std::move(plan), trees, t);
    }
    if (OutOfTime()) return OutOfTimeBudget(plan, trees[0], trees[1]);
  }
}

Plan Search::Exhausted(Plan plan, const CfTree (&trees)[2]) const {
  plan.status = PlanStatus::kExhausted;
  plan.message = "exhausted: neither tree can add a node (no plan at this resolution)";
  if (failed_connections_ > 0)
    plan.message += "; " + std::to_string(failed_connections_) +
                    " straight-line connections through shared CFs failed";
  if (failed_replays_ > 0)
    plan.message += "; " + std::to_string(failed_replays_) +
                    " stitched plans did not replay forward (last: " + last_replay_failure_ + ")";
  if (irreversible_moves_ > 0)
    plan.message +=
        "; " + std::to_string(irreversible_moves_) + " goal-tree moves do not replay reversed";
  if (unreplayable_moves_ > 0)
    plan.message +=
        "; " + std::to_string(unreplayable_moves_) + " start-tree paths do not replay forward";
  return Finish(plan, trees[0], trees[1]);
}

Plan Search::NodeBudget(Plan plan, const CfTree (&trees)[2], int t) const {
  plan.status = PlanStatus::kBudget;
  plan.message = std::string("budget: max_nodes ") + std::to_string(scene_.planner.max_nodes) +
                 " reached in the " + (t == 0 ? "start" : "goal") + " tree";
  return Finish(plan, trees[0], trees[1]);
}

Plan Search::OutOfTimeBudget(Plan plan, const CfTree& start, const CfTree& goal) const {
  plan.status = Cancelled() ? PlanStatus::kCancelled : PlanStatus::kBudget;
  plan.message = Cancelled() ? "cancelled"
                             : "budget: time_limit_s " +
                                   std::to_string(scene_.planner.time_limit_s) + " ran out";
  return Finish(plan, start, goal);
}

Plan Search::Finish(Plan plan, const CfTree& start, const CfTree& goal) const {
  plan.stats.nodes_start_tree = start.size();
  plan.stats.nodes_goal_tree = goal.size();
  plan.stats.cf_transitions = plan.path.empty() ? 0 : static_cast<int>(plan.path.size()) - 2;
  plan.stats.steps = steps_;
  plan.stats.method = std::string(ToString(scene_.planner.method));
  for (std::size_t i = 1; i < plan.trajectory.size(); ++i)
    plan.stats.joint_path_rad +=
        JointDistance(plan.trajectory[i].state.joints_rad, plan.trajectory[i - 1].state.joints_rad);
  plan.stats.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
  return plan;
}

}  // namespace regrasp::planner::detail
