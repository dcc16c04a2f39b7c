// World: traffic from another simulator (the SUMO world). Its cars are placed, not driven: the
// pose, speed and acceleration are the other simulator's, the lane and s come from our lane graph,
// so everything that reads the World (observation, collisions, events, the rule-based ego's
// leaders) sees them as it sees its own cars.

#include <map>

#include "world_impl.hpp"

namespace interplay::sim {

namespace {

// SUMO names a lane EDGE_INDEX (index 0 rightmost, as ours); ours are ROAD/INDEX. Internal
// junction lanes (":J_0_0") have no counterpart: there the geometry decides.
std::string our_lane_name(const std::string& sumo_lane) {
  if (sumo_lane.empty() || sumo_lane[0] == ':') return "";
  const auto u = sumo_lane.rfind('_');
  if (u == std::string::npos || u + 1 >= sumo_lane.size()) return "";
  return sumo_lane.substr(0, u) + "/" + sumo_lane.substr(u + 1);
}

// The flow of a SUMO vehicle "FLOW.N" (-1: not one of the scenario's flows).
int flow_of(const Scenario& sc, const std::string& id) {
  const auto dot = id.rfind('.');
  if (dot == std::string::npos) return -1;
  const std::string f = id.substr(0, dot);
  for (std::size_t k = 0; k < sc.traffic.flows.size(); ++k)
    if (sc.traffic.flows[k].id == f) return static_cast<int>(k);
  return -1;
}

}  // namespace

void World::Impl::place_external(Vehicle& v, const ExternalVehicle& x) {
  v.length = x.length_m;
  v.width = x.width_m;
  v.v = x.speed_mps;
  v.a = x.accel_mps2;
  const Vec2 dir = unit_from_heading(x.heading_rad);
  v.pose = {x.front - dir * (0.5 * v.length), x.heading_rad};
  // Rank the lanes whose strip holds the front: the one the other simulator names, then the car's
  // last lane, its successors, its neighbours, any other; within a rank the smaller |d|. Lanes
  // pointing more than 90 degrees away from the car are never taken.
  const std::optional<LaneId> named = [&]() -> std::optional<LaneId> {
    const std::string n = our_lane_name(x.lane);
    return n.empty() ? std::nullopt : g->find_lane(n);
  }();
  const auto rank_of = [&](LaneId l) {
    if (named && l == *named) return 0;
    if (v.lane == kNoLane) return 4;
    if (l == v.lane) return 1;
    const Lane& last = g->lane(v.lane);
    if (std::find(last.successors.begin(), last.successors.end(), l) != last.successors.end()) return 2;
    if (l == last.left || l == last.right) return 3;
    return 4;
  };
  const auto all = g->project_all(x.front, 0.5);
  const LanePoint* best = nullptr;
  int best_rank = 1 << 30;
  for (const LanePoint& lp : all) {
    const double herr = std::abs(wrap_angle(g->lane(lp.lane).centre.heading(lp.s_m) - x.heading_rad));
    if (herr > 0.5 * std::numbers::pi) continue;
    const int rank = rank_of(lp.lane);
    if (!best || rank < best_rank || (rank == best_rank && std::abs(lp.d_m) < std::abs(best->d_m))) {
      best = &lp;
      best_rank = rank;
    }
  }
  std::optional<LanePoint> fallback;
  if (!best) {
    fallback = g->project(x.front, x.heading_rad, 1.0, 3.0);
    if (fallback) best = &*fallback;
  }
  if (!best) {
    v.lane = kNoLane;
    return;
  }
  if (v.lane != kNoLane && best->lane != v.lane) {
    const Lane& old = g->lane(v.lane);
    if (std::find(old.successors.begin(), old.successors.end(), best->lane) != old.successors.end()) v.prev_lane = v.lane;
  }
  v.lane = best->lane;
  v.s = best->s_m;
  v.d = best->d_m;
}

void World::step_external(const std::vector<ExternalVehicle>& cars, const std::string& ego_id) {
  Impl& w = *impl_;
  std::map<std::string, int> slot;
  for (int i = 0; i < static_cast<int>(w.veh.size()); ++i)
    if (w.veh[static_cast<std::size_t>(i)].active && !w.veh[static_cast<std::size_t>(i)].ego)
      slot[w.veh[static_cast<std::size_t>(i)].ext_id] = i;
  std::vector<char> seen(w.veh.size(), 0);
  // New cars get ids in the order of their external ids, so the numbering does not depend on the
  // order the other simulator lists them in.
  std::vector<const ExternalVehicle*> fresh;
  for (const ExternalVehicle& x : cars) {
    if (x.id == ego_id || (!w.ego_taken_over.empty() && x.id == w.ego_taken_over)) continue;
    const auto it = slot.find(x.id);
    if (it == slot.end()) {
      fresh.push_back(&x);
      continue;
    }
    seen[static_cast<std::size_t>(it->second)] = 1;
    w.place_external(w.veh[static_cast<std::size_t>(it->second)], x);
  }
  for (int i = 0; i < static_cast<int>(w.veh.size()); ++i) {
    Vehicle& v = w.veh[static_cast<std::size_t>(i)];
    if (v.active && !v.ego && !seen[static_cast<std::size_t>(i)]) {
      v.active = false;
      ++w.counters.despawned;
    }
  }
  std::sort(fresh.begin(), fresh.end(), [](const ExternalVehicle* a, const ExternalVehicle* b) { return a->id < b->id; });
  for (const ExternalVehicle* x : fresh) {
    Vehicle v;
    v.id = w.next_id++;
    v.ext_id = x->id;
    v.flow = flow_of(*w.sc, x->id);
    v.coll_length = w.sc->traffic.vehicle.collision_length_m;
    v.coll_width = w.sc->traffic.vehicle.collision_width_m;
    v.route_pos = -1;
    w.place_external(v, *x);
    w.veh.push_back(std::move(v));
    ++w.counters.spawned;
  }
  w.compact();
  w.t += w.sc->simulation.step_s;
  ++w.steps;
  w.rebuild_occupancy();
  // Slots change from step to step here: the broad phase starts afresh.
  w.collisions = CollisionIndex();
  if (w.opt.collisions) w.check_collisions();
}

const std::string& World::ego_taken_over() const { return impl_->ego_taken_over; }

}  // namespace interplay::sim
