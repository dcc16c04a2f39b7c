#include "interplay/sim/lane_change.hpp"

#include <algorithm>
#include <cmath>

namespace interplay::sim {

double smoothstep5(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * u * (u * (6.0 * u - 15.0) + 10.0);
}

double smoothstep5_rate(double u) {
  if (u <= 0.0 || u >= 1.0) return 0.0;
  return 30.0 * u * u * (u - 1.0) * (u - 1.0);
}

double lane_change_offset(double d0, double u) { return d0 * (1.0 - smoothstep5(u)); }

double lane_change_offset_rate(double d0, double u) { return -d0 * smoothstep5_rate(u); }

double lane_change_pace(double d0, double duration, double v, double max_slope) {
  const double peak_rate = 1.875 * std::abs(d0) / duration;
  return peak_rate > 0 ? std::min(1.0, max_slope * v / peak_rate) : 1.0;
}

double lane_change_safe_decel(double b_safe, double factor, bool mandatory, double remaining) {
  const double urgency = mandatory ? std::clamp(1.0 - remaining / 100.0, 0.5, 1.0) : 0.0;
  return b_safe * (mandatory ? 1.0 + (factor - 1.0) * urgency : 1.0);
}

}  // namespace interplay::sim
