// World: traffic flows. The episode's draw of flows, rates and begin times; insertion as SUMO's
// departSpeed="max"; cars placed by benchmarks and tests.

#include "world_impl.hpp"

namespace interplay::sim {

namespace world_detail {

Driver draw_driver(const DriverParams& p, const FlowSpec* flow, Rng& rng) {
  Driver d;
  d.speed_factor = p.idm.desired_speed_factor.sample(rng);
  d.idm.a_max_mps2 = p.idm.max_accel_mps2.sample(rng);
  d.idm.b_mps2 = p.idm.comfort_decel_mps2.sample(rng);
  d.idm.T_s = p.idm.time_headway_s.sample(rng);
  d.idm.s0_m = p.idm.min_gap_m.sample(rng);
  d.idm.delta = p.idm.delta.sample(rng);
  d.idm.emergency_mps2 = p.idm.emergency_decel_mps2;
  d.idm.plus = p.idm.plus;
  d.idm.free_road = p.idm.free_road;
  d.idm.coolness = p.idm.coolness;
  d.idm.brake_onset = p.idm.brake_onset;
  d.idm.late_braking = p.idm.late_braking;
  d.idm.krauss_release = p.idm.krauss_release;
  d.krauss_insertion = p.idm.krauss_insertion;
  d.krauss_safe_speed = p.idm.krauss_safe_speed;
  d.krauss_ballistic = p.idm.krauss_update == UpdateScheme::kBallistic;
  d.dawdle_on_bounds = p.idm.dawdle_on_bounds;
  d.sigma = p.idm.dawdle_sigma.sample(rng);
  d.politeness = p.mobil.politeness.sample(rng);
  d.threshold = p.mobil.threshold_mps2.sample(rng);
  d.safe_decel = p.mobil.safe_decel_mps2.sample(rng);
  d.bias = p.mobil.keep_right_bias_mps2.sample(rng);
  d.mandatory_factor = p.mobil.mandatory_safety_factor;
  d.lc_period = p.lane_change.decision_period_s;
  d.lc_duration = p.lane_change.duration_s;
  d.lc_hold = p.lane_change.hold_s;
  d.gap_s = p.junction.gap_s.sample(rng);
  d.critical_gap_s = p.junction.critical_gap_s.sample(rng);
  d.foe_visibility = p.junction.foe_visibility_m;
  d.wait_in_box = p.junction.wait_in_box;
  d.adjacent_approach_only = p.junction.adjacent_approach_only;
  d.ego_seen_in_zone_only = p.junction.ego_seen_in_zone_only;
  d.tau = p.idm.sumo_tau_s;
  if (flow) {
    if (flow->speed_cap_mps) d.speed_cap = *flow->speed_cap_mps;
    d.lane_changes = flow->lane_changes;
  }
  return d;
}

}  // namespace world_detail

namespace {

// Every subset of size in [lo, hi] equally likely: the size with weight C(n, k), then a uniform
// k-subset (partial Fisher-Yates), returned sorted.
std::vector<int> draw_subset(int n, int lo, int hi, Rng& rng) {
  std::vector<double> weight;
  double total = 0.0;
  for (int k = lo; k <= hi; ++k) {
    double c = 1.0;
    for (int i = 0; i < k; ++i) c = c * (n - i) / (i + 1);
    weight.push_back(c);
    total += c;
  }
  double u = rng.uniform() * total;
  int k = hi;
  for (int i = 0; i < static_cast<int>(weight.size()); ++i) {
    if (u < weight[static_cast<std::size_t>(i)]) {
      k = lo + i;
      break;
    }
    u -= weight[static_cast<std::size_t>(i)];
  }
  std::vector<int> idx(static_cast<std::size_t>(n));
  std::iota(idx.begin(), idx.end(), 0);
  for (int i = 0; i < k; ++i) std::swap(idx[static_cast<std::size_t>(i)], idx[static_cast<std::size_t>(i + static_cast<int>(rng.below(static_cast<std::uint64_t>(n - i))))]);
  std::vector<int> out(idx.begin(), idx.begin() + k);
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

void World::Impl::draw_flows() {
  Rng rng(derive_seed(seed, 1));  // the episode's flow selection
  const auto& spec = sc->traffic;
  const int n = static_cast<int>(spec.flows.size());
  std::vector<int> chosen;
  if (n > 0) chosen = draw_subset(n, spec.selection.min_flows, spec.selection.max_flows, rng);
  for (int f : chosen) {
    const FlowSpec& fs = spec.flows[static_cast<std::size_t>(f)];
    Rng frng(derive_seed(seed, 1000 + static_cast<std::uint64_t>(f)));
    FlowState st;
    st.real.flow = f;
    st.real.rate_vph = frng.uniform(fs.rate_min_vph, fs.rate_max_vph);
    st.real.begin_s = frng.uniform(fs.begin_min_s, fs.begin_max_s);
    st.rng = Rng(derive_seed(seed, 100000 + static_cast<std::uint64_t>(f)));
    st.next_time = st.real.begin_s;
    flows_drawn.push_back(st.real);
    flow_state.push_back(st);
  }
}

bool World::Impl::entry_free(LaneId lane, double length, double min_gap, double* gap_out, double* leader_speed, double* leader_accel,
                             double* leader_b) const {
  const auto& o = occ[static_cast<std::size_t>(lane)];
  // The rearmost car on the lane (or the first car reaching into it).
  double rear = kInf, rear_speed = 0.0, rear_accel = 0.0, rear_b = 0.0;
  for (const Occ& x : o) {
    const Vehicle& u = veh[static_cast<std::size_t>(x.vi)];
    if (x.s - u.length < rear) {
      rear = x.s - u.length;
      rear_speed = u.v;
      rear_accel = u.a;
      rear_b = u.drv.idm.b_mps2;
    }
  }
  *gap_out = kInf;
  *leader_speed = 0.0;
  *leader_accel = 0.0;
  *leader_b = 0.0;
  if (rear == kInf) return true;
  const double gap = rear - length;
  if (gap < min_gap) return false;
  *gap_out = gap;
  *leader_speed = rear_speed;
  *leader_accel = rear_accel;
  *leader_b = rear_b;
  return true;
}

void World::Impl::spawn_flows() {
  const double dt = sc->simulation.step_s;
  for (FlowState& fs : flow_state) {
    const FlowSpec& spec = sc->traffic.flows[static_cast<std::size_t>(fs.real.flow)];
    // Count insertions due in this step. Random spacing is SUMO's flow `probability`: a
    // Bernoulli trial every step with p = rate / 3600 * step (so headways are geometric in
    // steps, not in whole seconds).
    while (fs.next_time <= t + 1e-9) {
      if (spec.spacing == FlowSpec::Spacing::kEven) {
        ++fs.pending;
        fs.next_time += 3600.0 / fs.real.rate_vph;
      } else {
        if (fs.rng.bernoulli(fs.real.rate_vph / 3600.0 * dt)) ++fs.pending;
        fs.next_time += dt;
      }
    }
    if (fs.pending == 0) continue;
    const LaneId entry = spec.route.front();
    const double length = sc->traffic.vehicle.length_m;
    // The waiting car's parameters are drawn once, when it reaches the head of the queue, so
    // the flow's stream does not depend on how long it waits.
    if (!fs.head_seed) fs.head_seed = derive_seed(fs.rng.next_u64(), static_cast<std::uint64_t>(fs.spawned));
    const std::uint64_t vseed = *fs.head_seed;
    Rng vrng(vseed);
    Vehicle v;
    v.drv = draw_driver(spec.driver, &spec, vrng);
    // departSpeed="max" is the car's own maximum on the lane: the limit times its speed factor
    // (SUMO's speedFactor), within its flow's cap.
    double speed = std::min(g->lane(entry).speed_limit_mps * v.drv.speed_factor, v.drv.speed_cap);
    double gap = kInf, leader_speed = 0.0, leader_accel = 0.0, leader_b = 0.0;
    if (!entry_free(entry, length, v.drv.idm.s0_m, &gap, &leader_speed, &leader_accel, &leader_b)) continue;
    v.length = length;
    v.width = sc->traffic.vehicle.width_m;
    v.coll_length = sc->traffic.vehicle.collision_length_m;
    v.coll_width = sc->traffic.vehicle.collision_width_m;
    v.route = spec.route;
    v.route_pos = 0;
    v.lane = entry;
    v.s = length;
    // An empty entry lane: the leader is farther along the route (a car standing past the
    // line of a short approach).
    if (gap == kInf) {
      const Leader far = leader_of(v, -1, entry, v.s, opt.lookahead_m);
      if (far.vi >= 0) {
        gap = far.gap;
        leader_speed = far.v;
        leader_accel = veh[static_cast<std::size_t>(far.vi)].a;
        leader_b = veh[static_cast<std::size_t>(far.vi)].drv.idm.b_mps2;
      }
    }
    // SUMO inserts no faster than lets the car stop at its decel before a junction it may have
    // to yield at.
    double to_line = 0.0;
    const LaneId conn = approaching_connector(v, &to_line);
    if (conn != kNoLane && yields_on(conn))
      speed = std::min(speed, std::sqrt(2.0 * v.drv.idm.b_mps2 * std::max(to_line - kStopLineBuffer_m, 0.0)));
    // SUMO's departSpeed="max" (as SMARTS writes its flows): the fastest speed that is safe by the
    // car's own car-following model. For an IDM car Krauss's safe speed is too fast (IDM then
    // brakes at b and beyond right after insertion: 30-50 % of cars, SUMO 0 %), so the car enters
    // at the fastest speed at which its command asks for no more than b/2 (bisection). And it
    // enters no slower than its leader (it waits in the queue until it can): a car inserted
    // slower than an IDM leader lags behind it while both accelerate and keeps the extra gap for
    // good (the overtake's column: gaps 4 m beyond s*), where a Krauss car closes up from below.
    if (v.drv.krauss_insertion && gap < kInf) {
      // SUMO's insertion of a Krauss car (MSCFModel::insertionFollowSpeed): the safe following
      // speed over the gap beyond the min gap, with its tau. SUMO refuses an insertion inside the
      // min gap (entry_free checks the entry lane; a leader farther along is checked here).
      if (gap < v.drv.idm.s0_m) continue;
      speed = std::min(speed, v.drv.krauss_ballistic
                                  ? krauss_safe_follow_speed_ballistic(gap - v.drv.idm.s0_m, 0.0, leader_speed, leader_b, v.drv.idm.b_mps2,
                                                                       v.drv.tau, dt, true)
                                  : krauss_safe_follow_speed(gap - v.drv.idm.s0_m, leader_speed, leader_b, v.drv.idm.b_mps2, v.drv.tau, dt));
    } else if (gap < kInf && gap > 0.0) {
      IdmDriver d = v.drv.idm;
      d.v0_mps = std::max(0.1, std::min(g->lane(entry).speed_limit_mps * v.drv.speed_factor, v.drv.speed_cap));
      const double cap = std::min(speed, d.v0_mps);
      const auto ok = [&](double u) { return idm_acceleration(d, u, gap, u - leader_speed, leader_accel) >= -0.5 * d.b_mps2; };
      if (!ok(std::min(cap, leader_speed))) continue;
      if (!ok(cap)) {
        double lo = std::min(cap, leader_speed), hi = cap;
        for (int it = 0; it < 40; ++it) (ok(0.5 * (lo + hi)) ? lo : hi) = 0.5 * (lo + hi);
        speed = lo;
      }
    }
    fs.head_seed.reset();
    v.id = next_id++;
    v.flow = fs.real.flow;
    v.v = std::min(speed, std::min(g->lane(entry).speed_limit_mps * v.drv.speed_factor, v.drv.speed_cap));
    v.next_decision = t + vrng.uniform(0.0, v.drv.lc_period);
    v.noise = Rng(derive_seed(vseed, 0x6E6F697365));
    update_pose(v, dt);
    veh.push_back(std::move(v));
    --fs.pending;
    ++fs.spawned;
    ++counters.spawned;
    rebuild_occupancy();
  }
}

AgentId World::add_vehicle(LaneId lane, const std::vector<LaneId>& route, double s_front_m, double speed_mps,
                           const IdmDriver& idm, bool lane_changes) {
  Impl& w = *impl_;
  if (lane < 0 || static_cast<std::size_t>(lane) >= w.g->lanes().size())
    throw std::invalid_argument("add_vehicle: no such lane");
  if (s_front_m < 0 || s_front_m > w.lane_len(lane)) throw std::invalid_argument("add_vehicle: s is outside the lane");
  if (!route.empty() && route.front() != lane) throw std::invalid_argument("add_vehicle: the route must start on the lane");
  Vehicle v;
  v.id = w.next_id++;
  Rng rng(derive_seed(w.seed, 500000 + static_cast<std::uint64_t>(v.id)));
  v.drv = draw_driver(w.sc->traffic.driver, nullptr, rng);
  v.drv.idm = idm;
  v.drv.sigma = 0.0;  // its IDM values are exact: benchmarks and tests want them noise-free
  v.drv.speed_factor = idm.v0_mps / w.g->lane(lane).speed_limit_mps;
  v.drv.lane_changes = lane_changes;
  v.length = w.sc->traffic.vehicle.length_m;
  v.width = w.sc->traffic.vehicle.width_m;
  v.coll_length = w.sc->traffic.vehicle.collision_length_m;
  v.coll_width = w.sc->traffic.vehicle.collision_width_m;
  v.route = route;
  v.route_pos = route.empty() ? -1 : 0;
  v.lane = lane;
  v.s = s_front_m;
  v.v = speed_mps;
  v.next_decision = w.t + rng.uniform(0.0, v.drv.lc_period);
  w.update_pose(v, w.sc->simulation.step_s);
  w.veh.push_back(std::move(v));
  return w.veh.back().id;
}

}  // namespace interplay::sim
