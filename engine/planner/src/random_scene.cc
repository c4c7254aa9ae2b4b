#include "regrasp/planner/random_scene.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "regrasp/base/check.h"
#include "regrasp/geometry/polygon.h"
#include "regrasp/planner/inspect.h"

namespace regrasp::planner {
namespace {

using geometry::Vec2;

constexpr double kTwoPi = 2.0 * std::numbers::pi;

// Shoelace area centroid. Summed about the first vertex so that round-off does not grow with the
// polygon's distance from the origin.
Vec2 AreaCentroid(const std::vector<Vec2>& polygon) {
  const Vec2 origin = polygon[0];
  double twice_area = 0.0;
  Vec2 sum{0.0, 0.0};
  for (std::size_t i = 1; i + 1 < polygon.size(); ++i) {
    const Vec2 a = polygon[i] - origin;
    const Vec2 b = polygon[i + 1] - origin;
    const double cross = geometry::Cross(a, b);
    twice_area += cross;
    sum += (a + b) * cross;
  }
  REGRASP_DEMAND(twice_area > 0.0);
  return origin + sum / (3.0 * twice_area);
}

std::string Format(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

}  // namespace

PlannerOptions RandomScenePlannerDefaults() {
  PlannerOptions options;
  options.max_nodes = kRandomSceneMaxNodes;
  return options;
}

std::string RandomSceneName(std::uint64_t seed, std::uint64_t index) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "gen-%llu-%04llu", static_cast<unsigned long long>(seed),
                static_cast<unsigned long long>(index));
  return buf;
}

RandomObject DrawRandomObject(base::Rng& rng, int sides, const RandomSceneOptions& options) {
  REGRASP_DEMAND(sides >= 3);
  REGRASP_DEMAND(options.min_circumradius > 0.0 &&
                 options.min_circumradius <= options.max_circumradius);
  REGRASP_DEMAND(options.max_aspect_ratio >= 1.0);
  REGRASP_DEMAND(options.angle_jitter >= 0.0 && options.angle_jitter < 0.5);
  RandomObject object;
  object.aspect_ratio = rng.Uniform(1.0, options.max_aspect_ratio);
  object.circumradius = rng.Uniform(options.min_circumradius, options.max_circumradius);
  const double phi = rng.Uniform(0.0, kTwoPi);
  const double t0 = rng.Uniform(0.0, kTwoPi);
  const double c = std::cos(phi);
  const double s = std::sin(phi);
  std::vector<Vec2> vertices;
  vertices.reserve(static_cast<std::size_t>(sides));
  for (int i = 0; i < sides; ++i) {
    const double u = rng.Uniform(-options.angle_jitter, options.angle_jitter);
    const double t = t0 + kTwoPi * (i + u) / sides;
    const Vec2 p{object.aspect_ratio * std::cos(t), std::sin(t)};
    vertices.push_back({c * p.x - s * p.y, s * p.x + c * p.y});
  }
  // Centre of gravity to the origin first, then scale about it: scaling keeps it there.
  const Vec2 centroid = AreaCentroid(vertices);
  double radius = 0.0;
  for (Vec2& v : vertices) {
    v -= centroid;
    radius = std::max(radius, geometry::Norm(v));
  }
  const double scale = object.circumradius / radius;
  for (Vec2& v : vertices) v = v * scale;
  object.polygon = std::move(vertices);
  if (auto problem = geometry::FindPolygonProblem(object.polygon)) object.problem = *problem;
  return object;
}

Scene RandomScene(const RandomSceneOptions& options, std::uint64_t seed, std::uint64_t index) {
  REGRASP_DEMAND(3 <= options.min_sides && options.min_sides <= options.max_sides &&
                 options.max_sides <= 64);
  REGRASP_DEMAND(options.max_attempts >= 1);
  base::Rng rng = base::Rng(seed).Fork(index);
  Scene scene;
  scene.name = RandomSceneName(seed, index);
  scene.g_ext_W = options.g_ext_W;
  scene.hand = options.hand;
  scene.planner = options.planner;
  std::string last_problem;
  for (int attempt = 1; attempt <= options.max_attempts; ++attempt) {
    const auto span = static_cast<std::uint64_t>(options.max_sides - options.min_sides + 1);
    const int sides = options.min_sides + static_cast<int>(rng.UniformInt(span));
    RandomObject object = DrawRandomObject(rng, sides, options);
    const int start_edge = static_cast<int>(rng.UniformInt(static_cast<std::uint64_t>(sides)));
    // The goal is uniform among the other edges: skip over the start edge.
    int goal_edge = static_cast<int>(rng.UniformInt(static_cast<std::uint64_t>(sides - 1)));
    if (goal_edge >= start_edge) ++goal_edge;
    if (!object.problem.empty()) {
      last_problem = "invalid polygon: " + object.problem;
      continue;
    }
    scene.object = std::move(object.polygon);
    scene.start = {start_edge, 0.0};
    scene.goal = {goal_edge, 0.0};
    // A grasp that cannot be built is an expected outcome of a random draw: the next draw is taken.
    const InspectAttempt inspected = TryInspectScene(scene);
    if (!inspected.ok()) {
      last_problem = inspected.problem;
      continue;
    }
    const InspectReport* report = &inspected.report;
    if (report->start.grasp == mechanics::GraspCondition::kUnstable ||
        report->goal.grasp == mechanics::GraspCondition::kUnstable) {
      last_problem =
          std::string("the ") +
          (report->start.grasp == mechanics::GraspCondition::kUnstable ? "start" : "goal") +
          " grasp is unstable";
      continue;
    }
    scene.description = "Random scene of regrasp gen-scenes (generator version " +
                        std::to_string(kRandomSceneVersion) + "): seed " + std::to_string(seed) +
                        ", scene " + std::to_string(index) + ", draw " + std::to_string(attempt) +
                        "; " + std::to_string(sides) + " vertices on an ellipse of aspect ratio " +
                        Format("%.3f", object.aspect_ratio) + ", circumradius " +
                        Format("%.3f", object.circumradius) + "; edge " +
                        std::to_string(start_edge) + " to edge " + std::to_string(goal_edge) +
                        "; " + options.hand_source + ".";
    return scene;
  }
  throw base::InputError("no valid random scene for seed " + std::to_string(seed) + ", scene " +
                         std::to_string(index) + " in " + std::to_string(options.max_attempts) +
                         " draws (" + std::to_string(options.min_sides) + " to " +
                         std::to_string(options.max_sides) + " vertices, circumradius " +
                         Format("%g", options.min_circumradius) + " to " +
                         Format("%g", options.max_circumradius) + ", " + options.hand_source +
                         "); the last draw failed: " + last_problem);
}

}  // namespace regrasp::planner
