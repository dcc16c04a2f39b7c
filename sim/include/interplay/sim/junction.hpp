#pragma once
// The junction rules as free functions over plain values (World applies them to its cars), so each
// can be tested without a world: SUMO's time windows for gap acceptance, the arrival estimate they
// use, commitment, and the stop with the deceleration needed.

#include "interplay/sim/idm.hpp"

namespace interplay::sim {

/// When a car's front reaches a conflict zone and when its rear has left it, seconds from now.
struct ZoneWindow {
  double arrive_s = 0.0;
  double leave_s = 0.0;
};

/// The earliest time to cover `d_m` from speed `v` accelerating at `a` up to `vmax` (0 for d <= 0;
/// at v >= vmax, constant speed).
double time_to_cover(double d_m, double v_mps, double a_mps2, double vmax_mps);

/// SUMO's gap acceptance (MSLink::blockedByFoe with jmTimegapMinor = gap_s): does a priority foe
/// with window `foe` block a car with window `me`? Behind a foe no gap is needed when the zone is a
/// crossing (`gap_s` when both go on in the same lane: a merge); ahead of one, the foe must arrive
/// `gap_s` after the car leaves, and no sooner than `critical_gap_s` from now.
bool foe_blocks(const ZoneWindow& me, const ZoneWindow& foe, bool merge, double gap_s, double critical_gap_s);

/// A decision to go is final once a stop at b before the line (`room_m` ahead) is no longer
/// possible, or the car is at the line (room under 0.5 m).
bool must_commit(double v_mps, double b_mps2, double room_m);

/// Stopping for a point `room_m` ahead (a line, a conflict zone, a lane end): IDM's stop (a
/// standing virtual leader there), but never harder than the constant deceleration v^2 / (2 room)
/// that stops the car at the point. IDM's own stop brakes early and, from speed, far beyond b, and
/// holds the car s0 short; SUMO's Krauss brakes toward the point with the deceleration needed.
/// With d.late_braking, Krauss's stop instead: late_approach to speed 0.
double stop_at_point(const IdmDriver& d, double v_mps, double room_m);

/// Krauss's braking for a lower speed `v_target_mps` (0: a stop) `room_m` ahead: nothing until the
/// constant deceleration needed reaches d.brake_onset b, then that deceleration; and never faster
/// next step than still lets the car brake to the target at b.
double late_approach(const IdmDriver& d, double v_mps, double v_target_mps, double room_m);

/// SUMO's safe stop speed for Krauss with the Euler update (MSCFModel::maximumSafeStopSpeedEuler):
/// the fastest speed from which braking at `b_mps2` in steps of `dt_s`, after `headway_s` at that
/// speed, stops within `gap_m`. SUMO's cautious approach to a minor link calls it with headway 0
/// over the foe visibility distance (4.5 m at b 4.5, dt 0.1: 6.59 m/s).
double krauss_safe_stop_speed(double gap_m, double b_mps2, double headway_s, double dt_s);

/// SUMO's safe following speed for Krauss with the Euler update (MSCFModel::maximumSafeFollowSpeed,
/// as its insertion calls it): the safe stop speed over the gap beyond the min gap (`net_gap_m`)
/// plus the leader's Euler braking distance at max(b, its b), after `headway_s` (tau).
double krauss_safe_follow_speed(double net_gap_m, double v_lead_mps, double b_lead_mps2, double b_mps2, double headway_s,
                                double dt_s);

/// The same with SUMO's ballistic update (MSCFModel::maximumSafeStopSpeedBallistic): the speed
/// after this step from which a car at `v_mps` accelerating evenly for `headway_s` (0: one step)
/// and then braking at `b_mps2` stops within `gap_m` (less SUMO's 1 mm slack); on insertion
/// (`inserting`) the car covers nothing before its first step.
double krauss_safe_stop_speed_ballistic(double gap_m, double v_mps, double b_mps2, double headway_s, double dt_s, bool inserting = false);
/// SUMO's ballistic safe following speed: the ballistic stop speed over the net gap plus the
/// leader's ballistic braking distance v_l^2 / (2 max(b, b_l)).
double krauss_safe_follow_speed_ballistic(double net_gap_m, double v_mps, double v_lead_mps, double b_lead_mps2, double b_mps2,
                                          double headway_s, double dt_s, bool inserting = false);

}  // namespace interplay::sim
