// The traffic world. Every car is driven by:
//  - IDM (Treiber et al. 2000) taking the minimum over all constraints: the real leader found along
//    the route across lane boundaries (including cars on a diverging sibling connector and, at
//    merges, cars closer to the merge point on the other connector), standing virtual leaders at
//    dead ends and junction stop lines, and braking ahead of lower speed limits;
//  - MOBIL (Kesting et al. 2007) lane changes executed as a continuous lateral move;
//  - junction gap acceptance with a time-window test over the lane graph's conflict table.
// The ego is a vehicle like the others for all of it; only its motion comes from outside.

#include "world_impl.hpp"

namespace interplay::sim {

void World::Impl::build_tables() {
  const auto& lanes = g->lanes();
  conflicts.assign(lanes.size(), {});
  for (const Conflict& c : g->conflicts()) {
    for (int side = 0; side < 2; ++side) {
      ConflictView v;
      const LaneId me = side == 0 ? c.lane_a : c.lane_b;
      v.foe = side == 0 ? c.lane_b : c.lane_a;
      v.my_begin = side == 0 ? c.a_begin_m : c.b_begin_m;
      v.my_end = side == 0 ? c.a_end_m : c.b_end_m;
      v.foe_begin = side == 0 ? c.b_begin_m : c.a_begin_m;
      v.foe_end = side == 0 ? c.b_end_m : c.a_end_m;
      v.rel = c.priority == kNoLane ? Rel::kEqual : (c.priority == me ? Rel::kPriority : Rel::kYield);
      v.kind = c.kind;
      conflicts[static_cast<std::size_t>(me)].push_back(v);
    }
  }
  // SUMO's internal junctions: a connector that has priority somewhere before the first zone
  // where it gives way (netconvert builds them for left turns from a major road) gets a waiting
  // point 1 m before that zone; one that gives way from its first zone (a minor road's) waits at
  // its line.
  box_wait.assign(lanes.size(), -1.0);
  for (const Lane& l : lanes) {
    double first_yield = kInf, first_priority = kInf;
    for (const ConflictView& cv : conflicts[static_cast<std::size_t>(l.id)]) {
      double& first = cv.rel == Rel::kPriority ? first_priority : first_yield;
      first = std::min(first, cv.my_begin);
    }
    if (first_yield < kInf && first_priority < first_yield && first_yield - kBoxWaitMargin_m > 0.5)
      box_wait[static_cast<std::size_t>(l.id)] = first_yield - kBoxWaitMargin_m;
  }
  reach.assign(lanes.size(), std::vector<char>(lanes.size(), 0));
  for (const Lane& from : lanes) {
    std::vector<LaneId> stack{from.id};
    auto& r = reach[static_cast<std::size_t>(from.id)];
    r[static_cast<std::size_t>(from.id)] = 1;
    while (!stack.empty()) {
      const Lane& l = g->lane(stack.back());
      stack.pop_back();
      auto push = [&](LaneId n) {
        if (n != kNoLane && !r[static_cast<std::size_t>(n)]) {
          r[static_cast<std::size_t>(n)] = 1;
          stack.push_back(n);
        }
      };
      for (LaneId n : l.successors) push(n);
      if (l.change_left_allowed) push(l.left);
      if (l.change_right_allowed) push(l.right);
    }
  }
  occ.assign(lanes.size(), {});
}

void World::Impl::update_pose(Vehicle& v, double dt) {
  (void)dt;
  double sc_ = v.s - 0.5 * v.length;  // centre
  LaneId L = v.lane;
  if (sc_ < 0.0 && v.prev_lane != kNoLane) {
    sc_ += lane_len(v.prev_lane);
    L = v.prev_lane;
  }
  const Pose2 p = g->lane(L).centre.pose(sc_, v.d, true);
  v.pose.position = p.position;
  v.pose.heading_rad = v.yaw_offset == 0.0 ? p.heading_rad : wrap_angle(p.heading_rad + v.yaw_offset);
}

void World::Impl::advance(Vehicle& v, int vi, double a, double dt) {
  const LongitudinalState next = integrate(opt.scheme, {v.s, v.v}, a, dt);
  v.a = a;
  v.v = next.speed_mps;
  v.s = next.position_m;
  // Lateral move of a lane change.
  if (v.lc_from != kNoLane) {
    const double slow = lane_change_pace(v.lc_d0, v.lc_duration, v.v, kMaxLaneChangeSlope);
    v.lc_t += dt * slow;
    const double u = v.lc_t / v.lc_duration;
    v.d = lane_change_offset(v.lc_d0, u);
    const double d_rate = lane_change_offset_rate(v.lc_d0, u) / v.lc_duration * slow;
    v.yaw_offset = std::atan2(d_rate, std::max(v.v, 0.5));
    if (u >= 1.0) {
      v.lc_from = kNoLane;
      v.d = 0.0;
      v.yaw_offset = 0.0;
    }
  }
  // Across lane ends along the route.
  while (v.active && v.s > lane_len(v.lane)) {
    if (at_route_end(v) || (v.route_pos < 0 && g->next_lane(v.lane) == kNoLane)) {
      v.active = false;
      ++counters.despawned;
      collisions.remove(static_cast<std::int32_t>(vi));
      return;
    }
    LaneId next = route_next(v);  // free driving (route_pos < 0): straight on
    bool replan = false;
    if (next == kNoLane) {
      // The route wanted a lane change here that did not happen: go straight on and re-plan.
      next = g->next_lane(v.lane);
      replan = true;
      if (next == kNoLane) {  // a dead end (the obstacle there makes this unreachable in practice)
        v.s = lane_len(v.lane);
        v.v = 0.0;
        break;
      }
    }
    v.s -= lane_len(v.lane);
    v.prev_lane = v.lane;
    v.lane = next;
    if (replan) sync_route(v);
    else if (v.route_pos >= 0) ++v.route_pos;
    if (v.lc_from != kNoLane) {  // a change never crosses a lane end; finish it here
      v.lc_from = kNoLane;
      v.d = 0.0;
      v.yaw_offset = 0.0;
    }
    if (v.committed != kNoLane && v.lane != v.committed && !g->lane(v.lane).is_connector()) v.committed = kNoLane;
    if (!g->lane(v.lane).is_connector()) v.past_wait = false;  // out of the junction
  }
}

void World::Impl::step() {
  const double dt = sc->simulation.step_s;
  rebuild_occupancy();
  // 1. Decisions and accelerations, all from the same snapshot.
  std::vector<double> acc(veh.size(), 0.0);
  std::vector<LaneId> change(veh.size(), kNoLane);
  std::vector<char> change_mandatory(veh.size(), 0);
  std::vector<char> on_safe(veh.size(), 0);
  for (int i = 0; i < static_cast<int>(veh.size()); ++i) {
    Vehicle& v = veh[static_cast<std::size_t>(i)];
    if (!v.active || v.ego) continue;
    const Plan p = drive(i, true);
    acc[static_cast<std::size_t>(i)] = p.a;
    on_safe[static_cast<std::size_t>(i)] = p.on_safe_speed;
    v.yielding = p.yielding;
    if (t >= v.next_decision) {
      v.next_decision += v.drv.lc_period;
      bool mandatory = false;
      change[static_cast<std::size_t>(i)] = mobil(i, &mandatory);
      change_mandatory[static_cast<std::size_t>(i)] = mandatory;
    }
  }
  // 2. Move.
  for (int i = 0; i < static_cast<int>(veh.size()); ++i) {
    Vehicle& v = veh[static_cast<std::size_t>(i)];
    if (!v.active || v.ego) continue;
    if (change[static_cast<std::size_t>(i)] != kNoLane)
      start_lane_change(v, change[static_cast<std::size_t>(i)], change_mandatory[static_cast<std::size_t>(i)]);
    double a = acc[static_cast<std::size_t>(i)];
    // Dawdling lowers the free-road term only: a car held back by a leader, a stop line or a
    // junction follows its constraint exactly. Krauss dawdles the safe speed too, but its
    // follower regains the safe speed in one step, so there the noise widens gaps by ~0.2 m;
    // IDM's interaction term regains speed only gently, and the same noise on it would hold
    // followers ~15 % beyond s* (calibrate: overtake column gaps 16 m where SUMO keeps 13.8 m).
    if (v.drv.sigma > 0.0) {
      const double noise = v.drv.sigma * v.drv.idm.a_max_mps2 * v.noise.uniform();
      // A car accelerating to Krauss's safe speed (krauss_safe_speed's floor) dawdles there as
      // Krauss's does: it regains the safe speed in the next step, so the noise does not pile up.
      if (v.drv.dawdle_on_bounds) {
        // Krauss dawdles its next speed whatever bounds it (MSCFModel_Krauss::dawdle2), below
        // a_max in proportion to that speed. With SUMO's ballistic update a Krauss car regains
        // its safe speed only at (v1 - v) / tau per second, so the speed dawdled off piles up:
        // SMARTS's SUMO keeps 12 % longer gaps than SUMO's default Euler (calibrate: merge
        // median gap 17.1 m against 15.2 m).
        const double next = std::max(v.v + a * dt, 0.0);
        const double scale = next < v.drv.idm.a_max_mps2 ? next / v.drv.idm.a_max_mps2 : 1.0;
        a = std::max(a - noise * scale, -v.drv.idm.emergency_mps2);
      } else if (on_safe[static_cast<std::size_t>(i)]) {
        a = std::max(a - noise, -v.drv.idm.emergency_mps2);
      } else {
        a = std::max(std::min(a, idm_free_acceleration(idm_on(v, v.lane), v.v) - noise), -v.drv.idm.emergency_mps2);
      }
    }
    advance(v, i, a, dt);
  }
  t += dt;
  ++steps;
  rebuild_occupancy();
  // 3. Lane changes whose gap was taken in this step go back.
  for (int i = 0; i < static_cast<int>(veh.size()); ++i) {
    Vehicle& v = veh[static_cast<std::size_t>(i)];
    if (v.active && !v.ego && v.lc_from != kNoLane && v.lc_t <= 0.5 * v.lc_duration && gap_taken(v, i) &&
        old_lane_free(v, i))
      abort_lane_change(v);
  }
  // 4. New cars, poses, contacts.
  spawn_flows();
  compact();
  for (Vehicle& v : veh)
    if (v.active && !v.ego) update_pose(v, dt);
  if (opt.collisions) check_collisions();
}

void World::Impl::compact() {
  bool any = false;
  for (const Vehicle& v : veh) any |= !v.active;
  if (!any) return;
  std::vector<Vehicle> kept;
  kept.reserve(veh.size());
  int new_ego = -1;
  std::vector<int> slot(veh.size(), -1);
  for (std::size_t i = 0; i < veh.size(); ++i) {
    if (!veh[i].active) continue;
    if (static_cast<int>(i) == ego_vi) new_ego = static_cast<int>(kept.size());
    slot[i] = static_cast<int>(kept.size());
    kept.push_back(std::move(veh[i]));
  }
  veh = std::move(kept);
  ego_vi = new_ego;
  // Keep the lanes' order with the new slot numbers.
  for (auto& o : occ) {
    std::size_t w = 0;
    for (const Occ& x : o)
      if (slot[static_cast<std::size_t>(x.vi)] >= 0) o[w++] = {x.s, slot[static_cast<std::size_t>(x.vi)]};
    o.resize(w);
  }
  // The broad phase is keyed by slot: rebuild it.
  collisions = CollisionIndex();
}

OrientedBox World::Impl::collision_box(const Vehicle& v) const {
  // The collision box is aligned with the body's front (SMARTS's box at SUMO's car front).
  const Vec2 f = unit_from_heading(v.pose.heading_rad);
  return {{v.pose.position + f * (0.5 * v.length - 0.5 * v.coll_length), v.pose.heading_rad}, v.coll_length, v.coll_width};
}

void World::Impl::check_collisions() {
  for (int i = 0; i < static_cast<int>(veh.size()); ++i)
    if (veh[static_cast<std::size_t>(i)].active) collisions.update(i, collision_box(veh[static_cast<std::size_t>(i)]));
  std::set<std::pair<AgentId, AgentId>> now;
  ego_contacts.clear();
  for (const auto& [a, b] : collisions.all_pairs()) {
    const Vehicle& va = veh[static_cast<std::size_t>(a)];
    const Vehicle& vb = veh[static_cast<std::size_t>(b)];
    if (va.ego || vb.ego) {
      ego_contacts.push_back(va.ego ? vb.id : va.id);
      continue;
    }
    const auto key = std::minmax(va.id, vb.id);
    now.insert({key.first, key.second});
    if (!traffic_contacts.count({key.first, key.second})) ++counters.traffic_collisions;
  }
  std::sort(ego_contacts.begin(), ego_contacts.end());
  traffic_contacts = std::move(now);
}

AgentState World::Impl::to_agent(const Vehicle& v) const {
  AgentState a;
  a.id = v.id;
  a.is_ego = v.ego;
  a.pose = v.pose;
  a.speed_mps = v.v;
  a.accel_mps2 = v.a;
  a.length_m = v.length;
  a.width_m = v.width;
  a.collision_length_m = v.coll_length;
  a.collision_width_m = v.coll_width;
  a.lane = v.ego ? v.own_lane : v.lane;
  a.s_m = v.ego ? v.own_s : v.s;
  a.d_m = v.ego ? v.own_d : v.d;
  a.flow = v.flow;
  return a;
}

World::World(std::shared_ptr<const Scenario> scenario, std::uint64_t seed, WorldOptions options)
    : impl_(std::make_unique<Impl>()) {
  impl_->sc = std::move(scenario);
  impl_->g = &impl_->sc->graph;
  impl_->opt = options;
  impl_->seed = seed;
  impl_->build_tables();
  impl_->draw_flows();
}

World::World(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

World World::fork() const {
  // Every member of Impl is a value (the scenario is shared and immutable; `g` points into it).
  return World(std::make_unique<Impl>(*impl_));
}

World::World(World&&) noexcept = default;

World& World::operator=(World&&) noexcept = default;

World::~World() = default;

void World::step() { impl_->step(); }

double World::time_s() const { return impl_->t; }

long World::step_count() const { return impl_->steps; }

const Scenario& World::scenario() const { return *impl_->sc; }

const std::vector<FlowRealisation>& World::flows() const { return impl_->flows_drawn; }

std::vector<AgentState> World::agents() const {
  std::vector<AgentState> out;
  out.reserve(impl_->veh.size());
  for (const Vehicle& v : impl_->veh)
    if (v.active) out.push_back(impl_->to_agent(v));
  std::sort(out.begin(), out.end(), [](const AgentState& a, const AgentState& b) { return a.id < b.id; });
  return out;
}

std::optional<AgentState> World::agent(AgentId id) const {
  for (const Vehicle& v : impl_->veh)
    if (v.active && v.id == id) return impl_->to_agent(v);
  return std::nullopt;
}

std::size_t World::vehicle_count() const {
  std::size_t n = 0;
  for (const Vehicle& v : impl_->veh) n += v.active && !v.ego;
  return n;
}

std::vector<AgentId> World::ego_contacts() const { return impl_->ego_contacts; }

const WorldCounters& World::counters() const { return impl_->counters; }

}  // namespace interplay::sim
