#include "regrasp/planner/replay.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <set>
#include <sstream>
#include <string>

#include "regrasp/base/check.h"
#include "regrasp/mechanics/quasi_static.h"
#include "regrasp/planner/inspect.h"

namespace regrasp::planner {

std::string_view ToString(ReplayStatus status) {
  switch (status) {
    case ReplayStatus::kReplays:
      return "replays";
    case ReplayStatus::kDiverges:
      return "diverges";
    case ReplayStatus::kStalls:
      return "stalls";
  }
  return "?";
}

namespace {

// The (object vertex, hand vertex) corners a contact can stand for: the contact finder names a
// vertex within epsilon of the other polygon's vertex by one of four feature pairs (the two
// vertices against each other's two edges at the corner: contact_finder.h), chosen by which
// edge separates best, which for nearly parallel edges is a matter of round-off. A vertex-edge
// contact is at the corners of its vertex and either end of its edge; likewise edge-vertex.
std::array<std::pair<int, int>, 2> Corners(const contact::Contact& c, int object_vertices,
                                           int hand_vertices) {
  if (c.kind == contact::ContactKind::kVertexEdge)
    return {{{c.object_feature, c.hand_feature},
             {c.object_feature, (c.hand_feature + 1) % hand_vertices}}};
  return {{{c.object_feature, c.hand_feature},
           {(c.object_feature + 1) % object_vertices, c.hand_feature}}};
}

// The first contact of `a` touching within `limit` that `b` does not have: neither the same
// features nor, for a contact at a vertex, another name of the same corner of the same hand
// polygon with its point within epsilon (the finder's distance for one corner).
std::optional<contact::Contact> FirmContactMissing(const contact::ContactFinder& finder,
                                                   const std::vector<contact::Contact>& a,
                                                   const std::vector<contact::Contact>& b,
                                                   double limit) {
  const int no = finder.object().size();
  const double eps = finder.options().epsilon;
  auto same_corner = [&](const contact::Contact& c, const contact::Contact& d) {
    if (c.hand_polygon != d.hand_polygon || geometry::Distance(c.p_WC, d.p_WC) >= eps) return false;
    const int nh = finder.hand_polygons()[static_cast<std::size_t>(c.hand_polygon)].size();
    for (const auto& x : Corners(c, no, nh))
      for (const auto& y : Corners(d, no, nh))
        if (x == y) return true;
    return false;
  };
  std::set<contact::FeatureKey> in_b;
  for (const auto& c : b) in_b.insert(contact::Features(c));
  for (const auto& c : a) {
    if (std::abs(c.gap) > limit || in_b.count(contact::Features(c))) continue;
    if (std::none_of(b.begin(), b.end(),
                     [&](const contact::Contact& d) { return same_corner(c, d); }))
      return c;
  }
  return std::nullopt;
}

std::string Describe(const contact::Contact& c) {
  const bool ve = c.kind == contact::ContactKind::kVertexEdge;
  std::ostringstream out;
  out << (ve ? "object vertex " : "object edge ") << c.object_feature << " / hand polygon "
      << c.hand_polygon << (ve ? " edge " : " vertex ") << c.hand_feature;
  return out.str();
}

// The quasi-static motion from `at` to `want`'s joint angles in options.subdivisions equal
// increments.
mechanics::MotionResult MoveToSample(const geometry::Hand& hand,
                                     const contact::ContactFinder& finder,
                                     const geometry::Vec2& g_ext_W,
                                     const mechanics::HandObjectState& at,
                                     const mechanics::HandObjectState& want,
                                     const ReplayOptions& options) {
  double span = 0.0;
  for (std::size_t k = 0; k < want.joints_rad.size(); ++k)
    span = std::max(span, std::abs(want.joints_rad[k] - at.joints_rad[k]));
  mechanics::MotionOptions motion_options;
  motion_options.lp_backend = options.lp_backend;
  motion_options.allow_ipopt = options.allow_ipopt;
  // Slightly above span / subdivisions so that rounding cannot add an increment.
  motion_options.max_increment_rad = span > 0.0 ? span / options.subdivisions * (1.0 + 1e-12) : 1.0;
  return mechanics::MoveFingers(hand, finder, g_ext_W, at, want.joints_rad, motion_options);
}

// Where the replayed object is and where the plan has it, in words.
std::string PoseMismatch(const geometry::Pose2& got, const geometry::Pose2& want) {
  std::ostringstream out;
  out.precision(6);
  out << "the object reaches (" << got.translation().x << ", " << got.translation().y << ", "
      << geometry::RadToDeg(got.angle_rad()) << " deg) where the plan has (" << want.translation().x
      << ", " << want.translation().y << ", " << geometry::RadToDeg(want.angle_rad()) << " deg)";
  return out.str();
}

// Why the replayed state `got` does not touch where the plan's `want` does (a firm contact
// of one missing from the other) or, with `classify`, is not in the plan's grasp condition;
// nothing when they agree.
std::optional<std::string> ContactMismatch(const geometry::Hand& hand,
                                           const contact::ContactFinder& finder,
                                           const geometry::Vec2& g_ext_W,
                                           const mechanics::HandObjectState& got,
                                           const mechanics::HandObjectState& want, bool classify) {
  const double eps = finder.options().epsilon;
  GraspReport got_report, want_report;
  if (classify) {
    got_report = DescribeState(hand, finder, g_ext_W, got);
    want_report = DescribeState(hand, finder, g_ext_W, want);
  } else {
    got_report.contacts = finder.Find(got.X_WO, hand.PolygonPoses(got.joints_rad));
    want_report.contacts = finder.Find(want.X_WO, hand.PolygonPoses(want.joints_rad));
  }
  if (const auto c =
          FirmContactMissing(finder, got_report.contacts, want_report.contacts, 0.5 * eps))
    return "the replay touches at " + Describe(*c) + ", the plan does not";
  if (const auto c =
          FirmContactMissing(finder, want_report.contacts, got_report.contacts, 0.5 * eps))
    return "the plan touches at " + Describe(*c) + ", the replay does not";
  if (classify && got_report.grasp != want_report.grasp)
    return "the replayed grasp is " + std::string(mechanics::ToString(got_report.grasp)) +
           ", the plan's " + std::string(mechanics::ToString(want_report.grasp));
  return std::nullopt;
}

}  // namespace

ReplayResult ReplayStates(const geometry::Hand& hand, const contact::ContactFinder& finder,
                          const geometry::Vec2& g_ext_W,
                          const std::vector<mechanics::HandObjectState>& states,
                          const ReplayOptions& options) {
  REGRASP_DEMAND(options.subdivisions >= 1);
  ReplayResult result;
  if (states.empty()) return result;
  const double radius = std::max(1.0, finder.object().BoundingRadius());
  const double position_tol =
      options.position_tol > 0.0 ? options.position_tol : kReplayTolerance * radius;
  const double angle_tol = position_tol / radius;
  mechanics::HandObjectState at = states.front();
  result.final_state = at;
  for (std::size_t i = 1; i < states.size(); ++i) {
    const mechanics::HandObjectState& want = states[i];
    const mechanics::MotionResult moved = MoveToSample(hand, finder, g_ext_W, at, want, options);
    result.steps += moved.steps;
    // Ends the replay at sample i with `status` and the reason.
    auto stop = [&](ReplayStatus status, const std::string& why) {
      result.status = status;
      result.sample = static_cast<int>(i);
      result.message = "sample " + std::to_string(i) + ": " + why;
      return result;
    };
    if (moved.outcome != mechanics::MotionOutcome::kReached)
      return stop(ReplayStatus::kStalls,
                  "the motion from sample " + std::to_string(i - 1) + " stops (" +
                      std::string(mechanics::ToString(moved.outcome)) + "): " + moved.message);
    const mechanics::HandObjectState got = moved.state;
    const double dp = geometry::Distance(got.X_WO.translation(), want.X_WO.translation());
    const double da = std::abs(geometry::WrapAngle(got.X_WO.angle_rad() - want.X_WO.angle_rad()));
    result.max_position_error = std::max(result.max_position_error, dp);
    result.max_angle_error_rad = std::max(result.max_angle_error_rad, da);
    if (dp > position_tol || da > angle_tol)
      return stop(ReplayStatus::kDiverges, PoseMismatch(got.X_WO, want.X_WO));
    const bool classify = options.grasp_at_every_sample || i + 1 == states.size();
    if (const auto why = ContactMismatch(hand, finder, g_ext_W, got, want, classify))
      return stop(ReplayStatus::kDiverges, *why);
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
