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

double late_approach(const IdmDriver& d, double v, double v_target, double room) {
  // At the point (a stop lands on it to the millimetre): stay, instead of creeping the last
  // centimetres in jumps (the cars queued behind would never stand).
  if (v_target <= 0.0 && room < 0.1 && v < 0.1) return -v / kCapStep_s;
  const double r = std::max(room, 0.01);
  const double need = (v_target * v_target - v * v) / (2.0 * r);
  if (v > v_target && need <= -d.brake_onset * d.b_mps2) return need;
  // Krauss's free speed: the fastest speed w after this step from which braking at b still
  // reaches the target at the point. With the ballistic step the car covers (v + w) dt / 2, so
  // w^2 - v_target^2 <= 2 b (room - (v + w) dt / 2), solved for w.
  const double bdt = d.b_mps2 * kCapStep_s;
  const double c = v_target * v_target + 2.0 * d.b_mps2 * r - bdt * v;
  const double w = c > 0.0 ? 0.5 * (-bdt + std::sqrt(bdt * bdt + 4.0 * c)) : 0.0;
  // A car at or below the target needs no braking for it: near the point the bound above would
  // brake it anyway (it cannot pass the point within the step at the target), and every car at
  // its limit braked 0.4 s before each lane end.
  if (v <= v_target) return std::max((w - v) / kCapStep_s, 0.0);
  return (w - v) / kCapStep_s;
}

double krauss_safe_stop_speed(double gap, double b, double h, double dt) {
  if (gap < 0.0) return 0.0;
  // The staircase of an Euler stop: n full steps of b dt, the last partial step and the
  // headway at the speed reached.
  const double q = b * dt;
  const double n = std::floor(0.5 - (h - 0.5 * std::sqrt(dt * dt + 4.0 * (dt * (2.0 * gap / q - h) + h * h))) / dt);
  const double d = 0.5 * n * (n - 1.0) * q * dt + n * q * h;
  return n * q + (gap - d) / (n * dt + h);
}

double krauss_safe_follow_speed(double net_gap, double v_lead, double b_lead, double b, double h, double dt) {
  // The leader's braking distance on the Euler staircase (MSCFModel::brakeGapEuler, headway 0).
  const double q = std::max(b, b_lead) * dt;
  const double steps = std::floor(v_lead / q);
  const double lead_brake = dt * (steps * v_lead - q * steps * (steps + 1.0) / 2.0);
  return krauss_safe_stop_speed(net_gap + lead_brake, b, h, dt);
}

double krauss_safe_stop_speed_ballistic(double gap, double v, double b, double h, double dt, bool inserting) {
  gap = std::max(0.0, gap - 0.001);  // SUMO's NUMERICAL_EPS
  if (inserting) {
    // The car covers nothing until its first step: tau at v0, then braking at b.
    const double bh = b * h;
    return -bh + std::sqrt(bh * bh + 2.0 * b * gap);
  }
  const double tau = h == 0.0 ? dt : h;
  const double v0 = std::max(0.0, v);
  if (v0 * tau >= 2.0 * gap) {
    // A stop within tau: the even deceleration that stops at the gap.
    if (gap == 0.0) return 0.0;
    return v0 - v0 * v0 / (2.0 * gap) * dt;
  }
  // Accelerate evenly to v1 over tau (covering tau (v0 + v1) / 2), then brake at b.
  const double bh2 = 0.5 * b * tau;
  const double v1 = -bh2 + std::sqrt(bh2 * bh2 + b * (2.0 * gap - tau * v0));
  return v0 + (v1 - v0) / tau * dt;
}

double krauss_safe_follow_speed_ballistic(double net_gap, double v, double v_lead, double b_lead, double b, double h, double dt,
                                          bool inserting) {
  const double bl = std::max(b, b_lead);
  const double lead_brake = v_lead > 0.0 ? 0.5 * v_lead * v_lead / bl : 0.0;
  return krauss_safe_stop_speed_ballistic(net_gap + lead_brake, v, b, h, dt, inserting);
}

double stop_at_point(const IdmDriver& d, double v, double room) {
  if (d.late_braking) return late_approach(d, v, 0.0, room);
  const double a_idm = idm_stop_at(d, v, room);
  if (v <= 0.0) return a_idm;
  return std::max(a_idm, -v * v / (2.0 * std::max(room, 0.01)));
}

}  // namespace interplay::sim
