// Joining two entries into one CF (search.h): the straight joint line, and the shortcuts that
// shorten a found plan inside each CF.
#include "search.h"

namespace regrasp::planner::detail {

std::optional<std::vector<HandObjectState>> Search::Connect(const CfNode& a, const CfNode& b) {
  return Line(a.state, b.state, a.cf);
}

std::optional<std::vector<HandObjectState>> Search::Line(const HandObjectState& from,
                                                         const HandObjectState& to,
                                                         const contact::ContactFormation& cf) {
  const int n = hand_.num_joints();
  double span = 0.0;
  for (int k = 0; k < n; ++k)
    span = std::max(span, std::abs(to.joints_rad[k] - from.joints_rad[k]));
  const int pieces = std::max(1, static_cast<int>(std::ceil(span / scene_.planner.step_rad)));
  std::vector<HandObjectState> states;
  HandObjectState s = from;
  std::vector<contact::Contact> contacts;  // at s after the first piece
  // One quasi-static step to q that stays legal and in `cf`; with the contact method a step whose
  // pose solve fails or jumps (the piece crosses too much of a curved contact manifold at
  // once) is taken in two halves, recursively down to min_step_rad.
  std::function<bool(const std::vector<double>&, double)> step_to =
      [&](const std::vector<double>& q, double size) {
        ++steps_;
        const mechanics::StepResult r =
            mechanics::QuasiStaticStep(hand_, finder_, scene_.g_ext_W, s, q,
                                       StepOptions(states.empty() ? nullptr : &contacts));
        if ((r.outcome == MotionOutcome::kPoseFailed ||
             r.outcome == MotionOutcome::kDiscontinuous) &&
            scene_.planner.method != PlannerMethod::kThesis &&
            0.5 * size >= scene_.planner.min_step_rad) {
          std::vector<double> mid(q.size());
          for (std::size_t k = 0; k < q.size(); ++k) mid[k] = 0.5 * (s.joints_rad[k] + q[k]);
          return step_to(mid, 0.5 * size) && step_to(q, 0.5 * size);
        }
        if (r.outcome != MotionOutcome::kReached) return false;
        const Description d = Describe(r.state, r.contacts);
        if (!(d.cf == cf) || !d.legal) return false;
        s = r.state;
        contacts = r.contacts;
        states.push_back(s);
        return true;
      };
  for (int i = 1; i <= pieces; ++i) {
    std::vector<double> q(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k)
      q[k] = i == pieces
                 ? to.joints_rad[k]
                 : from.joints_rad[k] + (to.joints_rad[k] - from.joints_rad[k]) * i / pieces;
    if (OutOfTime() || !step_to(q, span / pieces)) return std::nullopt;
  }
  // The line must end at `to`'s pose (the other tree's entry into the CF).
  const double scale = std::max(1.0, finder_.object().BoundingRadius());
  const geometry::Vec2 dp = s.X_WO.translation() - to.X_WO.translation();
  if (geometry::Norm(dp) > 1e-7 * scale ||
      std::abs(geometry::WrapAngle(s.X_WO.angle_rad() - to.X_WO.angle_rad())) > 1e-7)
    return std::nullopt;
  if (!states.empty()) states.back() = to;  // the other end's own state, bit for bit
  return states;
}

// Shortcuts inside each CF: from state i, the straight joint line (Line: every state re-solved
// by the quasi-static step, legal, in i's CF, ending at the other state's pose) to the farthest
// of i + 2, i + 4, i + 8, ... in the same run of one CF that it reaches, replacing the states
// between; where none is reached, the next state is kept. Stretches that are already straight
// in joint space are left alone. The caller replays the result before using it.
std::vector<HandObjectState> Search::Shorten(const std::vector<HandObjectState>& states) {
  std::vector<contact::ContactFormation> cfs;  // of every state (no grasp classification needed)
  for (const HandObjectState& s : states)
    cfs.push_back(contact::ContactFormation::FromContacts(
        finder_.Find(s.X_WO, hand_.PolygonPoses(s.joints_rad)), finder_.object().size(), sizes_));
  std::vector<double> along = {0.0};  // joint path length from states[0]
  for (std::size_t i = 1; i < states.size(); ++i)
    along.push_back(along.back() + JointDistance(states[i - 1].joints_rad, states[i].joints_rad));
  std::vector<HandObjectState> out = {states.front()};
  std::size_t i = 0;
  while (i + 1 < states.size()) {
    std::size_t end = i;
    while (end + 1 < states.size() && cfs[end + 1] == cfs[i]) ++end;
    std::optional<std::vector<HandObjectState>> best;
    std::size_t best_j = i;
    for (std::size_t hop = 2; i + hop <= end && !OutOfTime(); hop *= 2) {
      const std::size_t j = i + hop;
      // Nothing to gain on a stretch that is straight already (to 1e-6 of its length).
      if (along[j] - along[i] <=
          (1.0 + 1e-6) * JointDistance(states[i].joints_rad, states[j].joints_rad))
        continue;
      std::optional<std::vector<HandObjectState>> line = Line(states[i], states[j], cfs[i]);
      if (!line) break;
      best = std::move(line);
      best_j = j;
    }
    if (best) {
      out.insert(out.end(), best->begin(), best->end());
      i = best_j;
    } else {
      out.push_back(states[i + 1]);
      ++i;
    }
  }
  return out;
}

}  // namespace regrasp::planner::detail
