// Convex polygons and the exact-in-double queries the contact finder and grasp placement use.
//
// A ConvexPolygon is a value type holding its vertices in its own frame (P, L or O), counter-
// clockwise. Edge i runs from vertex i to vertex i+1 (mod n). Validation (thesis §2.1: every
// hand element and the object is a convex polygon, vertices CCW) uses CGAL's exact predicates,
// so a polygon is accepted or rejected the same way whatever the round-off.
//
// Functions taking std::span<const Vec2> work on vertices already expressed in one common
// frame (usually W); they require convex CCW input, as ConvexPolygon guarantees.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "regrasp/geometry/pose2.h"
#include "regrasp/geometry/vec2.h"

namespace regrasp::geometry {

/// Why `vertices` is not a valid regrasp polygon, or nullopt when it is. Checks, in order:
/// at least 3 vertices, all finite, no repeated vertex, no three consecutive collinear vertices
/// (collinear vertices are an error, never dropped silently), simple (no crossing edges),
/// counter-clockwise, convex. Exact predicates (CGAL Epick). The message names the vertices.
std::optional<std::string> FindPolygonProblem(std::span<const Vec2> vertices);

class ConvexPolygon {
 public:
  /// Builds a polygon; throws InputError with FindPolygonProblem's message when invalid.
  explicit ConvexPolygon(std::vector<Vec2> vertices);

  int size() const { return static_cast<int>(vertices_.size()); }
  const std::vector<Vec2>& vertices() const { return vertices_; }
  /// Vertex i (mod size()), own frame.
  const Vec2& vertex(int i) const { return vertices_[Wrap(i)]; }
  /// Outward unit normal of edge i, own frame.
  Vec2 OutwardNormal(int edge) const;
  /// Length of edge i.
  double EdgeLength(int edge) const;
  /// Largest distance from the frame origin to a vertex.
  double BoundingRadius() const;
  /// The vertices expressed in frame A, given X_AB where B is this polygon's frame.
  std::vector<Vec2> Transformed(const Pose2& X_AB) const;

  bool operator==(const ConvexPolygon&) const = default;

 private:
  int Wrap(int i) const {
    int n = size();
    return ((i % n) + n) % n;
  }
  std::vector<Vec2> vertices_;
};

/// Signed distance of p from the line through a->b: positive on the right of a->b, which is the
/// outside of a CCW polygon whose edge is a->b. Precondition: a != b.
double SignedDistanceToLine(const Vec2& p, const Vec2& a, const Vec2& b);

/// Parameter t of the projection of p onto the line a + t (b - a); t in [0, 1] projects onto the
/// segment.
double ProjectionParameter(const Vec2& p, const Vec2& a, const Vec2& b);

/// Euclidean distance from p to the closed segment [a, b].
double PointSegmentDistance(const Vec2& p, const Vec2& a, const Vec2& b);

/// Separating-axis value of two convex CCW polygons (same frame): the largest, over every edge of
/// either polygon, of the smallest signed distance of the other polygon's vertices from that
/// edge's line. > 0: disjoint (and at most their distance); = 0: touching; < 0: overlapping, and
/// -Separation is the penetration depth (the shortest translation that separates them).
double Separation(std::span<const Vec2> a, std::span<const Vec2> b);

/// The smallest signed distance of b's vertices from the line of a's edge `edge_a` (positive
/// outside a). The per-axis term of Separation().
double EdgeSeparation(std::span<const Vec2> a, int edge_a, std::span<const Vec2> b);

/// Euclidean distance between two convex CCW polygons (same frame); 0 when they overlap.
double PolygonDistance(std::span<const Vec2> a, std::span<const Vec2> b);

}  // namespace regrasp::geometry
