// Vec2: a 2-D vector or point, in the scene's length unit. The frame is carried by the
// variable's name (docs/notation.md): p_WC is point C in world frame W, n_C_W a unit normal
// expressed in W.
#pragma once

#include <cmath>

namespace regrasp::geometry {

struct Vec2 {
  double x = 0.0;
  double y = 0.0;

  constexpr Vec2() = default;
  constexpr Vec2(double x_in, double y_in) : x(x_in), y(y_in) {}

  constexpr Vec2 operator+(const Vec2& o) const { return {x + o.x, y + o.y}; }
  constexpr Vec2 operator-(const Vec2& o) const { return {x - o.x, y - o.y}; }
  constexpr Vec2 operator-() const { return {-x, -y}; }
  constexpr Vec2 operator*(double s) const { return {x * s, y * s}; }
  constexpr Vec2 operator/(double s) const { return {x / s, y / s}; }
  constexpr Vec2& operator+=(const Vec2& o) {
    x += o.x;
    y += o.y;
    return *this;
  }
  constexpr Vec2& operator-=(const Vec2& o) {
    x -= o.x;
    y -= o.y;
    return *this;
  }
  constexpr bool operator==(const Vec2&) const = default;
};

constexpr Vec2 operator*(double s, const Vec2& v) { return {s * v.x, s * v.y}; }
constexpr double Dot(const Vec2& a, const Vec2& b) { return a.x * b.x + a.y * b.y; }
/// The z component of the 3-D cross product (a, 0) x (b, 0): positive when b is CCW of a.
constexpr double Cross(const Vec2& a, const Vec2& b) { return a.x * b.y - a.y * b.x; }
/// a rotated by +90 degrees.
constexpr Vec2 Perp(const Vec2& a) { return {-a.y, a.x}; }
/// |a|. sqrt(x^2 + y^2) rather than std::hypot: scene coordinates are bounded (<= 1e6), so the
/// overflow hypot guards against cannot happen, and this is on every hot path.
inline double Norm(const Vec2& a) { return std::sqrt(a.x * a.x + a.y * a.y); }
constexpr double SquaredNorm(const Vec2& a) { return a.x * a.x + a.y * a.y; }
inline double Distance(const Vec2& a, const Vec2& b) { return Norm(a - b); }
/// a / |a|. Precondition (checked by callers): |a| > 0.
inline Vec2 Normalized(const Vec2& a) { return a / Norm(a); }

}  // namespace regrasp::geometry
