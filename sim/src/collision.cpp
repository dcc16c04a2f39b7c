#include "interplay/sim/collision.hpp"

#include <box2d/b2_collision.h>
#include <box2d/b2_polygon_shape.h>

#include <algorithm>
#include <cmath>

namespace interplay::sim {

namespace {

// Box2D rounds every polygon by b2_polygonRadius (1 cm); shrinking the half extents by it makes
// the rounded box coincide with the true one along its sides (corners rounded by 1 cm).
b2PolygonShape make_shape(const OrientedBox& b) {
  b2PolygonShape s;
  const float r = b2_polygonRadius;
  s.SetAsBox(std::max(0.5f * static_cast<float>(b.length_m) - r, 1e-3f),
             std::max(0.5f * static_cast<float>(b.width_m) - r, 1e-3f));
  return s;
}

Aabb box_bounds(const OrientedBox& b) {
  const double c = std::abs(std::cos(b.pose.heading_rad)), s = std::abs(std::sin(b.pose.heading_rad));
  const double hx = 0.5 * (b.length_m * c + b.width_m * s), hy = 0.5 * (b.length_m * s + b.width_m * c);
  return {{b.pose.position.x - hx, b.pose.position.y - hy}, {b.pose.position.x + hx, b.pose.position.y + hy}};
}

bool aabb_overlap(const Aabb& a, const Aabb& b) {
  return a.min.x <= b.max.x && b.min.x <= a.max.x && a.min.y <= b.max.y && b.min.y <= a.max.y;
}

}  // namespace

bool boxes_overlap(const OrientedBox& a, const OrientedBox& b) {
  if (!aabb_overlap(box_bounds(a), box_bounds(b))) return false;
  // Box2D works in float: both shapes are placed relative to their midpoint so that far from the
  // world origin (20 km roads) the test keeps sub-millimetre precision.
  const Vec2 origin = a.pose.position * 0.5 + b.pose.position * 0.5;
  const b2PolygonShape sa = make_shape(a), sb = make_shape(b);
  const b2Transform ta(b2Vec2(static_cast<float>(a.pose.position.x - origin.x), static_cast<float>(a.pose.position.y - origin.y)),
                       b2Rot(static_cast<float>(a.pose.heading_rad)));
  const b2Transform tb(b2Vec2(static_cast<float>(b.pose.position.x - origin.x), static_cast<float>(b.pose.position.y - origin.y)),
                       b2Rot(static_cast<float>(b.pose.heading_rad)));
  return b2TestOverlap(&sa, 0, &sb, 0, ta, tb);
}

// Broad phase: sort and sweep along the axis on which the boxes spread most. Traffic moves
// little per step, so the order is nearly kept and the insertion sort is linear; only boxes whose
// intervals overlap on that axis reach the narrow phase.
struct CollisionIndex::Impl {
  struct Entry {
    bool live = false;
    OrientedBox box;
    Aabb bounds;
  };
  std::vector<Entry> entries;     // by key
  mutable std::vector<std::int32_t> order;  // live keys sorted by bounds.min on the sweep axis
  mutable bool dirty = true;
  mutable int axis = 0;

  double lo(std::int32_t k) const {
    const Aabb& b = entries[static_cast<std::size_t>(k)].bounds;
    return axis == 0 ? b.min.x : b.min.y;
  }
  double hi(std::int32_t k) const {
    const Aabb& b = entries[static_cast<std::size_t>(k)].bounds;
    return axis == 0 ? b.max.x : b.max.y;
  }

  void refresh() const {
    if (!dirty) return;
    dirty = false;
    // Sweep axis: the larger spread of box centres.
    Aabb spread;
    std::size_t live = 0;
    for (const Entry& e : entries)
      if (e.live) {
        spread.expand(e.box.pose.position);
        ++live;
      }
    const int new_axis = (spread.max.x - spread.min.x) >= (spread.max.y - spread.min.y) ? 0 : 1;
    if (new_axis != axis || order.size() != live) {
      axis = new_axis;
      order.clear();
      for (std::size_t k = 0; k < entries.size(); ++k)
        if (entries[k].live) order.push_back(static_cast<std::int32_t>(k));
    }
    for (std::size_t i = 1; i < order.size(); ++i) {
      const std::int32_t x = order[i];
      const double key = lo(x);
      std::size_t j = i;
      while (j > 0 && (lo(order[j - 1]) > key || (lo(order[j - 1]) == key && order[j - 1] > x))) {
        order[j] = order[j - 1];
        --j;
      }
      order[j] = x;
    }
  }
};

CollisionIndex::CollisionIndex() : impl_(std::make_unique<Impl>()) {}
CollisionIndex::CollisionIndex(const CollisionIndex& other) : impl_(std::make_unique<Impl>(*other.impl_)) {}
CollisionIndex& CollisionIndex::operator=(const CollisionIndex& other) {
  if (this != &other) *impl_ = *other.impl_;
  return *this;
}
CollisionIndex::CollisionIndex(CollisionIndex&&) noexcept = default;
CollisionIndex& CollisionIndex::operator=(CollisionIndex&&) noexcept = default;
CollisionIndex::~CollisionIndex() = default;

void CollisionIndex::update(std::int32_t key, const OrientedBox& box) {
  auto& entries = impl_->entries;
  if (static_cast<std::size_t>(key) >= entries.size()) entries.resize(static_cast<std::size_t>(key) + 1);
  Impl::Entry& e = entries[static_cast<std::size_t>(key)];
  if (!e.live) impl_->order.clear();  // membership changed: rebuild the order
  e.live = true;
  e.box = box;
  e.bounds = box_bounds(box);
  impl_->dirty = true;
}

void CollisionIndex::remove(std::int32_t key) {
  auto& entries = impl_->entries;
  if (static_cast<std::size_t>(key) >= entries.size() || !entries[static_cast<std::size_t>(key)].live) return;
  entries[static_cast<std::size_t>(key)].live = false;
  impl_->order.clear();
  impl_->dirty = true;
}

std::vector<std::int32_t> CollisionIndex::overlapping(const OrientedBox& box, std::int32_t self) const {
  std::vector<std::int32_t> out;
  const Aabb b = box_bounds(box);
  for (std::size_t k = 0; k < impl_->entries.size(); ++k) {
    const Impl::Entry& e = impl_->entries[k];
    if (!e.live || static_cast<std::int32_t>(k) == self || !aabb_overlap(b, e.bounds)) continue;
    if (boxes_overlap(box, e.box)) out.push_back(static_cast<std::int32_t>(k));
  }
  return out;
}

std::vector<std::pair<std::int32_t, std::int32_t>> CollisionIndex::all_pairs() const {
  impl_->refresh();
  std::vector<std::pair<std::int32_t, std::int32_t>> pairs;
  const auto& order = impl_->order;
  for (std::size_t i = 0; i < order.size(); ++i) {
    const double end = impl_->hi(order[i]);
    const Impl::Entry& a = impl_->entries[static_cast<std::size_t>(order[i])];
    for (std::size_t j = i + 1; j < order.size() && impl_->lo(order[j]) <= end; ++j) {
      const Impl::Entry& b = impl_->entries[static_cast<std::size_t>(order[j])];
      if (!aabb_overlap(a.bounds, b.bounds) || !boxes_overlap(a.box, b.box)) continue;
      pairs.emplace_back(std::min(order[i], order[j]), std::max(order[i], order[j]));
    }
  }
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

}  // namespace interplay::sim
