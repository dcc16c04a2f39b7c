// World: the lane-occupancy index (per-lane cars sorted by s) and the queries on it - the leader
// along the route across lane ends, diverges and merges; the follower; cars alongside (SUMO: MSLane).

#include "world_impl.hpp"

namespace interplay::sim {

LaneId World::Impl::secondary_lane(const Vehicle& v, double* s_out) const {
  if (v.lc_from != kNoLane) {
    const Lane& from = g->lane(v.lc_from);
    if (std::abs(v.d) > std::abs(v.lc_d0) - 0.5 * (from.width_m + v.width)) {
      *s_out = v.lc_from_s0 + (v.s - v.lc_to_s0);
      return v.lc_from;
    }
    return kNoLane;
  }
  // The ego, and a car of another simulator (its lane change is a lateral move we only see), sit
  // on a neighbour as far as their body pokes into it.
  if ((v.ego || !v.ext_id.empty()) && v.lane != kNoLane) {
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

void World::Impl::rebuild_occupancy() {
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

Leader World::Impl::leader_of(const Vehicle& me, int self, LaneId lane, double s_front, double lookahead) const {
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
            // A car waiting at its in-box waiting point yields there: it is not merging ahead yet.
            const double u_wait = wait_point(u, p);
            if (u_wait > 0.0 && !u.past_wait && x.s <= u_wait + 0.1) continue;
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

Leader World::Impl::follower_of(int self, LaneId lane, double s_rear) const {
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

LanePoint World::Impl::beside(LaneId from, double s, LaneId to, Vec2 p) const {
  const double hint = s * lane_len(to) / std::max(lane_len(from), 1e-9);
  return g->project_on_lane(to, p, hint, 15.0);
}

bool World::Impl::side_by_side(int self, LaneId lane, double s_front, double length) const {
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

}  // namespace interplay::sim
