#include "interplay/sim/collision.hpp"

#include <box2d/b2_collision.h>
#include <box2d/b2_dynamic_tree.h>
#include <box2d/b2_polygon_shape.h>

#include <algorithm>
#include <cmath>
#include <unordered_map>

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

// Box2D works in float: shapes are placed relative to a shared origin near both boxes so that far
// from the world origin (20 km roads) the test keeps millimetre precision.
bool overlap_near(const OrientedBox& a, const OrientedBox& b, Vec2 origin) {
  const b2PolygonShape sa = make_shape(a), sb = make_shape(b);
  const b2Transform ta(b2Vec2(static_cast<float>(a.pose.position.x - origin.x), static_cast<float>(a.pose.position.y - origin.y)),
                       b2Rot(static_cast<float>(a.pose.heading_rad)));
  const b2Transform tb(b2Vec2(static_cast<float>(b.pose.position.x - origin.x), static_cast<float>(b.pose.position.y - origin.y)),
                       b2Rot(static_cast<float>(b.pose.heading_rad)));
  return b2TestOverlap(&sa, 0, &sb, 0, ta, tb);
}

Aabb box_bounds(const OrientedBox& b) {
  const double c = std::abs(std::cos(b.pose.heading_rad)), s = std::abs(std::sin(b.pose.heading_rad));
  const double hx = 0.5 * (b.length_m * c + b.width_m * s), hy = 0.5 * (b.length_m * s + b.width_m * c);
  return {{b.pose.position.x - hx, b.pose.position.y - hy}, {b.pose.position.x + hx, b.pose.position.y + hy}};
}

b2AABB to_b2(const Aabb& a) {
  b2AABB r;
  r.lowerBound.Set(static_cast<float>(a.min.x), static_cast<float>(a.min.y));
  r.upperBound.Set(static_cast<float>(a.max.x), static_cast<float>(a.max.y));
  return r;
}

}  // namespace

bool boxes_overlap(const OrientedBox& a, const OrientedBox& b) {
  return overlap_near(a, b, a.pose.position * 0.5 + b.pose.position * 0.5);
}

struct CollisionIndex::Impl {
  b2DynamicTree tree;
  struct Entry {
    std::int32_t proxy = -1;
    OrientedBox box;
  };
  std::vector<Entry> entries;  // by key

  struct Collector {
    const Impl* impl;
    const OrientedBox* box;
    std::int32_t self;
    std::vector<std::int32_t>* out;
    bool QueryCallback(std::int32_t proxy) {
      const auto key = static_cast<std::int32_t>(reinterpret_cast<std::intptr_t>(impl->tree.GetUserData(proxy)));
      if (key != self && boxes_overlap(*box, impl->entries[static_cast<std::size_t>(key)].box)) out->push_back(key);
      return true;
    }
  };
};

CollisionIndex::CollisionIndex() : impl_(std::make_unique<Impl>()) {}
CollisionIndex::CollisionIndex(CollisionIndex&&) noexcept = default;
CollisionIndex& CollisionIndex::operator=(CollisionIndex&&) noexcept = default;
CollisionIndex::~CollisionIndex() = default;

void CollisionIndex::update(std::int32_t key, const OrientedBox& box) {
  auto& entries = impl_->entries;
  if (static_cast<std::size_t>(key) >= entries.size()) entries.resize(static_cast<std::size_t>(key) + 1);
  Impl::Entry& e = entries[static_cast<std::size_t>(key)];
  const b2AABB aabb = to_b2(box_bounds(box));
  if (e.proxy < 0) {
    e.proxy = impl_->tree.CreateProxy(aabb, reinterpret_cast<void*>(static_cast<std::intptr_t>(key)));
  } else {
    const Vec2 d = box.pose.position - e.box.pose.position;
    impl_->tree.MoveProxy(e.proxy, aabb, b2Vec2(static_cast<float>(d.x), static_cast<float>(d.y)));
  }
  e.box = box;
}

void CollisionIndex::remove(std::int32_t key) {
  auto& entries = impl_->entries;
  if (static_cast<std::size_t>(key) >= entries.size() || entries[static_cast<std::size_t>(key)].proxy < 0) return;
  impl_->tree.DestroyProxy(entries[static_cast<std::size_t>(key)].proxy);
  entries[static_cast<std::size_t>(key)].proxy = -1;
}

std::vector<std::int32_t> CollisionIndex::overlapping(const OrientedBox& box, std::int32_t self) const {
  std::vector<std::int32_t> out;
  Impl::Collector c{impl_.get(), &box, self, &out};
  impl_->tree.Query(&c, to_b2(box_bounds(box)));
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<std::pair<std::int32_t, std::int32_t>> CollisionIndex::all_pairs() const {
  std::vector<std::pair<std::int32_t, std::int32_t>> pairs;
  std::vector<std::int32_t> hits;
  for (std::size_t k = 0; k < impl_->entries.size(); ++k) {
    const Impl::Entry& e = impl_->entries[k];
    if (e.proxy < 0) continue;
    hits.clear();
    Impl::Collector c{impl_.get(), &e.box, static_cast<std::int32_t>(k), &hits};
    impl_->tree.Query(&c, to_b2(box_bounds(e.box)));
    for (std::int32_t h : hits)
      if (h > static_cast<std::int32_t>(k)) pairs.emplace_back(static_cast<std::int32_t>(k), h);
  }
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

}  // namespace interplay::sim
