// World: the ego. SMARTS's entry (take over a car in the capture window or appear at the start),
// its projection on the lanes, and the rule-based ego driver.

#include "world_impl.hpp"

namespace interplay::sim {

void World::Impl::project_ego(Vehicle& e) {
  // Prefer lanes of its route (inside junctions several connectors overlap).
  const auto all = g->project_all(e.pose.position, 0.5);
  const LanePoint* best = nullptr;
  int best_rank = 1 << 30;
  for (const LanePoint& lp : all) {
    const auto it = std::find(ego_route.begin(), ego_route.end(), lp.lane);
    const double herr = std::abs(wrap_angle(g->lane(lp.lane).centre.heading(lp.s_m) - e.pose.heading_rad));
    if (herr > 0.5 * std::numbers::pi) continue;
    const int rank = it != ego_route.end() ? static_cast<int>(it - ego_route.begin()) : 1000;
    if (!best || rank < best_rank || (rank == best_rank && std::abs(lp.d_m) < std::abs(best->d_m))) {
      best = &lp;
      best_rank = rank;
    }
  }
  std::optional<LanePoint> fallback;
  if (!best) {
    fallback = g->project(e.pose.position, e.pose.heading_rad, 1.0, 3.0);
    if (fallback) best = &*fallback;
  }
  if (!best) {
    e.lane = e.own_lane = kNoLane;
    return;
  }
  if (e.lane != kNoLane && best->lane != e.lane) {
    const Lane& old = g->lane(e.lane);
    if (std::find(old.successors.begin(), old.successors.end(), best->lane) != old.successors.end()) e.prev_lane = e.lane;
  }
  e.lane = best->lane;
  e.s = best->s_m + 0.5 * e.length;
  e.d = best->d_m;
  // Route position: the lane's index in the ego's route (kept as an index into e.route).
  const auto it = std::find(e.route.begin(), e.route.end(), e.lane);
  e.route_pos = it != e.route.end() ? static_cast<int>(it - e.route.begin()) : -1;
  if (e.route_pos < 0) {
    // Off its planned lanes: re-plan from here.
    const auto r = g->shortest_route(e.lane, ego_route.back());
    if (!r.empty()) {
      e.route = r;
      e.route_pos = 0;
    }
  }
  e.own_lane = e.lane;
  e.own_s = e.s;
  e.own_d = e.d;
  // As traffic cars: on the next lane of the route once the front has passed this one's end (for
  // traffic; the ego itself still reports the lane under its centre).
  if (opt.ego_lane == EgoLane::kFront)
    while (e.route_pos >= 0 && static_cast<std::size_t>(e.route_pos) + 1 < e.route.size() && e.s > lane_len(e.lane)) {
      const LaneId n = e.route[static_cast<std::size_t>(e.route_pos) + 1];
      const Lane& here = g->lane(e.lane);
      if (std::find(here.successors.begin(), here.successors.end(), n) == here.successors.end()) break;
      e.s -= lane_len(e.lane);
      e.prev_lane = e.lane;
      e.lane = n;
      ++e.route_pos;
    }
}

StartCheck World::Impl::check_start() const {
  const EgoSpec& spec = sc->ego;
  StartCheck c;
  const double start_s = g->project_on_lane(spec.start_lane, spec.start.position).s_m;
  const OrientedBox ego_box{spec.start, spec.length_m, spec.width_m};
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < static_cast<int>(veh.size()); ++i) {
    const Vehicle& v = veh[static_cast<std::size_t>(i)];
    if (!v.active || v.ego) continue;
    const double centre = v.s - 0.5 * v.length;
    if (v.lane == spec.start_lane && centre >= spec.takeover_min_m && centre <= spec.takeover_max_m &&
        std::abs(centre - start_s) < best) {
      best = std::abs(centre - start_s);
      c.in_window = i;
    }
    if (c.overlapping < 0 && (boxes_overlap(ego_box, collision_box(v)) ||
                              (v.lane == spec.start_lane && std::abs(centre - start_s) < 0.5 * (v.length + spec.length_m))))
      c.overlapping = i;
  }
  return c;
}

bool World::start_blocked() const {
  const StartCheck c = impl_->check_start();
  return c.in_window < 0 && c.overlapping >= 0;
}

AgentState World::spawn_ego() {
  Impl& w = *impl_;
  const EgoSpec& spec = w.sc->ego;
  w.rebuild_occupancy();
  Vehicle e;
  e.id = w.next_id++;
  e.ego = true;
  e.length = spec.length_m;
  e.width = spec.width_m;
  e.coll_length = spec.length_m;
  e.coll_width = spec.width_m;
  e.drv = draw_driver(w.sc->traffic.driver, nullptr, *std::make_unique<Rng>(derive_seed(w.seed, 7)));
  e.drv.speed_factor = 1.0;
  e.drv.critical_gap_s = w.sc->traffic.driver.junction.critical_gap_s.mean();
  e.drv.politeness = 0.0;
  w.ego_route = spec.route;
  e.route = spec.route;
  e.pose = spec.start;
  // SMARTS: at the start speed (its default entry speed, the lane's limit), whatever is ahead.
  e.v = spec.start_speed_mps;
  const StartCheck c = w.check_start();
  const int taken = c.in_window >= 0 ? c.in_window : c.overlapping;
  if (taken >= 0) {
    const Vehicle& v = w.veh[static_cast<std::size_t>(taken)];
    e.pose = v.pose;
    e.v = v.v;
    w.ego_taken_over = v.ext_id;
    w.veh[static_cast<std::size_t>(taken)].active = false;
    w.compact();
  }
  w.project_ego(e);
  w.ego_exec = EgoState{e.pose, e.v, 0.0, 0.0, 0.0};
  w.veh.push_back(std::move(e));
  w.ego_vi = static_cast<int>(w.veh.size()) - 1;
  if (w.opt.collisions) w.check_collisions();
  return w.to_agent(w.veh.back());
}

void World::set_ego(const EgoState& state) {
  Impl& w = *impl_;
  if (w.ego_vi < 0) throw std::logic_error("set_ego before spawn_ego");
  Vehicle& e = w.veh[static_cast<std::size_t>(w.ego_vi)];
  w.ego_exec = state;
  e.pose = state.pose;
  e.v = state.speed_mps;
  e.a = state.accel_mps2;
  w.project_ego(e);
  if (w.opt.collisions) w.check_collisions();
}

bool World::has_ego() const { return impl_->ego_vi >= 0; }

EgoState World::ego_state() const { return impl_->ego_exec; }

DriverDecision World::ego_rule_decision() {
  Impl& w = *impl_;
  DriverDecision out;
  if (w.ego_vi < 0) return out;
  Vehicle& e = w.veh[static_cast<std::size_t>(w.ego_vi)];
  if (e.lane == kNoLane) {
    out.accel_mps2 = -w.sc->traffic.driver.idm.comfort_decel_mps2.mean();
    return out;
  }
  w.rebuild_occupancy();
  // A lane change once begun is kept until the ego is in the target lane, unless its gap is taken.
  if (w.ego_lc_target != kNoLane) {
    const Lane& l = w.g->lane(e.lane);
    if (e.lane == w.ego_lc_target || (l.left != w.ego_lc_target && l.right != w.ego_lc_target)) w.ego_lc_target = kNoLane;
  }
  if (w.ego_lc_target == kNoLane && e.route_pos >= 0 && e.route_pos + 1 < static_cast<int>(e.route.size())) {
    // Mandatory change toward the route: the next route lane is a neighbour.
    const Lane& l = w.g->lane(e.lane);
    const LaneId n = e.route[static_cast<std::size_t>(e.route_pos + 1)];
    if (n == l.left || n == l.right) {
      bool mandatory = false;
      if (w.mobil(w.ego_vi, &mandatory) == n) w.ego_lc_target = n;
    }
  }
  if (w.ego_lc_target == kNoLane) {
    const Impl::Plan p = w.drive(w.ego_vi, true);
    out.accel_mps2 = p.a;
    out.yielding = p.yielding;
    out.target_lane = e.lane;
    // Waiting to merge: fall in behind the target lane's car ahead, so a gap opens beside us.
    if (e.route_pos >= 0 && e.route_pos + 1 < static_cast<int>(e.route.size())) {
      const Lane& l = w.g->lane(e.lane);
      const LaneId n = e.route[static_cast<std::size_t>(e.route_pos + 1)];
      if (n == l.left || n == l.right) {
        Vehicle moved = e;
        moved.lane = n;
        moved.route_pos = e.route_pos + 1;
        const double ts = w.beside(e.lane, e.s, n, e.pose.position).s_m + 0.5 * e.length;
        const Leader lead = w.leader_of(moved, w.ego_vi, n, ts, w.opt.lookahead_m);
        if (lead.vi >= 0 && lead.gap > 0.0) out.accel_mps2 = std::min(out.accel_mps2, w.follow_accel(moved, n, lead));
      }
    }
    return out;
  }
  // Changing: follow the leaders of both lanes (not the lane end that made the change necessary).
  const LaneId target = w.ego_lc_target;
  const double ts = w.beside(e.lane, e.s, target, e.pose.position).s_m + 0.5 * e.length;
  Vehicle moved = e;
  moved.lane = target;
  const auto it = std::find(e.route.begin(), e.route.end(), target);
  moved.route_pos = it != e.route.end() ? static_cast<int>(it - e.route.begin()) : -1;
  const Leader lead_target = w.leader_of(moved, w.ego_vi, target, ts, w.opt.lookahead_m);
  const Leader follow_target = w.follower_of(w.ego_vi, target, ts - e.length);
  if ((lead_target.vi >= 0 && lead_target.gap < 0.5) || (follow_target.vi >= 0 && follow_target.gap < 0.5)) {
    w.ego_lc_target = kNoLane;  // someone took the gap: stay
    const Impl::Plan p = w.drive(w.ego_vi, true);
    out.accel_mps2 = p.a;
    out.target_lane = e.lane;
    return out;
  }
  // The current lane's constraints still hold (its leader, its end if the change does not finish).
  const Impl::Plan here = w.drive(w.ego_vi, true, true);
  out.accel_mps2 = std::min(w.follow_accel(moved, target, lead_target), here.a);
  out.target_lane = target;
  return out;
}

}  // namespace interplay::sim
