#pragma once
// How a lane change is executed, as free functions over plain values (World applies them; MOBIL's
// decision rules are in mobil.hpp): the quintic lateral move, its pace at low speed, and the
// braking a mandatory change may impose as the lane's end nears.

namespace interplay::sim {

/// Quintic smoothstep 10u^3 - 15u^4 + 6u^5 on [0, 1] (clamped), and its derivative.
double smoothstep5(double u);
double smoothstep5_rate(double u);

/// The lateral offset from the target lane's centre at progress u of a change that starts at
/// offset d0 (d0 (1 - smoothstep5(u)): zero lateral speed and acceleration at both ends), and its
/// derivative with respect to u.
double lane_change_offset(double d0_m, double u);
double lane_change_offset_rate(double d0_m, double u);

/// How fast a change of `duration_s` from offset d0 progresses at forward speed v (1: its nominal
/// pace). Cars cannot slide sideways: below the speed at which the quintic's peak lateral rate
/// (1.875 |d0| / duration) is `max_slope` of the forward speed, the move slows in proportion.
double lane_change_pace(double d0_m, double duration_s, double v_mps, double max_slope);

/// The deceleration a change may impose on the new follower (and the changer itself): b_safe
/// for a discretionary change; for a mandatory one up to `mandatory_factor` x b_safe, growing
/// from half the extra 100 m before the lane's end to all of it at the end.
double lane_change_safe_decel(double b_safe_mps2, double mandatory_factor, bool mandatory, double remaining_m);

}  // namespace interplay::sim
