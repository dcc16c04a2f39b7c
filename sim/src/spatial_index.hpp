#pragma once
// Uniform grid over lane segments: the broad phase of every point-to-lane query.

#include <cstdint>
#include <vector>

#include "interplay/sim/geometry.hpp"
#include "interplay/sim/lane_graph.hpp"

namespace interplay::sim {

struct SegmentRef {
  LaneId lane = kNoLane;
  std::uint32_t segment = 0;
  Aabb box;  // segment bounds inflated by half the lane width + kMaxMarginM
};

/// Cells of kCellM x kCellM hold every lane segment whose inflated box touches them (CSR layout).
class SpatialIndex {
 public:
  static constexpr double kCellM = 6.0;
  static constexpr double kMaxMarginM = 2.0;  ///< the largest strip margin a query may ask for

  explicit SpatialIndex(const std::vector<Lane>& lanes);

  /// Segments whose inflated box may contain p (p outside the grid: none).
  template <class F>
  void for_each_near(Vec2 p, F&& f) const {
    const long cx = cell_x(p.x), cy = cell_y(p.y);
    if (cx < 0 || cy < 0 || cx >= nx_ || cy >= ny_) return;
    const std::size_t c = static_cast<std::size_t>(cy * nx_ + cx);
    for (std::uint32_t k = offsets_[c]; k < offsets_[c + 1]; ++k) {
      const SegmentRef& r = refs_[entries_[k]];
      if (p.x >= r.box.min.x && p.x <= r.box.max.x && p.y >= r.box.min.y && p.y <= r.box.max.y) f(r);
    }
  }
  /// Distinct segments in every cell within radius of p (for nearest-lane fallbacks).
  std::vector<const SegmentRef*> within(Vec2 p, double radius_m) const;
  const Aabb& bounds() const { return bounds_; }

 private:
  long cell_x(double x) const { return static_cast<long>(std::floor((x - bounds_.min.x) / kCellM)); }
  long cell_y(double y) const { return static_cast<long>(std::floor((y - bounds_.min.y) / kCellM)); }

  Aabb bounds_;
  long nx_ = 0, ny_ = 0;
  std::vector<SegmentRef> refs_;
  std::vector<std::uint32_t> offsets_;  // per cell, into entries_
  std::vector<std::uint32_t> entries_;  // indices into refs_
};

}  // namespace interplay::sim
