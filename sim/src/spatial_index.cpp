#include "spatial_index.hpp"

#include <algorithm>

namespace interplay::sim {

SpatialIndex::SpatialIndex(const std::vector<Lane>& lanes) {
  for (const Lane& lane : lanes) {
    const double pad = 0.5 * lane.width_m + kMaxMarginM;
    for (std::size_t i = 0; i < lane.centre.segment_count(); ++i) {
      SegmentRef r{lane.id, static_cast<std::uint32_t>(i), lane.centre.segment_bounds(i).inflated(pad)};
      bounds_.expand(r.box);
      refs_.push_back(r);
    }
  }
  if (refs_.empty()) {
    offsets_.assign(1, 0);
    return;
  }
  nx_ = cell_x(bounds_.max.x) + 1;
  ny_ = cell_y(bounds_.max.y) + 1;
  const std::size_t cells = static_cast<std::size_t>(nx_ * ny_);
  // Two passes: count per cell, then fill (compressed rows, no per-cell vectors).
  std::vector<std::uint32_t> counts(cells + 1, 0);
  auto for_cells = [&](const Aabb& b, auto&& fn) {
    const long x0 = cell_x(b.min.x), x1 = std::min(nx_ - 1, cell_x(b.max.x));
    const long y0 = cell_y(b.min.y), y1 = std::min(ny_ - 1, cell_y(b.max.y));
    for (long y = std::max(0L, y0); y <= y1; ++y)
      for (long x = std::max(0L, x0); x <= x1; ++x) fn(static_cast<std::size_t>(y * nx_ + x));
  };
  for (const SegmentRef& r : refs_) for_cells(r.box, [&](std::size_t c) { ++counts[c + 1]; });
  for (std::size_t c = 0; c < cells; ++c) counts[c + 1] += counts[c];
  offsets_ = counts;
  entries_.resize(offsets_.back());
  std::vector<std::uint32_t> fill(offsets_.begin(), offsets_.end() - 1);
  for (std::uint32_t k = 0; k < refs_.size(); ++k)
    for_cells(refs_[k].box, [&](std::size_t c) { entries_[fill[c]++] = k; });
}

std::vector<const SegmentRef*> SpatialIndex::within(Vec2 p, double radius_m) const {
  std::vector<std::uint32_t> ids;
  if (refs_.empty()) return {};
  const long x0 = std::max(0L, cell_x(p.x - radius_m)), x1 = std::min(nx_ - 1, cell_x(p.x + radius_m));
  const long y0 = std::max(0L, cell_y(p.y - radius_m)), y1 = std::min(ny_ - 1, cell_y(p.y + radius_m));
  for (long y = y0; y <= y1; ++y)
    for (long x = x0; x <= x1; ++x) {
      const std::size_t c = static_cast<std::size_t>(y * nx_ + x);
      ids.insert(ids.end(), entries_.begin() + offsets_[c], entries_.begin() + offsets_[c + 1]);
    }
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  std::vector<const SegmentRef*> out;
  out.reserve(ids.size());
  for (std::uint32_t k : ids) out.push_back(&refs_[k]);
  return out;
}

}  // namespace interplay::sim
