#include "regrasp/geometry/polygon.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <regex>

#include "regrasp/base/check.h"

namespace regrasp::geometry {
namespace {

constexpr double kTol = 1e-12;
const std::vector<Vec2> kUnitSquare = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};

std::string Problem(std::vector<Vec2> v) {
  auto p = FindPolygonProblem(v);
  return p ? *p : std::string("(valid)");
}

// Each kind of invalid polygon gets its own message; valid ones pass.
TEST(PolygonValidationTest, EveryProblemHasItsMessage) {
  EXPECT_EQ(Problem(kUnitSquare), "(valid)");
  EXPECT_EQ(Problem({{0, 0}, {1, 0}}), "a polygon needs at least 3 vertices, got 2");
  EXPECT_EQ(Problem({{0, 0}, {1, 0}, {1, 0}, {0, 1}}),
            "vertices 1 and 2 are the same point (1, 0)");
  EXPECT_EQ(Problem({{0, 0}, {1, 0}, {2, 0}, {1, 1}}),
            "vertices 0, 1 and 2 are collinear (remove vertex 1)");
  EXPECT_EQ(Problem({{0, 0}, {1, 1}, {1, 0}, {0, 1}}),
            "edges cross each other (the polygon is not simple)");
  EXPECT_EQ(Problem({{0, 0}, {0, 1}, {1, 1}, {1, 0}}),
            "vertices are clockwise; list them counter-clockwise");
  EXPECT_EQ(Problem({{0, 0}, {2, 0}, {1, 0.5}, {2, 2}, {0, 2}}), "not convex at vertex 2 (1, 0.5)");
  EXPECT_EQ(Problem({{0, 0}, {1, 0}, {0, std::numeric_limits<double>::quiet_NaN()}}),
            "vertex 2 is not finite");
}

// Exact predicates: a vertex 1e-300 off a line is not collinear, one exactly on it is.
TEST(PolygonValidationTest, ExactPredicatesSeeTinyTurns) {
  EXPECT_EQ(Problem({{0, 0}, {0.5, -1e-300}, {1, 0}, {0, 1}}), "(valid)");
  EXPECT_EQ(Problem({{0, 0}, {0.5, 0}, {1, 0}, {0, 1}}),
            "vertices 0, 1 and 2 are collinear (remove vertex 1)");
  // A right turn of 0.01 in a cross product of magnitude 1e8: still seen exactly.
  EXPECT_EQ(Problem({{0, 0}, {1e8, 1}, {2e8, 1.9999999999}, {0, 1e8}}),
            "not convex at vertex 1 (1e+08, 1)");
}

// Constructing an invalid ConvexPolygon throws InputError with the problem.
TEST(ConvexPolygonTest, InvalidThrowsInputError) {
  EXPECT_THROW(ConvexPolygon({{0, 0}, {0, 1}, {1, 1}}), base::InputError);
  EXPECT_NO_THROW(ConvexPolygon({{0, 0}, {1, 0}, {0, 1}}));
}

// Normals, edge lengths and radius of the unit square by hand.
TEST(ConvexPolygonTest, QueriesOfUnitSquare) {
  const ConvexPolygon sq(kUnitSquare);
  EXPECT_EQ(sq.size(), 4);
  EXPECT_NEAR(sq.OutwardNormal(0).x, 0.0, kTol);
  EXPECT_NEAR(sq.OutwardNormal(0).y, -1.0, kTol);
  EXPECT_NEAR(sq.OutwardNormal(1).x, 1.0, kTol);
  EXPECT_NEAR(sq.OutwardNormal(3).x, -1.0, kTol);
  EXPECT_NEAR(sq.EdgeLength(2), 1.0, kTol);
  EXPECT_NEAR(sq.BoundingRadius(), std::sqrt(2.0), kTol);
  EXPECT_EQ(sq.vertex(5), (Vec2{1, 0}));
  EXPECT_EQ(sq.vertex(-1), (Vec2{0, 1}));
  const auto moved = sq.Transformed(Pose2(Vec2{10, 0}, kPi / 2));
  EXPECT_NEAR(moved[1].x, 10.0, kTol);
  EXPECT_NEAR(moved[1].y, 1.0, kTol);
}

// Signed distance is positive outside a CCW edge; projection parameter and segment distance.
TEST(PolygonQueriesTest, PointLineAndSegmentByHand) {
  const Vec2 a{0, 0}, b{2, 0};
  EXPECT_NEAR(SignedDistanceToLine({1, -3}, a, b), 3.0, kTol);  // below a CCW bottom edge: outside
  EXPECT_NEAR(SignedDistanceToLine({1, 0.5}, a, b), -0.5, kTol);
  EXPECT_NEAR(ProjectionParameter({1.5, 7}, a, b), 0.75, kTol);
  EXPECT_NEAR(PointSegmentDistance({1, 2}, a, b), 2.0, kTol);
  EXPECT_NEAR(PointSegmentDistance({5, 4}, a, b), 5.0, kTol);  // nearest the end point (2, 0)
  EXPECT_NEAR(PointSegmentDistance({-3, 0}, a, b), 3.0, kTol);
}

// Separation: gap, touching, and penetration depth of two unit squares.
TEST(PolygonQueriesTest, SeparationOfSquares) {
  const ConvexPolygon sq(kUnitSquare);
  const auto a = sq.vertices();
  EXPECT_NEAR(Separation(a, sq.Transformed(Pose2(Vec2{1.5, 0}, 0))), 0.5, kTol);
  EXPECT_NEAR(Separation(a, sq.Transformed(Pose2(Vec2{1.0, 0.3}, 0))), 0.0, kTol);
  EXPECT_NEAR(Separation(a, sq.Transformed(Pose2(Vec2{0.8, 0.1}, 0))), -0.2, kTol);
  // Diagonal offset: the separating axis is still an edge normal (SAT <= distance).
  const auto diag = sq.Transformed(Pose2(Vec2{2, 2}, 0));
  EXPECT_NEAR(Separation(a, diag), 1.0, kTol);
  EXPECT_NEAR(PolygonDistance(a, diag), std::sqrt(2.0), kTol);
  EXPECT_DOUBLE_EQ(PolygonDistance(a, sq.Transformed(Pose2(Vec2{0.5, 0.5}, 0))), 0.0);
}

// PolygonDistance agrees with a dense boundary-sampling brute force on random triangle pairs.
TEST(PolygonQueriesTest, DistanceMatchesBoundarySampling) {
  std::mt19937_64 rng(12345);
  auto uniform = [&rng](double lo, double hi) {
    return lo + (hi - lo) * (static_cast<double>(rng() >> 11) * 0x1.0p-53);
  };
  const ConvexPolygon tri({{0, 0}, {3, 0}, {1, 2}});
  for (int trial = 0; trial < 50; ++trial) {
    const auto a = tri.Transformed(Pose2(Vec2{0, 0}, uniform(-3, 3)));
    const auto b = tri.Transformed(Pose2(Vec2{uniform(4, 8), uniform(-4, 4)}, uniform(-3, 3)));
    if (Separation(a, b) <= 0) continue;
    double brute = std::numeric_limits<double>::infinity();
    constexpr int kSamples = 400;
    for (int i = 0; i < 3; ++i)
      for (int s = 0; s <= kSamples; ++s) {
        const Vec2 p = a[i] + (a[(i + 1) % 3] - a[i]) * (double(s) / kSamples);
        for (int j = 0; j < 3; ++j)
          brute = std::min(brute, PointSegmentDistance(p, b[j], b[(j + 1) % 3]));
      }
    const double d = PolygonDistance(a, b);
    EXPECT_LE(d, brute + 1e-12);
    EXPECT_NEAR(d, brute, 1e-3);  // sampling resolution: edge length / 400
  }
}

}  // namespace
}  // namespace regrasp::geometry
