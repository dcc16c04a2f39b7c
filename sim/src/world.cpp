// The traffic world. Every car is driven by:
//  - IDM (Treiber et al. 2000) taking the minimum over all constraints: the real leader found along
//    the route across lane boundaries (including cars on a diverging sibling connector and, at
//    merges, cars closer to the merge point on the other connector), standing virtual leaders at
//    dead ends and junction stop lines, and braking ahead of lower speed limits;
//  - MOBIL (Kesting et al. 2007) lane changes executed as a continuous lateral move;
//  - junction gap acceptance with a time-window test over the lane graph's conflict table.
// The ego is a vehicle like the others for all of it; only its motion comes from outside.

#include "interplay/sim/world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <set>

#include "interplay/sim/collision.hpp"
#include "interplay/sim/mobil.hpp"
#include "interplay/sim/rng.hpp"

namespace interplay::sim {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kDivergeOverlap_m = 10.0;  // cars this far into a sibling connector still block
constexpr double kMergeRange_m = 40.0;      // zipper merging is considered this close to a merge
constexpr double kMergeMinGap_m = 0.1;     // the least gap to a car merging in ahead on another connector
constexpr double kStopLineBuffer_m = 0.5;   // yielding cars stop this far before the line
constexpr double kLookback_m = 100.0;       // followers are searched this far back
constexpr double kMergeRoom_m = 8.0;
constexpr double kLaneChangeMinGap_m = 2.0;
constexpr double kMaxLaneChangeSlope = 0.2;
constexpr double kMaxVehicleLength_m = 20.0;  // bounds the scan for cars alongside  // lateral / forward speed during a lane change // bumper-to-bumper room a lane change needs on both sides        // a car waiting to merge stops this far before its lane's end

enum class Rel { kYield, kPriority, kEqual };

struct ConflictView {
  LaneId foe = kNoLane;
  double my_begin = 0, my_end = 0, foe_begin = 0, foe_end = 0;
  Rel rel = Rel::kEqual;
  Conflict::Kind kind = Conflict::Kind::kCrossing;
};

// Per-car values drawn at spawn.
struct Driver {
  IdmDriver idm;
  double speed_factor = 1.0;
  double speed_cap = kInf;
  double politeness = 0.3, threshold = 0.2, safe_decel = 4.0, bias = 0.15, mandatory_factor = 2.0;
  double lc_period = 1.0, lc_duration = 3.0, lc_hold = 3.0;
  double gap_s = 1.0, critical_gap_s = 0.0;
  double sigma = 0.0;  // dawdling (Krauss's sigma)
  bool lane_changes = true;
};

struct Vehicle {
  AgentId id = -1;
  bool ego = false;
  bool active = true;
  int flow = -1;
  Driver drv;
  double length = 5.0, width = 2.0, coll_length = 3.68, coll_width = 1.47;
  std::vector<LaneId> route;
  int route_pos = 0;  // index of `lane` in route (-1 when off route)
  LaneId lane = kNoLane;
  double s = 0.0;  // front bumper on lane
  double d = 0.0;
  double v = 0.0, a = 0.0;
  LaneId prev_lane = kNoLane;
  // Lane change in progress: from lc_from to lane; d goes from lc_d0 to 0.
  LaneId lc_from = kNoLane;
  double lc_t = 0.0, lc_duration = 3.0, lc_d0 = 0.0, lc_from_s0 = 0.0, lc_to_s0 = 0.0;
  double hold_until = -kInf, next_decision = 0.0;
  // Junction: the connector this car has committed to enter.
  LaneId committed = kNoLane;
  bool yielding = false;
  Pose2 pose;
  double yaw_offset = 0.0;
  Rng noise;  // its own stream for dawdling, so one car's draws never shift another's
};

struct Occ {
  double s;  // front bumper on this lane
  int vi;
};

struct Leader {
  int vi = -1;
  double gap = kInf;
  double v = 0.0;
};

double smoothstep5(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * u * (u * (6.0 * u - 15.0) + 10.0);
}
double smoothstep5_rate(double u) {
  if (u <= 0.0 || u >= 1.0) return 0.0;
  return 30.0 * u * u * (u - 1.0) * (u - 1.0);
}

// Earliest time to cover d from speed v accelerating at a up to vmax.
double time_to_cover(double d, double v, double a, double vmax) {
  if (d <= 0.0) return 0.0;
  vmax = std::max(vmax, 0.1);
  if (v >= vmax) return d / v;
  const double t1 = (vmax - v) / a;
  const double d1 = v * t1 + 0.5 * a * t1 * t1;
  if (d <= d1) return (-v + std::sqrt(v * v + 2.0 * a * d)) / a;
  return t1 + (d - d1) / vmax;
}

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
  if (flow) {
    if (flow->speed_cap_mps) d.speed_cap = *flow->speed_cap_mps;
    d.lane_changes = flow->lane_changes;
  }
  return d;
}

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

struct FlowState {
  FlowRealisation real;
  Rng rng{0};            // this flow's vehicles' parameters
  double next_time = 0;  // next insertion (even spacing) or next Bernoulli trial (random)
  int pending = 0;       // insertions waiting for space
  int spawned = 0;
  std::optional<std::uint64_t> head_seed;  // the first waiting car's parameters, drawn once
};

// The traffic car in the ego's capture window (the first takeover_min..max m of its start lane,
// by centre; the nearest to the start when several), and a car overlapping the start pose.
struct StartCheck {
  int in_window = -1;
  int overlapping = -1;
};

}  // namespace

struct World::Impl {
  std::shared_ptr<const Scenario> sc;
  const LaneGraph* g = nullptr;
  WorldOptions opt;
  std::uint64_t seed = 0;
  double t = 0.0;
  long steps = 0;
  std::vector<FlowRealisation> flows_drawn;
  std::vector<FlowState> flow_state;
  std::vector<Vehicle> veh;  // by slot; inactive slots are reused only after compaction
  std::vector<std::vector<Occ>> occ;
  std::vector<char> placed_primary, placed_secondary;  // scratch of rebuild_occupancy()
  std::vector<std::vector<ConflictView>> conflicts;  // per lane
  std::vector<std::vector<char>> reach;              // reach[a][b]: b reachable from a
  AgentId next_id = 0;
  int ego_vi = -1;
  std::vector<LaneId> ego_route;
  LaneId ego_lc_target = kNoLane;  // the rule-based ego's lane change in progress
  EgoState ego_exec;
  WorldCounters counters;
  CollisionIndex collisions;
  std::set<std::pair<AgentId, AgentId>> traffic_contacts;  // pairs in contact at the last step
  std::vector<AgentId> ego_contacts;

  // ---------------------------------------------------------------- setup

  void build_tables() {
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

  void draw_flows() {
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

  // ---------------------------------------------------------------- lane bookkeeping

  double lane_len(LaneId l) const { return g->lane(l).length_m(); }

  LaneId route_next(const Vehicle& v) const {
    if (v.route_pos >= 0 && v.route_pos + 1 < static_cast<int>(v.route.size())) {
      const LaneId n = v.route[static_cast<std::size_t>(v.route_pos + 1)];
      const Lane& l = g->lane(v.lane);
      if (std::find(l.successors.begin(), l.successors.end(), n) != l.successors.end()) return n;
      return kNoLane;  // the route continues by a lane change
    }
    if (v.route_pos >= 0) return kNoLane;  // end of route
    return g->next_lane(v.lane);
  }

  bool at_route_end(const Vehicle& v) const {
    return v.route_pos >= 0 && v.route_pos + 1 == static_cast<int>(v.route.size());
  }

  void sync_route(Vehicle& v) {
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

  // Lanes the vehicle's body overlaps besides its own (its old lane during a lane change; for the
  // ego, a neighbour it pokes into).
  LaneId secondary_lane(const Vehicle& v, double* s_out) const {
    if (v.lc_from != kNoLane) {
      const Lane& from = g->lane(v.lc_from);
      if (std::abs(v.d) > std::abs(v.lc_d0) - 0.5 * (from.width_m + v.width)) {
        *s_out = v.lc_from_s0 + (v.s - v.lc_to_s0);
        return v.lc_from;
      }
      return kNoLane;
    }
    if (v.ego && v.lane != kNoLane) {
      const Lane& l = g->lane(v.lane);
      const double reach_out = std::abs(v.d) + 0.5 * v.width - 0.5 * l.width_m;
      if (reach_out > 0.05) {
        const LaneId side = v.d > 0 ? l.left : l.right;
        if (side != kNoLane) {
          *s_out = beside(v.lane, v.s - 0.5 * v.length, side, v.pose.position).s_m + 0.5 * v.length;
          return side;
        }
      }
    }
    return kNoLane;
  }

  // Per-lane lists of the cars on it, sorted by s. They are rebuilt from the previous order (cars
  // keep their order from step to step), so the insertion sort below is linear, not quadratic.
  StartCheck check_start() const;

  void rebuild_occupancy() {
    placed_primary.assign(veh.size(), 0);
    placed_secondary.assign(veh.size(), 0);
    std::vector<double> s2(veh.size(), 0.0);
    std::vector<LaneId> l2(veh.size(), kNoLane);
    for (std::size_t i = 0; i < veh.size(); ++i) {
      const Vehicle& v = veh[i];
      if (v.active && v.lane != kNoLane) l2[i] = secondary_lane(v, &s2[i]);
    }
    for (std::size_t L = 0; L < occ.size(); ++L) {
      auto& o = occ[L];
      std::size_t w = 0;
      for (std::size_t k = 0; k < o.size(); ++k) {
        const auto i = static_cast<std::size_t>(o[k].vi);
        if (i >= veh.size() || !veh[i].active) continue;
        if (veh[i].lane == static_cast<LaneId>(L) && !placed_primary[i]) {
          placed_primary[i] = 1;
          o[w++] = {veh[i].s, o[k].vi};
        } else if (l2[i] == static_cast<LaneId>(L) && !placed_secondary[i]) {
          placed_secondary[i] = 1;
          o[w++] = {s2[i], o[k].vi};
        }
      }
      o.resize(w);
    }
    for (std::size_t i = 0; i < veh.size(); ++i) {
      const Vehicle& v = veh[i];
      if (!v.active || v.lane == kNoLane) continue;
      if (!placed_primary[i]) occ[static_cast<std::size_t>(v.lane)].push_back({v.s, static_cast<int>(i)});
      if (l2[i] != kNoLane && !placed_secondary[i]) occ[static_cast<std::size_t>(l2[i])].push_back({s2[i], static_cast<int>(i)});
    }
    // Ties by slot: deterministic.
    for (auto& o : occ) {
      for (std::size_t k = 1; k < o.size(); ++k) {
        const Occ x = o[k];
        std::size_t j = k;
        while (j > 0 && (o[j - 1].s > x.s || (o[j - 1].s == x.s && o[j - 1].vi > x.vi))) {
          o[j] = o[j - 1];
          --j;
        }
        o[j] = x;
      }
    }
  }

  // ---------------------------------------------------------------- queries

  // The nearest car ahead of (lane, s_front) along the walker's route: same lane, then the
  // following lanes; at diverges cars on sibling connectors that have not yet left the shared
  // start; at merges cars on the other connector that are closer to the merge point.
  Leader leader_of(const Vehicle& me, int self, LaneId lane, double s_front, double lookahead) const {
    Leader best;
    auto consider = [&](int vi, double gap) {
      if (vi == self || gap >= best.gap) return;
      best = {vi, gap, veh[static_cast<std::size_t>(vi)].v};
    };
    LaneId L = lane;
    double offset = -s_front;  // distance from my front to the start of L
    const Vehicle* walker = &me;
    int pos = me.route_pos;
    bool first = true;
    while (L != kNoLane && offset < lookahead) {
      const auto& o = occ[static_cast<std::size_t>(L)];
      // First occupant strictly ahead (on the first lane) or the first on a later lane.
      auto it = first ? std::upper_bound(o.begin(), o.end(), s_front, [](double s, const Occ& x) { return s < x.s; })
                      : o.begin();
      for (; it != o.end(); ++it) {
        if (it->vi == self) continue;
        const Vehicle& u = veh[static_cast<std::size_t>(it->vi)];
        consider(it->vi, offset + it->s - u.length);
        break;
      }
      const Lane& ln = g->lane(L);
      // Merge: other connectors into my lane's successor, cars closer to the merge point.
      if (ln.is_connector() && !ln.successors.empty()) {
        const double my_remaining = offset + ln.length_m();
        if (my_remaining < kMergeRange_m) {
          for (LaneId p : g->lane(ln.successors.front()).predecessors) {
            if (p == L) continue;
            for (const Occ& x : occ[static_cast<std::size_t>(p)]) {
              if (x.vi == self) continue;
              const Vehicle& u = veh[static_cast<std::size_t>(x.vi)];
              const double their_remaining = lane_len(p) - x.s;
              // A car merging in ahead on another connector is no physical overlap: a "gap" below
              // zero only says it is first to the merge point, so it counts as just ahead (IDM's
              // emergency stop for a gap <= 0 is for bodies that touch).
              if (their_remaining < my_remaining || (their_remaining == my_remaining && u.id < me.id))
                consider(x.vi, std::max(my_remaining - their_remaining - u.length, kMergeMinGap_m));
            }
          }
        }
      }
      if (best.vi >= 0 && best.gap < offset + ln.length_m()) break;  // nothing beyond can be nearer
      // Next lane along the route (or straight on).
      LaneId next = kNoLane;
      if (walker && pos >= 0 && pos + 1 < static_cast<int>(walker->route.size())) {
        const LaneId n = walker->route[static_cast<std::size_t>(pos + 1)];
        if (std::find(ln.successors.begin(), ln.successors.end(), n) != ln.successors.end()) next = n;
      } else if (pos < 0) {
        next = g->next_lane(L);
      }
      const double next_offset = offset + ln.length_m();
      // Diverge: cars just entering a sibling successor are still in front of us.
      for (LaneId sib : ln.successors) {
        if (sib == next) continue;
        const auto& so = occ[static_cast<std::size_t>(sib)];
        if (!so.empty()) {
          const Vehicle& u = veh[static_cast<std::size_t>(so.front().vi)];
          if (so.front().s - u.length < kDivergeOverlap_m && so.front().vi != self)
            consider(so.front().vi, next_offset + so.front().s - u.length);
        }
      }
      offset = next_offset;
      L = next;
      ++pos;
      first = false;
    }
    return best;
  }

  // The nearest car behind (lane, s_front) with its gap to my rear (same lane, then predecessors).
  Leader follower_of(int self, LaneId lane, double s_rear) const {
    Leader best;
    const auto& o = occ[static_cast<std::size_t>(lane)];
    auto it = std::lower_bound(o.begin(), o.end(), s_rear + 1e-9, [](const Occ& x, double s) { return x.s < s; });
    while (it != o.begin()) {
      --it;
      if (it->vi == self) continue;
      best = {it->vi, s_rear - it->s, veh[static_cast<std::size_t>(it->vi)].v};
      return best;
    }
    for (LaneId p : g->lane(lane).predecessors) {
      const auto& po = occ[static_cast<std::size_t>(p)];
      for (auto r = po.rbegin(); r != po.rend(); ++r) {
        if (r->vi == self) continue;
        const double gap = s_rear + lane_len(p) - r->s;
        if (gap < best.gap && gap < kLookback_m) best = {r->vi, gap, veh[static_cast<std::size_t>(r->vi)].v};
        break;
      }
    }
    return best;
  }

  // Projection of a point of lane `from` at s onto a lane beside it, searched near the same
  // fraction of its length (lanes side by side have nearly proportional s).
  LanePoint beside(LaneId from, double s, LaneId to, Vec2 p) const {
    const double hint = s * lane_len(to) / std::max(lane_len(from), 1e-9);
    return g->project_on_lane(to, p, hint, 15.0);
  }

  // IDM with the car's desired speed on `lane`.
  IdmDriver idm_on(const Vehicle& v, LaneId lane) const {
    IdmDriver d = v.drv.idm;
    d.v0_mps = std::min(g->lane(lane).speed_limit_mps * v.drv.speed_factor, v.drv.speed_cap);
    return d;
  }

  double follow_accel(const Vehicle& v, LaneId lane, const Leader& l) const {
    const IdmDriver d = idm_on(v, lane);
    if (l.vi < 0 || l.gap > opt.lookahead_m) return idm_free_acceleration(d, v.v);
    return idm_acceleration(d, v.v, l.gap, v.v - l.v, veh[static_cast<std::size_t>(l.vi)].a);
  }

  // ---------------------------------------------------------------- junctions

  // Stopping for a line or a conflict zone `room` ahead: IDM's stop (a standing virtual leader),
  // but never harder than the constant deceleration that stops the car at the point. IDM's stop
  // brakes early and, from speed, well beyond b (s* grows with v^2 / (2 sqrt(a b)), and it stops
  // s0 short): a minor-road car inserted at 14 m/s 23 m before its line asked for 9 m/s^2. SUMO's
  // Krauss brakes toward the point with the deceleration needed, and so does this; a car that
  // IDM would hold s0 short rolls up to the point instead (SUMO's cars wait at the line).
  static double stop_before(const IdmDriver& d, double v, double room) {
    const double a_idm = idm_stop_at(d, v, room);
    if (v <= 0.0) return a_idm;
    return std::max(a_idm, -v * v / (2.0 * std::max(room, 0.01)));
  }

  // Distance from v's front to the start of the next connector on its route, and that connector.
  LaneId approaching_connector(const Vehicle& v, double* dist) const {
    if (v.lane == kNoLane || g->lane(v.lane).is_connector()) return kNoLane;
    const LaneId n = route_next(v);
    if (n == kNoLane || !g->lane(n).is_connector()) return kNoLane;
    *dist = lane_len(v.lane) - v.s;
    return n;
  }

  // Where a foe is relative to its lane F's conflict range: seconds until it arrives and leaves.
  struct FoeTimes {
    double arrive, leave;
  };

  // Gap acceptance (SUMO-style time windows): may `me` enter connector C, dist_to_line ahead?
  bool may_enter(const Vehicle& me, int self, LaneId C, double dist_to_line) const {
    const Lane& conn = g->lane(C);
    const double my_v = std::max(me.v, 0.0);
    const double a = me.drv.idm.a_max_mps2;
    const double vmax = conn.speed_limit_mps;
    for (const ConflictView& cv : conflicts[static_cast<std::size_t>(C)]) {
      if (cv.rel == Rel::kPriority) continue;  // cars in the box are handled by box_foe_gap()
      const double my_arrive = time_to_cover(dist_to_line + cv.my_begin, my_v, a, vmax);
      const double my_leave = time_to_cover(dist_to_line + cv.my_end + me.length, my_v, a, vmax);
      auto blocked_by = [&](int vi, double dist_to_foe_line) {
        if (vi == self) return false;
        const Vehicle& f = veh[static_cast<std::size_t>(vi)];
        const double to_begin = dist_to_foe_line + cv.foe_begin;
        const double to_end = dist_to_foe_line + cv.foe_end + f.length;
        if (to_end <= 0.0) return false;  // already past the zone
        const double arrive = time_to_cover(to_begin, f.v, f.drv.idm.a_max_mps2, std::max(f.v, g->lane(cv.foe).speed_limit_mps));
        const double leave = to_end / std::max(f.v, 1.0);
        if (cv.rel == Rel::kEqual) {
          // First come, first served (ties to the lower id): a later foe is not a priority foe.
          if (arrive > my_arrive || (arrive == my_arrive && f.id > me.id)) return false;
        }
        // SUMO's windows (MSLink::blockedByFoe, jmTimegapMinor = gap_s): behind a foe that has
        // left a crossing zone when I arrive no gap is needed (into the same lane, gap_s); ahead of
        // one, it must arrive gap_s after I leave (and no sooner than critical_gap_s, 0 by default).
        const double follow_gap = cv.kind == Conflict::Kind::kCrossing ? 0.0 : me.drv.gap_s;
        if (leave + follow_gap <= my_arrive) return false;  // it clears before I arrive
        if (arrive >= my_leave + me.drv.gap_s && arrive >= me.drv.critical_gap_s) return false;  // I clear first
        return true;
      };
      // Foes on the conflicting connector itself...
      for (const Occ& x : occ[static_cast<std::size_t>(cv.foe)])
        if (blocked_by(x.vi, -x.s)) return false;
      // ...and approaching it on its entry lane.
      for (LaneId p : g->lane(cv.foe).predecessors) {
        const double lp = lane_len(p);
        for (const Occ& x : occ[static_cast<std::size_t>(p)]) {
          const double dist = lp - x.s;
          if (dist > opt.junction_range_m) continue;
          const Vehicle& f = veh[static_cast<std::size_t>(x.vi)];
          if (f.lane != p) continue;  // only its old lane during a lane change
          if (route_next(f) != cv.foe) continue;
          if (blocked_by(x.vi, dist)) return false;
        }
      }
    }
    return true;
  }

  // When a car reaches a point `dist` ahead (earliest: accelerating up to its lane's limit).
  double arrival(const Vehicle& v, double dist) const {
    const double limit = v.lane != kNoLane ? g->lane(v.lane).speed_limit_mps : 13.89;
    return time_to_cover(dist, v.v, v.drv.idm.a_max_mps2, std::max(v.v, limit));
  }

  // Cars already in the junction go first (as in SUMO): a car on a crossing connector that reaches
  // the shared zone before me and is still in it when I arrive makes me stop before my zone,
  // whatever the priorities. Returns the distance to that stop (kInf: none).
  double box_foe_gap(const Vehicle& me, int self, LaneId C, double dist_to_conn_start) const {
    double gap = kInf;
    for (const ConflictView& cv : conflicts[static_cast<std::size_t>(C)]) {
      if (cv.kind != Conflict::Kind::kCrossing) continue;
      const double to_zone = dist_to_conn_start + cv.my_begin;
      if (to_zone <= 0.0) {
        // I am in the zone: if a foe is in it too (one that could not stop for me in time, say),
        // the one farther in goes on and the other holds where it is (ties to the lower id).
        if (dist_to_conn_start + cv.my_end + me.length <= 0.0) continue;  // I have left it
        const double my_in = -to_zone;
        for (const Occ& x : occ[static_cast<std::size_t>(cv.foe)]) {
          if (x.vi == self) continue;
          const Vehicle& f = veh[static_cast<std::size_t>(x.vi)];
          const double f_in = x.s - cv.foe_begin;
          if (f.lane != cv.foe || f_in <= 0.0 || cv.foe_end + f.length - x.s <= 0.0) continue;
          if (f_in > my_in || (f_in == my_in && f.id < me.id)) gap = std::min(gap, 0.01);
        }
        continue;
      }
      const double my_arrive = arrival(me, to_zone);
      // `along`: the foe's front relative to the start of its connector (negative: approaching).
      const auto consider = [&](int vi, double along) {
        const Vehicle& f = veh[static_cast<std::size_t>(vi)];
        const double to_end = cv.foe_end + f.length - along;
        if (to_end <= 0.0) return;  // it has cleared the zone
        const double f_leave = to_end / std::max(f.v, 1.0);
        if (f_leave + 0.5 < my_arrive) return;  // gone before I get there
        if (dist_to_conn_start > 0.0) {
          // I have not entered the junction: a car in it goes first if I can still stop (one
          // still approaching, if I can stop comfortably).
          const double decel = along >= 0.0 ? me.drv.idm.emergency_mps2 : me.drv.idm.b_mps2;
          if (me.v * me.v > 2.0 * decel * std::max(to_zone - 1.0, 0.01)) return;
        } else {
          // Both in the junction: first come, first served (ties to the lower id).
          const double f_arrive = arrival(f, cv.foe_begin - along);
          if (f_arrive > my_arrive || (f_arrive == my_arrive && f.id > me.id)) return;
        }
        gap = std::min(gap, to_zone - 1.0);
      };
      for (const Occ& x : occ[static_cast<std::size_t>(cv.foe)]) {
        if (x.vi == self || veh[static_cast<std::size_t>(x.vi)].lane != cv.foe) continue;
        consider(x.vi, x.s);
      }
      // A car committed to the foe connector (it can no longer stop for its line) counts as in
      // the junction: drivers see a car that is not going to stop, and a priority car that can
      // still stop does so, where it would otherwise meet it in the zone.
      for (LaneId p : g->lane(cv.foe).predecessors)
        for (const Occ& x : occ[static_cast<std::size_t>(p)]) {
          const Vehicle& f = veh[static_cast<std::size_t>(x.vi)];
          if (x.vi == self || f.lane != p || f.committed != cv.foe) continue;
          consider(x.vi, x.s - lane_len(p));
        }
    }
    return gap;
  }

  // ---------------------------------------------------------------- driving

  struct Plan {
    double a = 0.0;
    bool yielding = false;
  };

  // The acceleration of car `vi` from all constraints (and its junction decision).
  Plan drive(int vi, bool commit, bool lane_change_started = false) {
    Vehicle& v = veh[static_cast<std::size_t>(vi)];
    const Lane& lane = g->lane(v.lane);
    const IdmDriver d = idm_on(v, v.lane);
    Plan out;
    const Leader lead = leader_of(v, vi, v.lane, v.s, opt.lookahead_m);
    double a = follow_accel(v, v.lane, lead);
    // During a lane change, the old lane's leader while the body is still there.
    double s_old = 0;
    const LaneId old_lane = v.lc_from != kNoLane ? secondary_lane(v, &s_old) : kNoLane;
    if (old_lane != kNoLane) {
      Vehicle tmp = v;
      tmp.route_pos = -1;
      const Leader l2 = leader_of(tmp, vi, old_lane, s_old, opt.lookahead_m);
      if (l2.vi >= 0) a = std::min(a, idm_acceleration(d, v.v, l2.gap, v.v - l2.v, veh[static_cast<std::size_t>(l2.vi)].a));
    }
    // Walk ahead for dead ends and lower limits along the route.
    {
      double offset = lane.length_m() - v.s;
      LaneId L = v.lane;
      int pos = v.route_pos;
      Vehicle walker = v;
      while (offset < opt.lookahead_m) {
        walker.lane = L;
        walker.route_pos = pos;
        const LaneId next = route_next(walker);
        if (next == kNoLane) {
          // The end of the route is an exit (the car leaves the world there); anything else
          // without a way on is a standing obstacle at the lane end.
          const bool route_end = pos >= 0 && pos + 1 == static_cast<int>(v.route.size());
          // The route goes on in a neighbour lane. Where this lane continues, the car may go on
          // and re-plan past its end; only a true dead end is an obstacle.
          const bool change_pending = pos >= 0 && !route_end;
          bool into_junction = false;
          for (LaneId n : g->lane(L).successors) into_junction |= g->lane(n).is_connector();
          if (change_pending && !g->lane(L).successors.empty() && !into_junction) break;
          if (change_pending && pos == v.route_pos) {
            // A lane that ends where the route changes lanes (an acceleration lane): keep speed for
            // the merge and brake late, at the deceleration the remaining distance needs, so urgency
            // grows toward the end instead of the car crawling from 100 m out (IDM's standing
            // leader brakes that early); the last metres are IDM's stop.
            // It stops kMergeRoom_m before the end: a car needs that much to merge from rest.
            // Past that point (a lane change that went back, say), it stops at the end itself.
            const bool keep_room = v.lc_from == kNoLane && !lane_change_started && offset > kMergeRoom_m + 1.0;
            const double room = std::max(offset - (keep_room ? kMergeRoom_m : 0.5), 0.1);
            const double need = -v.v * v.v / (2.0 * room);
            if (need < -0.5 * d.b_mps2) a = std::min(a, need);
            if (room < d.s0_m) a = std::min(a, stop_before(d, v.v, room));
          } else if (!route_end) {
            a = std::min(a, stop_before(d, v.v, std::max(offset, 0.01)));
          }
          break;
        }
        const double lim = std::min(g->lane(next).speed_limit_mps * v.drv.speed_factor, v.drv.speed_cap);
        if (v.v > lim && offset > 0.1) {
          const double need = (lim * lim - v.v * v.v) / (2.0 * offset);
          if (need < -0.5 * d.b_mps2) a = std::min(a, need);
        }
        offset += g->lane(next).length_m();
        L = next;
        pos = pos >= 0 ? pos + 1 : -1;
      }
    }
    // Junction: yield at the stop line unless the gap test says go (or the car has committed).
    double dist = 0.0;
    const LaneId conn = approaching_connector(v, &dist);
    if (conn != kNoLane) {
      bool go = v.committed == conn;
      if (!go) {
        go = may_enter(v, vi, conn, dist);
        // A decision to go becomes final once the car could no longer stop comfortably before the
        // line (or is at it), wherever that is (SUMO: a vehicle that cannot brake for a link any
        // more passes it): from then on it goes, so a window that closes late never asks for an
        // emergency stop and nobody is stranded in the box. While a comfortable stop is possible
        // the decision is revised every step.
        const bool cannot_stop = v.v * v.v > 2.0 * d.b_mps2 * std::max(dist - kStopLineBuffer_m, 0.0);
        if (go && commit && (cannot_stop || dist < 1.0)) v.committed = conn;
      }
      if (!go) {
        a = std::min(a, stop_before(d, v.v, std::max(dist - kStopLineBuffer_m, 0.01)));
        out.yielding = true;
      }
      const double zone = box_foe_gap(v, vi, conn, dist);
      if (zone < kInf) a = std::min(a, stop_before(d, v.v, std::max(zone, 0.01)));
    } else if (lane.is_connector()) {
      const double zone = box_foe_gap(v, vi, v.lane, -v.s);
      if (zone < kInf) a = std::min(a, stop_before(d, v.v, std::max(zone, 0.01)));
    }
    out.a = std::max(a, -d.emergency_mps2);
    return out;
  }

  // MOBIL for one car (Kesting, Treiber & Helbing 2007): returns the lane to change to, or kNoLane.
  LaneId mobil(int vi, bool* mandatory_out) const {
    const Vehicle& v = veh[static_cast<std::size_t>(vi)];
    const Lane& lane = g->lane(v.lane);
    if (lane.is_connector() || v.lc_from != kNoLane || t < v.hold_until) return kNoLane;
    // Mandatory: the route continues in a neighbour lane.
    int mandatory_dir = 0;
    if (v.route_pos >= 0 && v.route_pos + 1 < static_cast<int>(v.route.size())) {
      const LaneId n = v.route[static_cast<std::size_t>(v.route_pos + 1)];
      if (n == lane.left) mandatory_dir = 1;
      else if (n == lane.right) mandatory_dir = -1;
    }
    const double remaining = lane.length_m() - v.s;
    const Leader cur_lead = leader_of(v, vi, v.lane, v.s, opt.lookahead_m);
    const double a_c = follow_accel(v, v.lane, cur_lead);
    const Leader old_follower = follower_of(vi, v.lane, v.s - v.length);
    LaneId best = kNoLane;
    double best_gain = -kInf;
    for (int dir : {1, -1}) {
      const LaneId target = dir > 0 ? lane.left : lane.right;
      const bool allowed = dir > 0 ? lane.change_left_allowed : lane.change_right_allowed;
      if (target == kNoLane || !allowed) continue;
      const bool mandatory = dir == mandatory_dir;
      if (!mandatory && (!v.drv.lane_changes || mandatory_dir != 0)) continue;
      // A discretionary change must keep the destination reachable and fit before the lane ends.
      if (!v.route.empty() && !reach[static_cast<std::size_t>(target)][static_cast<std::size_t>(v.route.back())]) continue;
      // Not in the last stretch before a junction either (cars line up for their movement there).
      bool before_junction = false;
      for (LaneId n : lane.successors) before_junction |= g->lane(n).is_connector();
      const double needed = std::max(v.v * v.drv.lc_duration + 5.0, before_junction ? 25.0 : 0.0);
      if (!mandatory && remaining < needed) continue;
      if (mandatory && remaining < 0.5 * v.v * v.drv.lc_duration + 1.0) continue;
      const double ts = beside(v.lane, v.s, target, g->lane(v.lane).centre.position(v.s)).s_m;
      if (ts < v.length || ts > lane_len(target)) continue;
      Vehicle moved = v;
      moved.lane = target;
      moved.route_pos = -1;
      if (std::find(v.route.begin(), v.route.end(), target) != v.route.end())
        moved.route_pos = static_cast<int>(std::find(v.route.begin(), v.route.end(), target) - v.route.begin());
      const Leader new_lead = leader_of(moved, vi, target, ts, opt.lookahead_m);
      const Leader new_follower = follower_of(vi, target, ts - v.length);
      if (new_lead.gap < kLaneChangeMinGap_m || new_follower.gap < kLaneChangeMinGap_m) continue;  // no room
      if (side_by_side(vi, target, ts, v.length)) continue;  // a car alongside is neither leader nor follower
      const double a_c_new = follow_accel(moved, target, new_lead);
      // The new follower with me in front of it, and before.
      double a_n = 0, a_n_new = 0;
      if (new_follower.vi >= 0) {
        const Vehicle& n = veh[static_cast<std::size_t>(new_follower.vi)];
        const Leader n_lead = new_lead.vi >= 0 ? Leader{new_lead.vi, new_lead.gap + new_follower.gap + v.length, new_lead.v}
                                               : Leader{};
        a_n = follow_accel(n, n.lane, n_lead);
        a_n_new = follow_accel(n, n.lane, Leader{vi, new_follower.gap, v.v});
      }
      MobilAccelerations acc{a_c, a_c_new, a_n, a_n_new, 0.0, 0.0};
      const MobilDriver md{v.drv.politeness, v.drv.threshold, v.drv.bias, v.drv.safe_decel};
      // Mandatory changes accept up to mandatory_factor x b_safe, growing toward the lane's end.
      const double urgency = mandatory ? std::clamp(1.0 - remaining / 100.0, 0.5, 1.0) : 0.0;
      const double b_safe = v.drv.safe_decel * (mandatory ? 1.0 + (v.drv.mandatory_factor - 1.0) * urgency : 1.0);
      if (!mobil_safe(acc, b_safe)) continue;
      if (a_c_new < -b_safe) continue;  // the changer itself must not need to brake hard
      double gain = 1e9;                // a mandatory change: only safety counts
      if (!mandatory) {
        if (old_follower.vi >= 0) {
          const Vehicle& o = veh[static_cast<std::size_t>(old_follower.vi)];
          acc.o = follow_accel(o, o.lane, Leader{vi, old_follower.gap, v.v});
          const Leader o_lead = cur_lead.vi >= 0 ? Leader{cur_lead.vi, cur_lead.gap + old_follower.gap + v.length, cur_lead.v}
                                                 : Leader{};
          acc.o_new = follow_accel(o, o.lane, o_lead);
        }
        if (!mobil_accept(acc, md, dir)) continue;
        gain = mobil_gain(acc, md.politeness);
      }
      if (gain > best_gain) {
        best_gain = gain;
        best = target;
        *mandatory_out = mandatory;
      }
    }
    return best;
  }

  void start_lane_change(Vehicle& v, LaneId target, bool mandatory) {
    const Vec2 p = g->lane(v.lane).centre.position(v.s, v.d);
    const LanePoint tp = beside(v.lane, v.s, target, p);
    v.lc_from = v.lane;
    v.lc_from_s0 = v.s;
    v.lc_to_s0 = tp.s_m;
    v.lc_d0 = tp.d_m;
    v.lc_t = 0.0;
    const double remaining = lane_len(target) - tp.s_m;
    v.lc_duration = mandatory ? std::clamp((remaining - 1.0) / std::max(v.v, 0.1), 1.0, v.drv.lc_duration) : v.drv.lc_duration;
    v.prev_lane = kNoLane;
    v.lane = target;
    v.s = tp.s_m;
    v.d = tp.d_m;
    v.hold_until = t + v.lc_duration + v.drv.lc_hold;
    sync_route(v);
    ++counters.lane_changes;
  }

  // Someone took the gap: go back to the old lane.
  void abort_lane_change(Vehicle& v) {
    const LaneId back = v.lc_from;
    const Vec2 p = g->lane(v.lane).centre.position(v.s, v.d);
    const LanePoint bp = beside(v.lane, v.s, back, p);
    v.lc_from = v.lane;
    v.lc_from_s0 = v.s;
    v.lc_to_s0 = bp.s_m;
    v.lane = back;
    v.s = bp.s_m;
    v.lc_d0 = bp.d_m;
    v.d = bp.d_m;
    v.lc_duration = std::max(1.0, v.lc_t);
    v.lc_t = 0.0;
    sync_route(v);
    ++counters.aborted_lane_changes;
  }

  // Any car on `lane` whose body overlaps [s_front - length, s_front] widened by the minimum gap.
  bool side_by_side(int self, LaneId lane, double s_front, double length) const {
    const auto& o = occ[static_cast<std::size_t>(lane)];
    auto it = std::upper_bound(o.begin(), o.end(), s_front - length - kLaneChangeMinGap_m,
                               [](double s, const Occ& x) { return s < x.s; });
    for (; it != o.end() && it->s < s_front + kLaneChangeMinGap_m + kMaxVehicleLength_m; ++it) {
      if (it->vi == self) continue;
      const Vehicle& u = veh[static_cast<std::size_t>(it->vi)];
      if (it->s - u.length < s_front + kLaneChangeMinGap_m) return true;
    }
    return false;
  }

  // Room to go back: the old lane's leader and follower still leave kLaneChangeMinGap_m.
  bool old_lane_free(const Vehicle& v, int vi) const {
    const double s_old = v.lc_from_s0 + (v.s - v.lc_to_s0);
    Vehicle back = v;
    back.lane = v.lc_from;
    back.route_pos = -1;
    const Leader l = leader_of(back, vi, v.lc_from, s_old, 30.0);
    const Leader f = follower_of(vi, v.lc_from, s_old - v.length);
    return !(l.vi >= 0 && l.gap < kLaneChangeMinGap_m) && !(f.vi >= 0 && f.gap < kLaneChangeMinGap_m);
  }

  bool gap_taken(const Vehicle& v, int vi) const {
    const Leader l = leader_of(v, vi, v.lane, v.s, 30.0);
    const Leader f = follower_of(vi, v.lane, v.s - v.length);
    return (l.vi >= 0 && l.gap < 0.5 * v.drv.idm.s0_m) || (f.vi >= 0 && f.gap < 0.5);
  }

  // ---------------------------------------------------------------- spawning

  // Room at the start of `lane` for a car of `length`: false when the gap is under `min_gap`
  // (SUMO refuses an insertion that violates the car's minGap and keeps the car in its queue);
  // else the gap to the rearmost car (infinite when none) and that car's speed.
  bool entry_free(LaneId lane, double length, double min_gap, double* gap_out, double* leader_speed, double* leader_accel) const {
    const auto& o = occ[static_cast<std::size_t>(lane)];
    // The rearmost car on the lane (or the first car reaching into it).
    double rear = kInf, rear_speed = 0.0, rear_accel = 0.0;
    for (const Occ& x : o) {
      const Vehicle& u = veh[static_cast<std::size_t>(x.vi)];
      if (x.s - u.length < rear) {
        rear = x.s - u.length;
        rear_speed = u.v;
        rear_accel = u.a;
      }
    }
    *gap_out = kInf;
    *leader_speed = 0.0;
    *leader_accel = 0.0;
    if (rear == kInf) return true;
    const double gap = rear - length;
    if (gap < min_gap) return false;
    *gap_out = gap;
    *leader_speed = rear_speed;
    *leader_accel = rear_accel;
    return true;
  }

  void spawn_flows() {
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
      double gap = kInf, leader_speed = 0.0, leader_accel = 0.0;
      if (!entry_free(entry, length, v.drv.idm.s0_m, &gap, &leader_speed, &leader_accel)) continue;
      fs.head_seed.reset();
      v.id = next_id++;
      v.flow = fs.real.flow;
      v.length = length;
      v.width = sc->traffic.vehicle.width_m;
      v.coll_length = sc->traffic.vehicle.collision_length_m;
      v.coll_width = sc->traffic.vehicle.collision_width_m;
      v.route = spec.route;
      v.route_pos = 0;
      v.lane = entry;
      v.s = length;
      // SUMO's departSpeed="max" (as SMARTS writes its flows): the fastest speed that is safe
      // by the car's own car-following model. SUMO's Krauss cars take Krauss's safe speed; for
      // an IDM car that speed (-T b + sqrt((T b)^2 + v_l^2 + 2 b (gap - s0))) is too fast: IDM
      // then brakes at its comfortable limit and beyond right after insertion (`interplay
      // calibrate`: 30-50 % of cars, SUMO 0 %). So: the fastest speed at which IDM asks for no
      // more than half its comfortable deceleration (bisection). Of the rules tried (gap >= s*,
      // a >= -b, a >= -b/2) this one is closest to SUMO on calibrate's statistics, with no hard
      // braking (docs/traffic.md).
      // An empty entry lane: the leader is farther along the route (a car standing past the
      // line of a short approach).
      if (gap == kInf) {
        const Leader far = leader_of(v, -1, entry, v.s, opt.lookahead_m);
        if (far.vi >= 0) {
          gap = far.gap;
          leader_speed = far.v;
          leader_accel = veh[static_cast<std::size_t>(far.vi)].a;
        }
      }
      // SUMO inserts no faster than lets the car stop at its decel before a junction it may have
      // to yield at.
      double to_line = 0.0;
      const LaneId conn = approaching_connector(v, &to_line);
      if (conn != kNoLane) {
        bool may_yield = false;
        for (const ConflictView& cv : conflicts[static_cast<std::size_t>(conn)]) may_yield |= cv.rel != Rel::kPriority;
        if (may_yield) speed = std::min(speed, std::sqrt(2.0 * v.drv.idm.b_mps2 * std::max(to_line - kStopLineBuffer_m, 0.0)));
      }
      if (gap < kInf && gap > 0.0) {
        IdmDriver d = v.drv.idm;
        d.v0_mps = std::max(0.1, std::min(g->lane(entry).speed_limit_mps * v.drv.speed_factor, v.drv.speed_cap));
        const double cap = std::min(speed, d.v0_mps);
        const auto ok = [&](double u) { return idm_acceleration(d, u, gap, u - leader_speed, leader_accel) >= -0.5 * d.b_mps2; };
        if (!ok(cap)) {
          double lo = 0.0, hi = cap;
          for (int it = 0; it < 40; ++it) (ok(0.5 * (lo + hi)) ? lo : hi) = 0.5 * (lo + hi);
          speed = lo;
        }
      }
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

  // ---------------------------------------------------------------- motion

  void update_pose(Vehicle& v, double dt) {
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

  void advance(Vehicle& v, int vi, double a, double dt) {
    const LongitudinalState next = integrate(opt.scheme, {v.s, v.v}, a, dt);
    v.a = a;
    v.v = next.speed_mps;
    v.s = next.position_m;
    // Lateral move of a lane change.
    if (v.lc_from != kNoLane) {
      // Cars cannot slide sideways: at low speed the move slows so the lateral speed stays within
      // kMaxLaneChangeSlope of the forward speed (the peak rate of the quintic is 1.875 d0 / T).
      const double peak_rate = 1.875 * std::abs(v.lc_d0) / v.lc_duration;
      const double slow = peak_rate > 0 ? std::min(1.0, kMaxLaneChangeSlope * v.v / peak_rate) : 1.0;
      v.lc_t += dt * slow;
      const double u = v.lc_t / v.lc_duration;
      v.d = v.lc_d0 * (1.0 - smoothstep5(u));
      const double d_rate = -v.lc_d0 * smoothstep5_rate(u) / v.lc_duration * slow;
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
    }
  }

  void step() {
    const double dt = sc->simulation.step_s;
    rebuild_occupancy();
    // 1. Decisions and accelerations, all from the same snapshot.
    std::vector<double> acc(veh.size(), 0.0);
    std::vector<LaneId> change(veh.size(), kNoLane);
    std::vector<char> change_mandatory(veh.size(), 0);
    for (int i = 0; i < static_cast<int>(veh.size()); ++i) {
      Vehicle& v = veh[static_cast<std::size_t>(i)];
      if (!v.active || v.ego) continue;
      const Plan p = drive(i, true);
      acc[static_cast<std::size_t>(i)] = p.a;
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
        a = std::max(std::min(a, idm_free_acceleration(idm_on(v, v.lane), v.v) - noise), -v.drv.idm.emergency_mps2);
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

  // Drop despawned cars (slots are renumbered; ids stay).
  void compact() {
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

  OrientedBox collision_box(const Vehicle& v) const {
    // The collision box is aligned with the body's front (SMARTS's box at SUMO's car front).
    const Vec2 f = unit_from_heading(v.pose.heading_rad);
    return {{v.pose.position + f * (0.5 * v.length - 0.5 * v.coll_length), v.pose.heading_rad}, v.coll_length, v.coll_width};
  }

  void check_collisions() {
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

  // ---------------------------------------------------------------- ego

  void project_ego(Vehicle& e) {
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
      e.lane = kNoLane;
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
  }

  AgentState to_agent(const Vehicle& v) const {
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
    a.lane = v.lane;
    a.s_m = v.s;
    a.d_m = v.d;
    a.flow = v.flow;
    return a;
  }
};

World::World(std::shared_ptr<const Scenario> scenario, std::uint64_t seed, WorldOptions options)
    : impl_(std::make_unique<Impl>()) {
  impl_->sc = std::move(scenario);
  impl_->g = &impl_->sc->graph;
  impl_->opt = options;
  impl_->seed = seed;
  impl_->build_tables();
  impl_->draw_flows();
}

World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;
World::~World() = default;

void World::step() { impl_->step(); }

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
