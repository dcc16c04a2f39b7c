#include "interplay/sim/junction.hpp"

#include <algorithm>
#include <cmath>

namespace interplay::sim {

double time_to_cover(double d, double v, double a, double vmax) {
  if (d <= 0.0) return 0.0;
  vmax = std::max(vmax, 0.1);
  if (v >= vmax) return d / v;
  const double t1 = (vmax - v) / a;
  const double d1 = v * t1 + 0.5 * a * t1 * t1;
  if (d <= d1) return (-v + std::sqrt(v * v + 2.0 * a * d)) / a;
  return t1 + (d - d1) / vmax;
}

bool foe_blocks(const ZoneWindow& me, const ZoneWindow& foe, bool merge, double gap_s, double critical_gap_s) {
  const double follow_gap = merge ? gap_s : 0.0;
  if (foe.leave_s + follow_gap <= me.arrive_s) return false;  // it clears before I arrive
  if (foe.arrive_s >= me.leave_s + gap_s && foe.arrive_s >= critical_gap_s) return false;  // I clear first
  return true;
}

bool must_commit(double v, double b, double room) { return v * v > 2.0 * b * std::max(room, 0.0) || room < 0.5; }

double stop_at_point(const IdmDriver& d, double v, double room) {
  const double a_idm = idm_stop_at(d, v, room);
  if (v <= 0.0) return a_idm;
  return std::max(a_idm, -v * v / (2.0 * std::max(room, 0.01)));
}

}  // namespace interplay::sim
