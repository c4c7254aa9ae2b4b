// Seeded random scenes (`regrasp gen-scenes`, the scaling benchmark): random convex objects in a
// given hand, with a start and a goal edge, for corpora that test the planner beyond the
// shipped scenes. docs/corpus.md describes the model and the measured ranges.
//
// Object model (generator version kRandomSceneVersion):
//  1. n vertices, n uniform in [min_sides, max_sides];
//  2. vertex i at parameter t_i = t_0 + 2 pi (i + u_i) / n on an ellipse with semi-axes
//     (aspect, 1), rotated by phi; t_0 and phi uniform in [0, 2 pi), aspect uniform in
//     [1, max_aspect_ratio], u_i uniform in [-angle_jitter, angle_jitter]. The t_i increase, so
//     the vertices are in counter-clockwise order, and points of an ellipse are in strictly
//     convex position: the polygon is its own convex hull;
//  3. translated so that its area centroid is the origin (the O frame origin is the centre of
//     gravity: uniform density), then scaled about it so that its circumradius about the centre
//     of gravity (largest vertex distance) is R, uniform in [min_circumradius,
//     max_circumradius];
//  4. checked with geometry::FindPolygonProblem, the same exact check scene files get.
// Start and goal: two distinct edges (start uniform, goal uniform among the others), both at
// palm x = 0. A draw is kept only when InspectScene builds both grasps and neither is
// "unstable" (a reconfiguration problem starts and ends in a grasp that holds the object);
// otherwise the next draw comes from the same stream.
//
// Determinism: scene `index` of `seed` draws everything from Rng(seed).Fork(index), so it is the
// same whatever the number of scenes asked for, and (seed, index, options) fixes it completely
// (std::cos/std::sin aside, which the C library provides).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "regrasp/base/random.h"
#include "regrasp/geometry/hand.h"
#include "regrasp/geometry/vec2.h"
#include "regrasp/planner/scene.h"

namespace regrasp::planner {

/// Bumped whenever the same (seed, index, options) would give a different scene.
inline constexpr int kRandomSceneVersion = 1;

/// Node budget per tree of generated scenes. Measured on 84 scenes of 3 to 16 vertices across
/// circumradii 10..34 with a budget of 5000: every search ended by itself (found or exhausted),
/// the largest tree at 1733 nodes (docs/corpus.md). So 2000 leaves such searches their natural
/// end while a runaway one costs seconds, not the thesis default's 20000 nodes.
inline constexpr int kRandomSceneMaxNodes = 2000;

/// Circumradius range (scene length unit) that fits the thesis hand, centred on the heptagon's 22.
/// At most 30, so that even a 2:1 object lying flat (60 wide) stays clear of the finger bases at
/// x = +-35; from 15, where a third of the draws give an unstable grasp (more the smaller).
/// Measured (docs/corpus.md): both grasps build for every draw from radius 10 to 35.
inline constexpr double kRandomSceneMinCircumradius = 15.0;
inline constexpr double kRandomSceneMaxCircumradius = 30.0;

/// The planner options generated scenes get by default: the thesis values, with max_nodes
/// kRandomSceneMaxNodes.
PlannerOptions RandomScenePlannerDefaults();

struct RandomSceneOptions {
  /// Vertex count range, 3 <= min_sides <= max_sides <= 64 (checked: REGRASP_DEMAND; the command
  /// line validates user input first).
  int min_sides = 3;
  int max_sides = 16;
  /// Circumradius about the centre of gravity, scene length unit; 0 < min <= max.
  double min_circumradius = kRandomSceneMinCircumradius;
  double max_circumradius = kRandomSceneMaxCircumradius;
  /// Largest ratio of the ellipse's semi-axes, >= 1.
  double max_aspect_ratio = 2.0;
  /// Largest offset of a vertex's ellipse parameter, as a fraction of the even spacing 2 pi / n;
  /// in [0, 0.5) so that the parameters stay strictly increasing.
  double angle_jitter = 0.35;
  /// The hand, gravity and planner block every scene gets.
  geometry::HandDef hand = geometry::ThesisHand();
  geometry::Vec2 g_ext_W{0.0, -1.0};
  PlannerOptions planner = RandomScenePlannerDefaults();
  /// Where the hand came from, for the description ("the thesis hand", "the hand of X.yaml").
  std::string hand_source = "the thesis hand";
  /// Draws tried per scene before giving up, >= 1.
  int max_attempts = 1000;
};

/// One object of the model above, before the grasp check.
struct RandomObject {
  /// O frame (origin at the centre of gravity), CCW, convex (when `problem` is empty).
  std::vector<geometry::Vec2> polygon;
  double aspect_ratio = 1.0;
  double circumradius = 0.0;
  /// geometry::FindPolygonProblem's message, or empty for a valid polygon.
  std::string problem;
};

/// Draws one object with `sides` vertices from `rng` (steps 2-4 of the model).
RandomObject DrawRandomObject(base::Rng& rng, int sides, const RandomSceneOptions& options);

/// Scene `index` of corpus `seed`: named `gen-<seed>-<index, 4 digits at least>`, its
/// description recording the generator version, seed, index, draw count, vertex count, aspect
/// ratio, circumradius and hand source. Throws InputError when max_attempts draws give no
/// scene whose grasps can be built (e.g. a hand that cannot hold objects of this size).
Scene RandomScene(const RandomSceneOptions& options, std::uint64_t seed, std::uint64_t index);

/// The name RandomScene gives: "gen-<seed>-<index:04d>".
std::string RandomSceneName(std::uint64_t seed, std::uint64_t index);

}  // namespace regrasp::planner
