#include "interplay/sim/idm.hpp"

#include <algorithm>
#include <cmath>

namespace interplay::sim {

namespace {
double power(double x, double delta) {
  if (delta == 4.0) {  // the common case, exactly: avoids pow on the hot path
    const double x2 = x * x;
    return x2 * x2;
  }
  return std::pow(x, delta);
}
}  // namespace

double idm_free_acceleration(const IdmDriver& d, double v) {
  if (d.v0_mps <= 0.0) return -d.b_mps2;
  if (v <= d.v0_mps) {
    if (d.free_road == FreeRoad::kCapped) return std::min(d.a_max_mps2, (d.v0_mps - v) / kCapStep_s);
    return d.a_max_mps2 * (1.0 - power(v / d.v0_mps, d.delta));
  }
  return d.a_max_mps2 * (1.0 - v / d.v0_mps);
}

double idm_desired_gap(const IdmDriver& d, double v, double dv) {
  // Krauss's release: the leader's braking distance exceeds the follower's by (v_l^2 - v^2) / (2 b).
  const double dynamic = d.krauss_release && dv < 0.0 ? dv * (2.0 * v - dv) / (2.0 * d.b_mps2)
                                                      : v * dv / (2.0 * std::sqrt(d.a_max_mps2 * d.b_mps2));
  return d.s0_m + std::max(0.0, v * d.T_s + dynamic);
}

double idm_acceleration(const IdmDriver& d, double v, double gap_m, double dv) {
  if (!(gap_m > 0.0)) return -d.emergency_mps2;
  const double ratio = idm_desired_gap(d, v, dv) / gap_m;
  const double a = d.plus ? std::min(idm_free_acceleration(d, v), d.a_max_mps2 * (1.0 - ratio * ratio))
                          : idm_free_acceleration(d, v) - d.a_max_mps2 * ratio * ratio;
  return std::max(a, -d.emergency_mps2);
}

double cah_acceleration(const IdmDriver& d, double v, double gap_m, double v_lead, double a_lead) {
  const double al = std::min(a_lead, d.a_max_mps2);
  const double denom = v_lead * v_lead - 2.0 * gap_m * al;
  if (v_lead * (v - v_lead) <= -2.0 * gap_m * al && denom > 0.0) return v * v * al / denom;
  const double closing = std::max(v - v_lead, 0.0);
  return al - closing * closing / (2.0 * gap_m);
}

double idm_acceleration(const IdmDriver& d, double v, double gap_m, double dv, double a_lead) {
  const double a_idm = idm_acceleration(d, v, gap_m, dv);
  if (d.coolness <= 0.0 || !(gap_m > 0.0)) return a_idm;
  const double a_cah = cah_acceleration(d, v, gap_m, v - dv, a_lead);
  if (a_idm >= a_cah) return a_idm;
  const double c = d.coolness;
  const double a = (1.0 - c) * a_idm + c * (a_cah + d.b_mps2 * std::tanh((a_idm - a_cah) / d.b_mps2));
  return std::max(a, -d.emergency_mps2);
}

LongitudinalState integrate(UpdateScheme scheme, LongitudinalState x, double a, double dt) {
  if (scheme == UpdateScheme::kEuler) {
    const double v = std::max(0.0, x.speed_mps + a * dt);
    return {x.position_m + v * dt, v};
  }
  if (scheme == UpdateScheme::kBallisticClamped) {
    // As MSVehicle::getDeltaPos computes it from the clamped speed: the acceleration that speed
    // implies, then x += (v + a' dt / 2) dt. The same value as (v + v') dt / 2 in exact
    // arithmetic; this order makes the two simulators agree to the last bits.
    const double v_end = std::max(0.0, x.speed_mps + a * dt);
    const double implied = (v_end - x.speed_mps) / dt;
    return {x.position_m + (x.speed_mps + 0.5 * (implied * dt)) * dt, v_end};
  }
  const double v_end = x.speed_mps + a * dt;
  if (v_end < 0.0) {
    // Stops inside the step: distance to standstill v^2 / (2 |a|).
    return {x.position_m + (a < 0.0 ? -0.5 * x.speed_mps * x.speed_mps / a : 0.0), 0.0};
  }
  return {x.position_m + x.speed_mps * dt + 0.5 * a * dt * dt, v_end};
}

}  // namespace interplay::sim
