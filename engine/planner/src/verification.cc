// Sampling a path into a trajectory, the self-check of a written plan, and the replays that
// gate what the search keeps: start-tree paths replayed forward, goal-tree moves reversed
// (search.h).
#include "search.h"

namespace regrasp::planner::detail {

std::vector<TrajectorySample> Search::Sample(const std::vector<HandObjectState>& states) const {
  std::vector<TrajectorySample> out;
  double t = 0.0;
  for (std::size_t i = 0; i < states.size(); ++i) {
    if (i > 0) {
      double dq = 0.0;
      for (std::size_t k = 0; k < states[i].joints_rad.size(); ++k)
        dq = std::max(dq, std::abs(states[i].joints_rad[k] - states[i - 1].joints_rad[k]));
      t += dq / scene_.planner.joint_speed_rad_s;
    }
    const GraspReport g = DescribeState(hand_, finder_, scene_.g_ext_W, states[i]);
    TrajectorySample sample;
    sample.t_s = t;
    sample.state = states[i];
    sample.grasp = g.grasp;
    sample.contacts = g.contacts;
    sample.forces = g.forces;
    out.push_back(std::move(sample));
  }
  return out;
}

// The self-check (docs/formats.md §3): a failure is a bug in the planner, never a written plan.
void Search::Verify(const std::vector<TrajectorySample>& trajectory, const HandObjectState& first,
                    const HandObjectState& last) const {
  const double eps = finder_.options().epsilon;
  REGRASP_DEMAND(!trajectory.empty());
  REGRASP_DEMAND(trajectory.front().state.joints_rad == first.joints_rad);
  REGRASP_DEMAND(trajectory.back().state.joints_rad == last.joints_rad);
  for (std::size_t i = 0; i < trajectory.size(); ++i) {
    const TrajectorySample& s = trajectory[i];
    const std::string at = "trajectory sample " + std::to_string(i);
    REGRASP_DEMAND_MSG(hand_.WithinLimits(s.state.joints_rad), at + " leaves the joint limits");
    const auto X_WH = hand_.PolygonPoses(s.state.joints_rad);
    const double pen =
        contact::MaxPenetration(finder_.object(), s.state.X_WO, hand_.polygons(), X_WH);
    REGRASP_DEMAND_MSG(pen <= eps, at + " penetrates by " + std::to_string(pen));
    REGRASP_DEMAND_MSG(s.contacts.size() >= 3, at + " has fewer than three contacts");
    for (std::size_t k = 0; k < s.contacts.size(); ++k) {
      const contact::Contact& c = s.contacts[k];
      REGRASP_DEMAND_MSG(std::abs(c.gap) < eps, at + " has a contact beyond epsilon");
      REGRASP_DEMAND_MSG(
          s.forces[k] == 0.0 || contact::Touching(c, finder_.object().BoundingRadius()),
          at + " has force on a contact that does not touch");
    }
    REGRASP_DEMAND_MSG(s.grasp != mechanics::GraspCondition::kUnstable,
                       at + " is " + std::string(mechanics::ToString(s.grasp)));
    const Eigen::Matrix3Xd W = mechanics::WrenchMatrix(s.contacts, s.state.X_WO.translation());
    const Eigen::VectorXd c = Eigen::Map<const Eigen::VectorXd>(
        s.forces.data(), static_cast<Eigen::Index>(s.forces.size()));
    const double imbalance = (W * c + mechanics::ExternalWrench(scene_.g_ext_W)).norm();
    REGRASP_DEMAND_MSG(imbalance <= 1e-9 * geometry::Norm(scene_.g_ext_W) *
                                        std::max(1.0, finder_.object().BoundingRadius()),
                       at + " is not in equilibrium (" + std::to_string(imbalance) + ")");
    if (i > 0) {
      for (std::size_t k = 0; k < s.state.joints_rad.size(); ++k)
        REGRASP_DEMAND_MSG(
            std::abs(s.state.joints_rad[k] - trajectory[i - 1].state.joints_rad[k]) <=
                scene_.planner.step_rad * (1.0 + 1e-9),
            at + ": joint " + std::to_string(k) + " jumps more than step_deg");
    }
  }
}

const Search::PrefixReplay& Search::PrefixOf(const CfTree& start, int id) {
  std::vector<int> chain;
  for (int x = id; x >= 0 && !prefix_replays_.count(x); x = start.node(x).parent)
    chain.push_back(x);
  for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
    const CfNode& n = start.node(*it);
    PrefixReplay p;
    if (n.parent < 0) {
      p.result.final_state = n.state;  // the root: nothing to replay
      p.samples = 1;
    } else {
      const PrefixReplay& up = prefix_replays_.at(n.parent);
      p.samples = up.samples + n.segment.size();
      if (up.result.status != ReplayStatus::kReplays) {
        p.result = up.result;
        p.result.steps = 0;
      } else {
        std::vector<HandObjectState> states = {up.result.final_state};
        states.insert(states.end(), n.segment.begin(), n.segment.end());
        p.result = ReplayStates(hand_, finder_, scene_.g_ext_W, states, PlannerReplayOptions());
        steps_ += p.result.steps;
        if (p.result.status != ReplayStatus::kReplays) {
          p.result.sample += static_cast<int>(up.samples) - 1;
          p.result.message =
              "start-tree node " + std::to_string(n.id) + "'s move: " + p.result.message;
        }
        p.result.max_position_error =
            std::max(p.result.max_position_error, up.result.max_position_error);
        p.result.max_angle_error_rad =
            std::max(p.result.max_angle_error_rad, up.result.max_angle_error_rad);
      }
    }
    prefix_replays_.emplace(*it, std::move(p));
  }
  return prefix_replays_.at(id);
}

bool Search::GoalMoveReversesFinely(const CfTree& goal, int id) {
  auto it = goal_fine_.find(id);
  if (it == goal_fine_.end()) {
    const CfNode& n = goal.node(id);
    it = goal_fine_.emplace(id, ReversalReplays(goal.node(n.parent), n, /*fine=*/true)).first;
  }
  return it->second;
}

bool Search::ReversalReplays(const CfNode& parent, const CfNode& child, bool fine) {
  std::vector<HandObjectState> back = {child.state};
  const std::vector<HandObjectState> reversed = ReversedMove(child, parent.state);
  back.insert(back.end(), reversed.begin(), reversed.end());
  ReplayOptions options = PlannerReplayOptions();
  if (!fine) {
    options.subdivisions = 1;
    options.grasp_at_every_sample = false;
  }
  const ReplayResult r = ReplayStates(hand_, finder_, scene_.g_ext_W, back, options);
  steps_ += r.steps;
  return r.status == ReplayStatus::kReplays;
}

}  // namespace regrasp::planner::detail
