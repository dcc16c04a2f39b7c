// World: unsignalized junctions. Gap acceptance by SUMO's time windows over the conflict table,
// cars in (or committed to) the box going first, stops with the deceleration needed (SUMO: MSLink).

#include "world_impl.hpp"

namespace interplay::sim {

LaneId World::Impl::approaching_connector(const Vehicle& v, double* dist) const {
  if (v.lane == kNoLane || g->lane(v.lane).is_connector()) return kNoLane;
  const LaneId n = route_next(v);
  if (n == kNoLane || !g->lane(n).is_connector()) return kNoLane;
  *dist = lane_len(v.lane) - v.s;
  return n;
}

bool World::Impl::yields_on(LaneId C) const {
  for (const ConflictView& cv : conflicts[static_cast<std::size_t>(C)])
    if (cv.rel != Rel::kPriority) return true;
  return false;
}

double World::Impl::wait_point(const Vehicle& v, LaneId C) const {
  return v.drv.wait_in_box ? box_wait[static_cast<std::size_t>(C)] : -1.0;
}

bool World::Impl::may_enter(const Vehicle& me, int self, LaneId C, double dist_to_line, double zones_before) const {
  const Lane& conn = g->lane(C);
  const double my_v = std::max(me.v, 0.0);
  const double a = me.drv.idm.a_max_mps2;
  const double vmax = conn.speed_limit_mps;
  for (const ConflictView& cv : conflicts[static_cast<std::size_t>(C)]) {
    if (cv.rel == Rel::kPriority) continue;  // cars in the box are handled by box_foe_gap()
    if (cv.my_begin >= zones_before) continue;  // taken at the waiting point inside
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
      return foe_blocks({my_arrive, my_leave}, {arrive, leave}, cv.kind != Conflict::Kind::kCrossing, me.drv.gap_s,
                        me.drv.critical_gap_s);
    };
    // Foes on the conflicting connector itself (with adjacent_approach_only, not for an adjacent
    // merge: SUMO's foe on the neighbouring lane counts only while it approaches its link)...
    if (!(me.drv.adjacent_approach_only && cv.kind == Conflict::Kind::kAdjacentMerge))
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

double World::Impl::arrival(const Vehicle& v, double dist) const {
  const double limit = v.lane != kNoLane ? g->lane(v.lane).speed_limit_mps : 13.89;
  return time_to_cover(dist, v.v, v.drv.idm.a_max_mps2, std::max(v.v, limit));
}

double World::Impl::box_foe_gap(const Vehicle& me, int self, LaneId C, double dist_to_conn_start) const {
  double gap = kInf;
  const double my_wait = wait_point(me, C);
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
      // SMARTS's ego announces nothing: SUMO's car sees it once its front is in the zone.
      if (f.ego && me.drv.ego_seen_in_zone_only && along < cv.foe_begin) return;
      // A car waiting at its in-box waiting point for this zone's traffic (SUMO's internal
      // junction: it yields there) is not ahead of me in it until it decides to go on.
      const double f_wait = wait_point(f, cv.foe);
      if (f_wait > 0.0 && !f.past_wait && cv.foe_begin >= f_wait && along <= f_wait + 0.1) return;
      const double to_end = cv.foe_end + f.length - along;
      if (to_end <= 0.0) return;  // it has cleared the zone
      // A car that took its gap at an in-box waiting point leaves as that test assumed, at full
      // acceleration from where it stood (to_end / v would have it stand there for good).
      const double f_leave = f.past_wait ? time_to_cover(to_end, f.v, f.drv.idm.a_max_mps2, std::max(f.v, g->lane(cv.foe).speed_limit_mps))
                                         : to_end / std::max(f.v, 1.0);
      if (f_leave + 0.5 < my_arrive) return;  // gone before I get there
      if (dist_to_conn_start > 0.0) {
        // I have not entered the junction: a car in it goes first if I can still stop (one
        // still approaching, if I can stop comfortably).
        const double decel = along >= 0.0 ? me.drv.idm.emergency_mps2 : me.drv.idm.b_mps2;
        if (me.v * me.v > 2.0 * decel * std::max(to_zone - 1.0, 0.01)) return;
      } else {
        // Both in the junction: first come, first served (ties to the lower id). Not for me while
        // I am to wait inside this zone (my waiting point lies in it): I would stand in it, not
        // pass, so a car already in the junction that needs it goes first.
        const bool wait_in_zone = my_wait > 0.0 && !me.past_wait && cv.my_begin < my_wait;
        const double f_arrive = arrival(f, cv.foe_begin - along);
        if (!wait_in_zone && (f_arrive > my_arrive || (f_arrive == my_arrive && f.id > me.id))) return;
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

}  // namespace interplay::sim
