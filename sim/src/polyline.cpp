#include "interplay/sim/polyline.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace interplay::sim {

namespace {
constexpr double kSegmentTolerance = 1e-9;  // slack on u in [0, 1] so vertex points are not lost
}

Polyline::Polyline(std::vector<Vec2> points, std::optional<double> start_heading_rad,
                   std::optional<double> end_heading_rad)
    : points_(std::move(points)) {
  if (points_.size() < 2) throw std::invalid_argument("a polyline needs at least two points");
  const std::size_t n = points_.size();
  s_.assign(n, 0.0);
  for (std::size_t i = 1; i < n; ++i) {
    const double len = distance(points_[i - 1], points_[i]);
    if (!(len > 1e-9)) throw std::invalid_argument("a polyline has two coincident consecutive points");
    s_[i] = s_[i - 1] + len;
  }
  // Vertex normals: the end vertices take their segment's normal (so extrapolation is exact), the
  // interior ones the bisector of the two adjacent segment normals.
  std::vector<Vec2> seg_normal(n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i) seg_normal[i] = left_normal(normalized(points_[i + 1] - points_[i]));
  normals_.resize(n);
  normals_.front() = start_heading_rad ? left_normal(unit_from_heading(*start_heading_rad)) : seg_normal.front();
  normals_.back() = end_heading_rad ? left_normal(unit_from_heading(*end_heading_rad)) : seg_normal.back();
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const Vec2 b = seg_normal[i - 1] + seg_normal[i];
    if (norm(b) < 1e-6) throw std::invalid_argument("a polyline turns back on itself");
    normals_[i] = normalized(b);
  }
  const auto buckets = static_cast<std::size_t>(s_.back() / kBucketM) + 1;
  bucket_first_.resize(buckets);
  std::size_t seg = 0;
  for (std::size_t b = 0; b < buckets; ++b) {
    const double sb = static_cast<double>(b) * kBucketM;
    while (seg + 2 < n && s_[seg + 1] <= sb) ++seg;
    bucket_first_[b] = static_cast<std::uint32_t>(seg);
  }
  curvature_.assign(n, 0.0);
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const Vec2 t0 = points_[i] - points_[i - 1];
    const Vec2 t1 = points_[i + 1] - points_[i];
    const double turn = std::atan2(cross(t0, t1), dot(t0, t1));
    curvature_[i] = turn / (0.5 * (s_[i + 1] - s_[i - 1]));
  }
  if (n > 2) {
    curvature_.front() = curvature_[1];
    curvature_.back() = curvature_[n - 2];
  }
}

std::size_t Polyline::segment_at(double s_m) const {
  if (!(s_m > 0.0)) return 0;
  const std::size_t last = segment_count() - 1;
  const auto b = static_cast<std::size_t>(s_m / kBucketM);
  if (b >= bucket_first_.size()) return last;
  std::size_t i = bucket_first_[b];
  while (i < last && s_[i + 1] <= s_m) ++i;
  return i;
}

Vec2 Polyline::position(double s_m, double d_m, bool extrapolate) const {
  if (!extrapolate) s_m = std::clamp(s_m, 0.0, length_m());
  const std::size_t i = segment_at(s_m);
  const double len = s_[i + 1] - s_[i];
  const double u = (s_m - s_[i]) / len;
  const double uc = std::clamp(u, 0.0, 1.0);  // the normal stays constant beyond the ends
  const Vec2 base = points_[i] + (points_[i + 1] - points_[i]) * u;
  const Vec2 n = normalized(normals_[i] + (normals_[i + 1] - normals_[i]) * uc);
  return base + n * d_m;
}

double Polyline::heading(double s_m) const {
  s_m = std::clamp(s_m, 0.0, length_m());
  const std::size_t i = segment_at(s_m);
  const double u = (s_m - s_[i]) / (s_[i + 1] - s_[i]);
  const Vec2 n = normals_[i] + (normals_[i + 1] - normals_[i]) * u;
  return std::atan2(-n.x, n.y);  // tangent = normal rotated by -90 degrees
}

double Polyline::curvature(double s_m) const {
  s_m = std::clamp(s_m, 0.0, length_m());
  const std::size_t i = segment_at(s_m);
  const double u = (s_m - s_[i]) / (s_[i + 1] - s_[i]);
  return curvature_[i] + (curvature_[i + 1] - curvature_[i]) * u;
}

Pose2 Polyline::pose(double s_m, double d_m, bool extrapolate) const {
  if (!extrapolate) s_m = std::clamp(s_m, 0.0, length_m());
  const std::size_t i = segment_at(s_m);
  const double u = (s_m - s_[i]) / (s_[i + 1] - s_[i]);
  const double uc = std::clamp(u, 0.0, 1.0);
  const Vec2 n_raw = normals_[i] + (normals_[i + 1] - normals_[i]) * uc;
  const Vec2 n = normalized(n_raw);
  return {points_[i] + (points_[i + 1] - points_[i]) * u + n * d_m, std::atan2(-n.x, n.y)};
}

std::optional<FrenetCoord> Polyline::project_on_segment(std::size_t i, Vec2 p, bool extrapolate) const {
  // Find u with (p - P(u)) parallel to N(u), P(u) = p_i + u e, N(u) = n_i + u (n_{i+1} - n_i):
  // cross(N(u), r - u e) = 0 is the quadratic A u^2 + B u + C = 0 below.
  const Vec2 e = points_[i + 1] - points_[i];
  const Vec2 n0 = normals_[i];
  const Vec2 dn = normals_[i + 1] - normals_[i];
  const Vec2 r = p - points_[i];
  const double a = -cross(dn, e);
  const double b = cross(dn, r) - cross(n0, e);
  const double c = cross(n0, r);

  const double lo = (extrapolate && i == 0) ? -std::numeric_limits<double>::infinity() : -kSegmentTolerance;
  const double hi = (extrapolate && i + 1 == segment_count()) ? std::numeric_limits<double>::infinity()
                                                              : 1.0 + kSegmentTolerance;
  double roots[2];
  int count = 0;
  if (std::abs(a) <= 1e-12 * std::abs(b)) {
    if (b == 0.0) return std::nullopt;
    roots[count++] = -c / b;
  } else {
    const double disc = b * b - 4.0 * a * c;
    if (disc < 0.0) return std::nullopt;
    // Numerically stable pair of roots.
    const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
    roots[count++] = q / a;
    if (q != 0.0) roots[count++] = c / q;
  }
  std::optional<FrenetCoord> best;
  for (int k = 0; k < count; ++k) {
    const double u = roots[k];
    if (!(u >= lo && u <= hi)) continue;
    const double uc = std::clamp(u, 0.0, 1.0);
    const Vec2 n = normalized(n0 + dn * uc);
    const double d = dot(r - e * u, n);
    const FrenetCoord f{s_[i] + u * (s_[i + 1] - s_[i]), d};
    if (!best || std::abs(f.d_m) < std::abs(best->d_m)) best = f;
  }
  return best;
}

FrenetCoord Polyline::project(Vec2 p) const {
  std::optional<FrenetCoord> best;
  for (std::size_t i = 0; i < segment_count(); ++i) {
    const auto f = project_on_segment(i, p, true);
    if (f && (!best || std::abs(f->d_m) < std::abs(best->d_m))) best = f;
  }
  if (best) return *best;
  // Only reachable far outside the frame's valid band: fall back to the nearest vertex.
  std::size_t nearest = 0;
  for (std::size_t i = 1; i < points_.size(); ++i)
    if (distance(points_[i], p) < distance(points_[nearest], p)) nearest = i;
  const Vec2 r = p - points_[nearest];
  return {s_[nearest], std::copysign(norm(r), dot(r, normals_[nearest]))};
}

FrenetCoord Polyline::project_near(Vec2 p, double s_hint_m, double window_m) const {
  const std::size_t first = segment_at(s_hint_m - window_m);
  const std::size_t last = segment_at(s_hint_m + window_m);
  std::optional<FrenetCoord> best;
  for (std::size_t i = first; i <= last; ++i) {
    const auto f = project_on_segment(i, p, true);
    if (f && (!best || std::abs(f->d_m) < std::abs(best->d_m))) best = f;
  }
  return best ? *best : project(p);
}

Aabb Polyline::segment_bounds(std::size_t i) const {
  Aabb b;
  b.expand(points_[i]);
  b.expand(points_[i + 1]);
  return b;
}

Aabb Polyline::bounds() const {
  Aabb b;
  for (const Vec2& p : points_) b.expand(p);
  return b;
}

}  // namespace interplay::sim
