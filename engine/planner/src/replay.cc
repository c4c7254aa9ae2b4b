#include "regrasp/planner/replay.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <tuple>

#include "regrasp/geometry/check.h"
#include "regrasp/mechanics/quasi_static.h"
#include "regrasp/planner/inspect.h"

namespace regrasp::planner {

std::string_view ToString(ReplayStatus status) {
  switch (status) {
    case ReplayStatus::kReplays: return "replays";
    case ReplayStatus::kDiverges: return "diverges";
    case ReplayStatus::kStalls: return "stalls";
  }
  return "?";
}

namespace {

using Key = std::tuple<int, contact::ContactKind, int, int>;

Key KeyOf(const contact::Contact& c) { return {c.hand_polygon, c.kind, c.object_feature, c.hand_feature}; }

// The feature pairs of `contacts`, split into firm (|gap| <= limit) and all.
void Split(const std::vector<contact::Contact>& contacts, double limit, std::set<Key>* firm, std::set<Key>* all) {
  for (const auto& c : contacts) {
    all->insert(KeyOf(c));
    if (std::abs(c.gap) <= limit) firm->insert(KeyOf(c));
  }
}

std::string Describe(const Key& k) {
  const auto& [h, kind, of, hf] = k;
  std::ostringstream out;
  out << (kind == contact::ContactKind::kVertexEdge ? "object vertex " : "object edge ") << of << " / hand polygon "
      << h << (kind == contact::ContactKind::kVertexEdge ? " edge " : " vertex ") << hf;
  return out.str();
}

}  // namespace

ReplayResult ReplayStates(const geometry::Hand& hand, const contact::ContactFinder& finder,
                          const geometry::Vec2& g_ext_W, const std::vector<mechanics::HandObjectState>& states,
                          const ReplayOptions& options) {
  REGRASP_DEMAND(options.subdivisions >= 1);
  ReplayResult result;
  if (states.empty()) return result;
  const double eps = finder.options().epsilon;
  const double radius = std::max(1.0, finder.object().BoundingRadius());
  const double position_tol = options.position_tol > 0.0 ? options.position_tol : kReplayTolerance * radius;
  const double angle_tol = position_tol / radius;
  mechanics::HandObjectState at = states.front();
  result.final_state = at;
  for (std::size_t i = 1; i < states.size(); ++i) {
    const mechanics::HandObjectState& want = states[i];
    double span = 0.0;
    for (std::size_t k = 0; k < want.joints_rad.size(); ++k)
      span = std::max(span, std::abs(want.joints_rad[k] - at.joints_rad[k]));
    mechanics::MotionOptions motion_options;
    motion_options.lp_backend = options.lp_backend;
    motion_options.allow_ipopt = options.allow_ipopt;
    // Slightly above span / subdivisions so that rounding cannot add an increment.
    motion_options.max_increment_rad = span > 0.0 ? span / options.subdivisions * (1.0 + 1e-12) : 1.0;
    const mechanics::MotionResult moved =
        mechanics::MoveFingers(hand, finder, g_ext_W, at, want.joints_rad, motion_options);
    result.steps += moved.steps;
    std::ostringstream out;
    out << "sample " << i << ": ";
    if (moved.outcome != mechanics::MotionOutcome::kReached) {
      result.status = ReplayStatus::kStalls;
      result.sample = static_cast<int>(i);
      out << "the motion from sample " << i - 1 << " stops (" << mechanics::ToString(moved.outcome)
          << "): " << moved.message;
      result.message = out.str();
      return result;
    }
    const mechanics::HandObjectState got = moved.state;
    const double dp = geometry::Distance(got.X_WO.translation(), want.X_WO.translation());
    const double da = std::abs(geometry::WrapAngle(got.X_WO.angle_rad() - want.X_WO.angle_rad()));
    result.max_position_error = std::max(result.max_position_error, dp);
    result.max_angle_error_rad = std::max(result.max_angle_error_rad, da);
    if (dp > position_tol || da > angle_tol) {
      result.status = ReplayStatus::kDiverges;
      result.sample = static_cast<int>(i);
      out.precision(6);
      out << "the object reaches (" << got.X_WO.translation().x << ", " << got.X_WO.translation().y << ", "
          << geometry::RadToDeg(got.X_WO.angle_rad()) << " deg) where the plan has (" << want.X_WO.translation().x
          << ", " << want.X_WO.translation().y << ", " << geometry::RadToDeg(want.X_WO.angle_rad()) << " deg)";
      result.message = out.str();
      return result;
    }
    const GraspReport got_report = DescribeState(hand, finder, g_ext_W, got);
    const GraspReport want_report = DescribeState(hand, finder, g_ext_W, want);
    std::set<Key> got_firm, got_all, want_firm, want_all;
    Split(got_report.contacts, 0.5 * eps, &got_firm, &got_all);
    Split(want_report.contacts, 0.5 * eps, &want_firm, &want_all);
    for (const Key& k : got_firm)
      if (!want_all.count(k)) {
        result.status = ReplayStatus::kDiverges;
        result.sample = static_cast<int>(i);
        out << "the replay touches at " << Describe(k) << ", the plan does not";
        result.message = out.str();
        return result;
      }
    for (const Key& k : want_firm)
      if (!got_all.count(k)) {
        result.status = ReplayStatus::kDiverges;
        result.sample = static_cast<int>(i);
        out << "the plan touches at " << Describe(k) << ", the replay does not";
        result.message = out.str();
        return result;
      }
    if (got_report.grasp != want_report.grasp) {
      result.status = ReplayStatus::kDiverges;
      result.sample = static_cast<int>(i);
      out << "the replayed grasp is " << got_report.grasp << ", the plan's " << want_report.grasp;
      result.message = out.str();
      return result;
    }
    at = got;
    result.final_state = at;
  }
  return result;
}

ReplayResult ReplayPlan(const Scene& scene, const Plan& plan, const ReplayOptions& options) {
  const geometry::Hand hand(scene.hand);
  const contact::ContactFinder finder(geometry::ConvexPolygon(scene.object), hand.polygons(),
                                      contact::ContactOptions{scene.planner.contact_epsilon});
  std::vector<mechanics::HandObjectState> states;
  for (const TrajectorySample& s : plan.trajectory) states.push_back(s.state);
  return ReplayStates(hand, finder, scene.g_ext_W, states, options);
}

}  // namespace regrasp::planner
