// World: car following. IDM (with the scenario's IDM+, free-road law and ACC options) and every
// longitudinal constraint a car takes the minimum of (SUMO: MSCFModel).

#include "world_impl.hpp"

namespace interplay::sim {

IdmDriver World::Impl::idm_on(const Vehicle& v, LaneId lane) const {
  IdmDriver d = v.drv.idm;
  d.v0_mps = std::min(g->lane(lane).speed_limit_mps * v.drv.speed_factor, v.drv.speed_cap);
  return d;
}

double World::Impl::follow_accel(const Vehicle& v, LaneId lane, const Leader& l, bool* on_safe_speed) const {
  const IdmDriver d = idm_on(v, lane);
  if (l.vi < 0 || l.gap > opt.lookahead_m) return idm_free_acceleration(d, v.v);
  const Vehicle& leader = veh[static_cast<std::size_t>(l.vi)];
  double a = idm_acceleration(d, v.v, l.gap, v.v - l.v, leader.a);
  if (v.drv.krauss_safe_speed) {
    // SUMO's Krauss car drives at min(v + a dt, its safe following speed). As a cap, that safe
    // speed holds IDM+ back where IDM+ would close in faster (floored at -b: IDM's own command
    // handles emergencies, and a car closing in on a standing one approaches s0 geometrically, as
    // Krauss's does). As a floor behind a faster leader, it lets the car accelerate up to it (no
    // faster than the free-road term) where IDM's interaction term relaxes toward s* only gently:
    // IDM lags the moving safe speed by 0.2-0.5 m/s after an insertion close behind, falls back
    // and reaches s0 + v T 3 s early (the overtake's column).
    const double dt = sc->simulation.step_s;
    // Far behind, the safe speed is above anything the car can reach in the step, and both bounds
    // give back the IDM command (or the free-road term) exactly; skip its square root there (14 %
    // of perf sim's profile). Lower bounds: the leader's Euler braking distance is at least
    // v_l^2 / (2 b') - v_l dt, and a speed u is safe once the gap covers u tau + u^2 / (2 b).
    const double u = v.v + d.a_max_mps2 * dt;
    const double b_lead = std::max(d.b_mps2, leader.drv.idm.b_mps2);
    const bool far = (l.gap - d.s0_m) + l.v * l.v / (2.0 * b_lead) - l.v * dt >= u * v.drv.tau + u * u / (2.0 * d.b_mps2) + u * dt;
    const double safe = far                    ? kInf
                        : v.drv.krauss_ballistic ? krauss_safe_follow_speed_ballistic(l.gap - d.s0_m, v.v, l.v, leader.drv.idm.b_mps2, d.b_mps2, v.drv.tau, dt)
                                                 : krauss_safe_follow_speed(l.gap - d.s0_m, l.v, leader.drv.idm.b_mps2, d.b_mps2, v.drv.tau, dt);
    a = std::min(a, std::max((safe - v.v) / dt, -d.b_mps2));
    if (l.v > v.v) {
      const double up = std::min(idm_free_acceleration(d, v.v), (safe - v.v) / dt);
      if (up > a) {
        a = up;
        if (on_safe_speed) *on_safe_speed = true;
      }
    }
  }
  // Behind a standing car, stop at s0 (Krauss's minGap is a hard floor): IDM approaches s0 only
  // asymptotically and, in 0.1 s steps, settled up to 0.15 m inside it.
  if (l.v < kStandingSpeed_mps && v.v > 0.0 && l.gap > d.s0_m) return std::min(a, -v.v * v.v / (2.0 * (l.gap - d.s0_m)));
  return a;
}

auto World::Impl::drive(int vi, bool commit, bool lane_change_started) -> Plan {
  Vehicle& v = veh[static_cast<std::size_t>(vi)];
  const Lane& lane = g->lane(v.lane);
  const IdmDriver d = idm_on(v, v.lane);
  Plan out;
  const Leader lead = leader_of(v, vi, v.lane, v.s, opt.lookahead_m);
  bool on_safe = false;
  double a = follow_accel(v, v.lane, lead, &on_safe);
  const double a_follow = a;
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
          if (room < d.s0_m) a = std::min(a, stop_at_point(d, v.v, room));
        } else if (!route_end) {
          a = std::min(a, stop_at_point(d, v.v, std::max(offset, 0.01)));
        }
        break;
      }
      const double lim = std::min(g->lane(next).speed_limit_mps * v.drv.speed_factor, v.drv.speed_cap);
      if (d.late_braking && offset > 0.1) {
        a = std::min(a, late_approach(d, v.v, lim, offset));
      } else if (v.v > lim && offset > 0.1) {
        const double need = (lim * lim - v.v * v.v) / (2.0 * offset);
        if (need < -d.brake_onset * d.b_mps2) a = std::min(a, need);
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
    const double room = dist - kStopLineBuffer_m;
    // SUMO's cautious approach to a minor link (MSVehicle::planMoveInternal): until a car is within
    // the foe visibility of the line it cannot know the junction is clear, so it slows to the
    // speed from which it could still stop once it sees (maximumSafeStopSpeed over the visibility
    // distance with headway 0, SUMO's Euler staircase), braking as late as its onset allows, and
    // accelerates again from there. A car that can no longer slow to that speed goes on; one that
    // is slowing does not commit before it sees.
    bool cautious = false;
    if (v.drv.foe_visibility > 0.0 && v.committed != conn && room > v.drv.foe_visibility && yields_on(conn)) {
      const double vis = v.drv.foe_visibility;
      const double v_see = v.drv.krauss_ballistic ? krauss_safe_stop_speed_ballistic(vis, v.v, d.b_mps2, 0.0, sc->simulation.step_s)
                                                  : krauss_safe_stop_speed(vis, d.b_mps2, 0.0, sc->simulation.step_s);
      // SUMO aims the speed at the visibility point: its cars are down to it there (fcd-output:
      // 6.8-7.0 m/s 3.8-4.6 m before the line at b 4.5, then accelerating). The small margin
      // keeps a car braking at exactly b inside the rule.
      const double to_vis = room - vis;
      if (v.v * v.v - v_see * v_see <= 2.2 * d.b_mps2 * to_vis) {
        cautious = true;
        a = std::min(a, late_approach(d, v.v, v_see, to_vis));
      }
    }
    bool go = v.committed == conn;
    if (!go) {
      // With an in-box waiting point only the zones before it are decided here (none: SUMO's
      // link with an internal junction is open at its line), the rest from there.
      const double wait = wait_point(v, conn);
      go = may_enter(v, vi, conn, dist, wait > 0.0 ? wait : kInf);
      // A decision to go becomes final once the car could no longer stop comfortably before the
      // line (or is at it), wherever that is (SUMO: a vehicle that cannot brake for a link any
      // more passes it): from then on it goes, so a window that closes late never asks for an
      // emergency stop and nobody is stranded in the box. While a comfortable stop is possible
      // the decision is revised every step.
      if (go && commit && !cautious && must_commit(v.v, d.b_mps2, room)) v.committed = conn;
    }
    if (!go) {
      a = std::min(a, stop_at_point(d, v.v, std::max(room, 0.01)));
      out.yielding = true;
    }
    // The waiting point inside is a stop ahead from the approach on (SUMO plans its stop at the
    // internal junction's link as at any other), so the car arrives there slow enough; the
    // decision to pass it can be final before the line.
    const double wait = wait_point(v, conn);
    if (go && wait > 0.0 && !v.past_wait) {
      const double to_wait = dist + wait;
      const bool go_on = may_enter(v, vi, conn, dist);
      if (go_on && commit && !cautious && must_commit(v.v, d.b_mps2, to_wait)) v.past_wait = true;
      if (!go_on) a = std::min(a, stop_at_point(d, v.v, to_wait));
    }
    const double zone = box_foe_gap(v, vi, conn, dist);
    if (zone < kInf) a = std::min(a, stop_at_point(d, v.v, std::max(zone, 0.01)));
  } else if (lane.is_connector()) {
    // SUMO's internal junction: the gap test at the waiting point inside, revised every step
    // while a comfortable stop before it is possible, then final.
    const double wait = wait_point(v, v.lane);
    if (wait > 0.0 && !v.past_wait) {
      const double room = wait - v.s;
      const bool go = may_enter(v, vi, v.lane, -v.s);
      if (go && commit && must_commit(v.v, d.b_mps2, room)) v.past_wait = true;
      if (!go) {
        a = std::min(a, stop_at_point(d, v.v, std::max(room, 0.01)));
        out.yielding = true;
      }
    }
    const double zone = box_foe_gap(v, vi, v.lane, -v.s);
    if (zone < kInf) a = std::min(a, stop_at_point(d, v.v, std::max(zone, 0.01)));
  }
  out.a = std::max(a, -d.emergency_mps2);
  out.on_safe_speed = on_safe && out.a == a_follow;
  return out;
}

}  // namespace interplay::sim
