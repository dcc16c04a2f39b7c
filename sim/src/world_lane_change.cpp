// World: lane changes. MOBIL decisions (mandatory and discretionary), their continuous execution
// and the abort when the gap is taken (SUMO: MSLCM).

#include "world_impl.hpp"

namespace interplay::sim {

LaneId World::Impl::mobil(int vi, bool* mandatory_out) const {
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
    const double b_safe = lane_change_safe_decel(v.drv.safe_decel, v.drv.mandatory_factor, mandatory, remaining);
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

void World::Impl::start_lane_change(Vehicle& v, LaneId target, bool mandatory) {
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

void World::Impl::abort_lane_change(Vehicle& v) {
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

bool World::Impl::old_lane_free(const Vehicle& v, int vi) const {
  const double s_old = v.lc_from_s0 + (v.s - v.lc_to_s0);
  Vehicle back = v;
  back.lane = v.lc_from;
  back.route_pos = -1;
  const Leader l = leader_of(back, vi, v.lc_from, s_old, 30.0);
  const Leader f = follower_of(vi, v.lc_from, s_old - v.length);
  return !(l.vi >= 0 && l.gap < kLaneChangeMinGap_m) && !(f.vi >= 0 && f.gap < kLaneChangeMinGap_m);
}

bool World::Impl::gap_taken(const Vehicle& v, int vi) const {
  const Leader l = leader_of(v, vi, v.lane, v.s, 30.0);
  const Leader f = follower_of(vi, v.lane, v.s - v.length);
  return (l.vi >= 0 && l.gap < 0.5 * v.drv.idm.s0_m) || (f.vi >= 0 && f.gap < 0.5);
}

}  // namespace interplay::sim
