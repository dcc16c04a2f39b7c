#pragma once
// A lane centre line: a polyline with arc length and a smooth Frenet frame.

#include <cstdint>
#include <optional>
#include <vector>

#include "interplay/sim/geometry.hpp"

namespace interplay::sim {

/// Frenet coordinates relative to one polyline: s along it (m), d to its left (m).
struct FrenetCoord {
  double s_m = 0.0;
  double d_m = 0.0;
};

/// A centre line with cumulative arc length. The normal is interpolated linearly between vertex
/// normals (bisectors), so (s, d) -> (x, y) is continuous across vertices and the projection
/// (x, y) -> (s, d) inverts it exactly (a closed-form quadratic per segment), not just to within the
/// vertex spacing. Valid for |d| below the local radius of curvature.
class Polyline {
 public:
  Polyline() = default;
  /// At least two points, consecutive points distinct (checked; throws std::invalid_argument).
  /// Headings at the ends, when given, set the frame there to the true tangent of the sampled
  /// curve (instead of the first/last chord), so consecutive lanes join without a heading jump.
  explicit Polyline(std::vector<Vec2> points, std::optional<double> start_heading_rad = std::nullopt,
                    std::optional<double> end_heading_rad = std::nullopt);

  const std::vector<Vec2>& points() const { return points_; }
  std::size_t segment_count() const { return points_.size() - 1; }
  double length_m() const { return s_.back(); }
  /// Arc length at vertex i (m).
  double s_at_vertex(std::size_t i) const { return s_[i]; }

  /// Point at (s, d); s is clamped to [0, length] unless extrapolate is set (then the end segments
  /// are extended along their direction).
  Vec2 position(double s_m, double d_m = 0.0, bool extrapolate = false) const;
  /// Heading of the Frenet frame at s (rad): perpendicular to the interpolated normal.
  double heading(double s_m) const;
  /// Signed curvature at s (1/m, > 0 turning left), interpolated between vertices.
  double curvature(double s_m) const;
  /// Position and heading at (s, d) with one segment lookup; extrapolate as in position().
  Pose2 pose(double s_m, double d_m = 0.0, bool extrapolate = false) const;

  /// Projection of p restricted to segment i (u in [0, 1], or beyond at the two ends when
  /// extrapolate is set); empty when no foot point exists on that segment.
  std::optional<FrenetCoord> project_on_segment(std::size_t i, Vec2 p, bool extrapolate = false) const;
  /// Projection on the whole line: the foot point with the smallest |d|. Points beyond the ends
  /// project onto the extended end segments (s < 0 or s > length).
  FrenetCoord project(Vec2 p) const;

  /// The same restricted to segments within `window_m` of s_hint (falls back to project() when
  /// none of them has a foot point): O(window) instead of O(length).
  FrenetCoord project_near(Vec2 p, double s_hint_m, double window_m) const;

  Aabb segment_bounds(std::size_t i) const;
  Aabb bounds() const;

 private:
  std::size_t segment_at(double s_m) const;

  std::vector<Vec2> points_;
  std::vector<double> s_;          // cumulative arc length per vertex
  std::vector<Vec2> normals_;      // unit bisector normal per vertex (left side)
  std::vector<double> curvature_;  // per vertex
  // First segment of each kBucketM-long stretch of s: segment_at() is O(1) on long lanes.
  static constexpr double kBucketM = 2.0;
  std::vector<std::uint32_t> bucket_first_;
};

}  // namespace interplay::sim
