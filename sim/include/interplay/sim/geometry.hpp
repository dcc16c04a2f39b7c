#pragma once
// Plane geometry shared by every module: SI units, x east / y north, heading counter-clockwise from +x.

#include <cmath>
#include <numbers>

namespace interplay::sim {

/// A point or vector in the world plane (m).
struct Vec2 {
  double x = 0.0;
  double y = 0.0;

  constexpr Vec2 operator+(Vec2 o) const { return {x + o.x, y + o.y}; }
  constexpr Vec2 operator-(Vec2 o) const { return {x - o.x, y - o.y}; }
  constexpr Vec2 operator*(double k) const { return {x * k, y * k}; }
  constexpr Vec2 operator-() const { return {-x, -y}; }
  constexpr bool operator==(const Vec2&) const = default;
};

constexpr Vec2 operator*(double k, Vec2 v) { return v * k; }
constexpr double dot(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }
/// z component of the 3-D cross product; > 0 when b is counter-clockwise of a.
constexpr double cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }
inline double norm(Vec2 a) { return std::hypot(a.x, a.y); }
inline double distance(Vec2 a, Vec2 b) { return norm(a - b); }
inline Vec2 normalized(Vec2 a) {
  const double n = norm(a);
  return n > 0.0 ? a * (1.0 / n) : Vec2{};
}
/// The vector rotated by +90 degrees (the left normal of a direction).
constexpr Vec2 left_normal(Vec2 a) { return {-a.y, a.x}; }
inline Vec2 unit_from_heading(double heading_rad) { return {std::cos(heading_rad), std::sin(heading_rad)}; }
inline double heading_of(Vec2 a) { return std::atan2(a.y, a.x); }

/// Wraps an angle to (-pi, pi].
inline double wrap_angle(double a) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  a = std::fmod(a + std::numbers::pi, kTwoPi);
  if (a <= 0.0) a += kTwoPi;
  return a - std::numbers::pi;
}

constexpr double deg_to_rad(double deg) { return deg * std::numbers::pi / 180.0; }
constexpr double rad_to_deg(double rad) { return rad * 180.0 / std::numbers::pi; }

/// Position and heading in the world frame.
struct Pose2 {
  Vec2 position;
  double heading_rad = 0.0;
};

/// Axis-aligned box (m), used for spatial indexing and picture extents.
struct Aabb {
  Vec2 min{1e300, 1e300};
  Vec2 max{-1e300, -1e300};

  void expand(Vec2 p) {
    min = {std::fmin(min.x, p.x), std::fmin(min.y, p.y)};
    max = {std::fmax(max.x, p.x), std::fmax(max.y, p.y)};
  }
  void expand(const Aabb& o) {
    expand(o.min);
    expand(o.max);
  }
  Aabb inflated(double m) const { return {{min.x - m, min.y - m}, {max.x + m, max.y + m}}; }
  bool empty() const { return min.x > max.x; }
};

}  // namespace interplay::sim
