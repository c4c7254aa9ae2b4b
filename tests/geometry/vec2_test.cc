#include "regrasp/geometry/vec2.h"

#include <gtest/gtest.h>

namespace regrasp::geometry {
namespace {

// Arithmetic, dot and cross products against hand-computed values.
TEST(Vec2Test, ArithmeticMatchesHandCalculation) {
  const Vec2 a{3, 4};
  const Vec2 b{-1, 2};
  EXPECT_EQ(a + b, (Vec2{2, 6}));
  EXPECT_EQ(a - b, (Vec2{4, 2}));
  EXPECT_EQ(2.0 * a, (Vec2{6, 8}));
  EXPECT_EQ(a / 2.0, (Vec2{1.5, 2}));
  EXPECT_DOUBLE_EQ(Dot(a, b), 5.0);
  EXPECT_DOUBLE_EQ(Cross(a, b), 10.0);   // 3*2 - 4*(-1)
  EXPECT_DOUBLE_EQ(Cross(b, a), -10.0);  // anti-symmetric
  EXPECT_EQ(Perp(Vec2{1, 0}), (Vec2{0, 1}));
}

// Norm, distance and normalisation of a 3-4-5 triangle.
TEST(Vec2Test, NormOfThreeFourFive) {
  EXPECT_DOUBLE_EQ(Norm(Vec2{3, 4}), 5.0);
  EXPECT_DOUBLE_EQ(SquaredNorm(Vec2{3, 4}), 25.0);
  EXPECT_DOUBLE_EQ(Distance(Vec2{1, 1}, Vec2{4, 5}), 5.0);
  const Vec2 u = Normalized(Vec2{3, 4});
  EXPECT_NEAR(u.x, 0.6, 1e-15);
  EXPECT_NEAR(u.y, 0.8, 1e-15);
}

}  // namespace
}  // namespace regrasp::geometry
