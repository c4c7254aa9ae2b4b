#include "regrasp/geometry/polygon.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_2_algorithms.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "regrasp/base/check.h"

namespace regrasp::geometry {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_2;

std::string FormatPoint(const Vec2& p) {
  std::ostringstream out;
  out << "(" << p.x << ", " << p.y << ")";
  return out.str();
}

}  // namespace

std::optional<std::string> FindPolygonProblem(std::span<const Vec2> vertices) {
  const int n = static_cast<int>(vertices.size());
  if (n < 3) return "a polygon needs at least 3 vertices, got " + std::to_string(n);
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(vertices[i].x) || !std::isfinite(vertices[i].y))
      return "vertex " + std::to_string(i) + " is not finite";
  }
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      if (vertices[i] == vertices[j])
        return "vertices " + std::to_string(i) + " and " + std::to_string(j) +
               " are the same point " + FormatPoint(vertices[i]);
    }
  }
  std::vector<Point> points;
  points.reserve(n);
  for (const Vec2& v : vertices) points.emplace_back(v.x, v.y);
  // Exact orientation of every consecutive triple: collinear vertices are an error.
  for (int i = 0; i < n; ++i) {
    const Point& a = points[(i + n - 1) % n];
    const Point& b = points[i];
    const Point& c = points[(i + 1) % n];
    if (CGAL::orientation(a, b, c) == CGAL::COLLINEAR)
      return "vertices " + std::to_string((i + n - 1) % n) + ", " + std::to_string(i) + " and " +
             std::to_string((i + 1) % n) + " are collinear (remove vertex " + std::to_string(i) +
             ")";
  }
  if (!CGAL::is_simple_2(points.begin(), points.end(), Kernel()))
    return "edges cross each other (the polygon is not simple)";
  if (CGAL::orientation_2(points.begin(), points.end(), Kernel()) == CGAL::CLOCKWISE)
    return "vertices are clockwise; list them counter-clockwise";
  for (int i = 0; i < n; ++i) {
    if (CGAL::orientation(points[(i + n - 1) % n], points[i], points[(i + 1) % n]) !=
        CGAL::LEFT_TURN)
      return "not convex at vertex " + std::to_string(i) + " " + FormatPoint(vertices[i]);
  }
  return std::nullopt;
}

ConvexPolygon::ConvexPolygon(std::vector<Vec2> vertices) : vertices_(std::move(vertices)) {
  if (auto problem = FindPolygonProblem(vertices_)) throw base::InputError(*problem);
}

Vec2 ConvexPolygon::OutwardNormal(int edge) const {
  const Vec2 d = vertex(edge + 1) - vertex(edge);
  return Normalized(Vec2{d.y, -d.x});
}

double ConvexPolygon::EdgeLength(int edge) const {
  return Distance(vertex(edge + 1), vertex(edge));
}

double ConvexPolygon::BoundingRadius() const {
  double r = 0.0;
  for (const Vec2& v : vertices_) r = std::max(r, Norm(v));
  return r;
}

std::vector<Vec2> ConvexPolygon::Transformed(const Pose2& X_AB) const {
  std::vector<Vec2> out;
  out.reserve(vertices_.size());
  for (const Vec2& v : vertices_) out.push_back(X_AB * v);
  return out;
}

double SignedDistanceToLine(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 d = b - a;
  return -Cross(d, p - a) / Norm(d);
}

double ProjectionParameter(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 d = b - a;
  return Dot(p - a, d) / SquaredNorm(d);
}

double PointSegmentDistance(const Vec2& p, const Vec2& a, const Vec2& b) {
  const double t = std::clamp(ProjectionParameter(p, a, b), 0.0, 1.0);
  return Distance(p, a + t * (b - a));
}

double EdgeSeparation(std::span<const Vec2> a, int edge_a, std::span<const Vec2> b) {
  const int n = static_cast<int>(a.size());
  const Vec2& p = a[edge_a];
  const Vec2& q = a[(edge_a + 1) % n];
  double best = std::numeric_limits<double>::infinity();
  for (const Vec2& v : b) best = std::min(best, SignedDistanceToLine(v, p, q));
  return best;
}

double Separation(std::span<const Vec2> a, std::span<const Vec2> b) {
  double best = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < static_cast<int>(a.size()); ++i)
    best = std::max(best, EdgeSeparation(a, i, b));
  for (int i = 0; i < static_cast<int>(b.size()); ++i)
    best = std::max(best, EdgeSeparation(b, i, a));
  return best;
}

double PolygonDistance(std::span<const Vec2> a, std::span<const Vec2> b) {
  if (Separation(a, b) <= 0.0) return 0.0;
  // Disjoint convex polygons: the closest pair involves a vertex of one and an edge of the other.
  double best = std::numeric_limits<double>::infinity();
  const int na = static_cast<int>(a.size());
  const int nb = static_cast<int>(b.size());
  for (int i = 0; i < na; ++i)
    for (int j = 0; j < nb; ++j)
      best = std::min(best, PointSegmentDistance(a[i], b[j], b[(j + 1) % nb]));
  for (int j = 0; j < nb; ++j)
    for (int i = 0; i < na; ++i)
      best = std::min(best, PointSegmentDistance(b[j], a[i], a[(i + 1) % na]));
  return best;
}

}  // namespace regrasp::geometry
