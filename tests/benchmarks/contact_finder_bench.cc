// Benchmarks of ContactFinder::Find for the thesis hand (palm + two single-link fingers) holding
// one object, per configuration. One item = one Find() call (all three hand polygons).
//
//   heptagon_grasp   regular heptagon (circumradius 22), edge 1 on the palm, fingers closed on it
//   dodecagon_grasp  regular 12-gon, split into pieces for Box2D (more than 8 vertices)
//   gon32_grasp      regular 32-gon
//   far_away         the heptagon 1e4 away: every pair is pruned by Box2D's distance test
//
// Grasps come from mechanics::PlaceGrasp (the scene's start grasp: palm edge 1 at x = 0); if it
// cannot place one, the fingers are closed here by bisection on the separating-axis value.
// Run: build/bin/regrasp-bench (make bench). Counters: contacts found per call.
#include <benchmark/benchmark.h>

#include <cmath>
#include <string>
#include <vector>

#include "regrasp/contact/contact_finder.h"
#include "regrasp/geometry/hand.h"
#include "regrasp/geometry/polygon.h"
#include "regrasp/geometry/pose2.h"
#include "regrasp/mechanics/grasp.h"

namespace regrasp {
namespace {

using geometry::ConvexPolygon;
using geometry::Pose2;
using geometry::Vec2;

constexpr double kEpsilon = 0.05;

ConvexPolygon Regular(int sides, double circumradius) {
  std::vector<Vec2> v;
  for (int k = 0; k < sides; ++k) {
    const double a = 2.0 * geometry::kPi * k / sides;
    v.emplace_back(circumradius * std::cos(a), circumradius * std::sin(a));
  }
  return ConvexPolygon(v);
}

// Fallback placement: object edge `edge` on the palm top (y = 0 in the identity palm frame),
// its midpoint at x = 0; each finger closed from its far limit until the separating-axis value
// with the object first drops to 0 (sampling, then bisection).
mechanics::HandObjectState PlaceByHand(const geometry::Hand& hand, const ConvexPolygon& object,
                                       int edge) {
  const Vec2 a = object.vertex(edge), b = object.vertex(edge + 1);
  const Vec2 n = object.OutwardNormal(edge);
  const double theta = -geometry::kPi / 2 - std::atan2(n.y, n.x);  // outward normal -> -y
  const geometry::Rotation2 R(theta);
  const Pose2 X_WO(Vec2(0, 0) - R * ((a + b) * 0.5), R);
  const auto object_W = object.Transformed(X_WO);

  mechanics::HandObjectState state;
  state.X_WO = X_WO;
  state.joints_rad.assign(hand.num_joints(), 0.0);
  for (int f = 0; f < hand.num_fingers(); ++f) {
    const int joint = hand.FirstJoint(f);
    const int polygon = hand.PolygonIndex(f, 0);
    const auto range = hand.limits(joint);
    // Close toward the object: from the limit on the far side of the object's centre.
    const double base_x = hand.def().fingers[f].p_PoJ_P.x;
    const double from = base_x > 0 ? range.lower_rad : range.upper_rad;
    const double to = base_x > 0 ? range.upper_rad : range.lower_rad;
    auto separation = [&](double q) {
      std::vector<double> joints = state.joints_rad;
      joints[joint] = q;
      const auto poses = hand.PolygonPoses(joints);
      return geometry::Separation(hand.polygon(polygon).Transformed(poses[polygon]), object_W);
    };
    double open = from, closed = from;
    const int steps = 2000;
    for (int s = 1; s <= steps; ++s) {
      closed = from + (to - from) * s / steps;
      if (separation(closed) < 0.0) break;
      open = closed;
    }
    for (int it = 0; it < 80; ++it) {
      const double mid = 0.5 * (open + closed);
      (separation(mid) < 0.0 ? closed : open) = mid;
    }
    state.joints_rad[joint] = open;
  }
  return state;
}

enum class Scenario { kHeptagonGrasp, kDodecagonGrasp, kGon32Grasp, kFarAway };

void BM_Find(benchmark::State& state, Scenario scenario) {
  const geometry::Hand hand(geometry::ThesisHand());
  const int sides = scenario == Scenario::kDodecagonGrasp ? 12
                    : scenario == Scenario::kGon32Grasp   ? 32
                                                          : 7;
  const ConvexPolygon object = Regular(sides, 22.0);
  mechanics::HandObjectState grasp;
  const auto placed = mechanics::PlaceGrasp(hand, object, mechanics::GraspDef{1, 0.0}, kEpsilon);
  if (placed.ok()) {
    grasp = placed.state;
  } else {
    grasp = PlaceByHand(hand, object, 1);
  }
  if (scenario == Scenario::kFarAway) grasp.X_WO = Pose2({1e4, 1e4}, 0.3);
  const std::vector<Pose2> X_WH = hand.PolygonPoses(grasp.joints_rad);
  const contact::ContactFinder finder(object, hand.polygons(), contact::ContactOptions{kEpsilon});

  // Label: contacts per hand polygon, e.g. "P0:2 P1:1 P2:1" (palm edge contact, two fingers).
  std::vector<int> per_polygon(hand.num_polygons(), 0);
  for (const auto& c : finder.Find(grasp.X_WO, X_WH)) ++per_polygon[c.hand_polygon];
  std::string label;
  for (int p = 0; p < hand.num_polygons(); ++p) {
    if (p) label += ' ';
    label += 'P';
    label += std::to_string(p);
    label += ':';
    label += std::to_string(per_polygon[p]);
  }
  if (!placed.ok()) {
    label += " (PlaceGrasp failed: ";
    label += placed.message;
    label += "; placed by hand)";
  }
  state.SetLabel(label);

  size_t contacts = 0;
  for (auto _ : state) {
    auto found = finder.Find(grasp.X_WO, X_WH);
    contacts = found.size();
    benchmark::DoNotOptimize(found);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["contacts"] = static_cast<double>(contacts);
}

BENCHMARK_CAPTURE(BM_Find, heptagon_grasp, Scenario::kHeptagonGrasp);
BENCHMARK_CAPTURE(BM_Find, dodecagon_grasp, Scenario::kDodecagonGrasp);
BENCHMARK_CAPTURE(BM_Find, gon32_grasp, Scenario::kGon32Grasp);
BENCHMARK_CAPTURE(BM_Find, far_away, Scenario::kFarAway);

}  // namespace
}  // namespace regrasp

BENCHMARK_MAIN();
