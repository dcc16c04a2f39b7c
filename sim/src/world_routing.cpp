// World: routes. Where a car goes next along its planned lanes, and re-planning when it leaves them.

#include "world_impl.hpp"

namespace interplay::sim {

LaneId World::Impl::route_next(const Vehicle& v) const {
  if (v.route_pos >= 0 && v.route_pos + 1 < static_cast<int>(v.route.size())) {
    const LaneId n = v.route[static_cast<std::size_t>(v.route_pos + 1)];
    const Lane& l = g->lane(v.lane);
    if (std::find(l.successors.begin(), l.successors.end(), n) != l.successors.end()) return n;
    return kNoLane;  // the route continues by a lane change
  }
  if (v.route_pos >= 0) return kNoLane;  // end of route
  return g->next_lane(v.lane);
}

bool World::Impl::at_route_end(const Vehicle& v) const {
  return v.route_pos >= 0 && v.route_pos + 1 == static_cast<int>(v.route.size());
}

void World::Impl::sync_route(Vehicle& v) {
  if (v.route.empty()) {  // free driving: straight on at every branch
    v.route_pos = -1;
    return;
  }
  const auto it = std::find(v.route.begin() + std::max(0, v.route_pos), v.route.end(), v.lane);
  if (it != v.route.end()) {
    v.route_pos = static_cast<int>(it - v.route.begin());
    return;
  }
  const auto it2 = std::find(v.route.begin(), v.route.end(), v.lane);
  if (it2 != v.route.end()) {
    v.route_pos = static_cast<int>(it2 - v.route.begin());
    return;
  }
  // Off the planned lanes. A traffic car's destination is its exit road, any lane of it: re-plan
  // to the lane of that road that needs the fewest lane changes (none, when the car is on it).
  const LaneId dest = v.route.empty() ? kNoLane : v.route.back();
  if (!v.ego && dest != kNoLane && !g->lane(dest).road.empty()) {
    std::vector<LaneId> best;
    int best_changes = 1 << 30;
    for (const Lane& cand : g->lanes()) {
      if (cand.road != g->lane(dest).road) continue;
      std::vector<LaneId> r = g->shortest_route(v.lane, cand.id);
      if (r.empty()) continue;
      const int changes = g->lane_changes(r);
      if (changes < best_changes || (changes == best_changes && r.size() < best.size())) {
        best = std::move(r);
        best_changes = changes;
      }
    }
    if (!best.empty()) {
      v.route = std::move(best);
      v.route_pos = 0;
      return;
    }
  }
  std::vector<LaneId> r = dest == kNoLane ? std::vector<LaneId>{} : g->shortest_route(v.lane, dest);
  if (r.empty()) r = {v.lane};
  v.route = std::move(r);
  v.route_pos = 0;
}

}  // namespace interplay::sim
