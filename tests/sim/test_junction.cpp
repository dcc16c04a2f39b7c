// The junction and lane-change rules on their own (sim/junction.hpp, sim/lane_change.hpp), by
// hand-computed cases; test_reactive.cpp and test_world.cpp check them inside a world.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

#include "interplay/sim/junction.hpp"
#include "interplay/sim/lane_change.hpp"

using namespace interplay::sim;

TEST_CASE("time_to_cover: constant acceleration up to vmax, then constant speed") {
  CHECK(time_to_cover(0.0, 5.0, 2.0, 10.0) == 0.0);
  CHECK(time_to_cover(-3.0, 5.0, 2.0, 10.0) == 0.0);
  CHECK(time_to_cover(20.0, 10.0, 2.0, 10.0) == doctest::Approx(2.0));  // at vmax already
  // From rest at 2 m/s^2: 4 m in 2 s (still below vmax = 10).
  CHECK(time_to_cover(4.0, 0.0, 2.0, 10.0) == doctest::Approx(2.0));
  // From rest to 10 m/s takes 5 s and 25 m; 45 m: 5 s + 20 m at 10 m/s = 7 s.
  CHECK(time_to_cover(45.0, 0.0, 2.0, 10.0) == doctest::Approx(7.0));
}

TEST_CASE("foe_blocks: SUMO's windows for a crossing and a merge") {
  const double gap = 1.0;
  const ZoneWindow me{3.0, 5.0};  // I reach the zone in 3 s and leave it at 5 s
  // Behind a foe: on a crossing no gap is needed; a merge needs gap_s.
  CHECK_FALSE(foe_blocks(me, {1.0, 3.0}, false, gap, 0.0));
  CHECK_FALSE(foe_blocks(me, {1.0, 2.9}, false, gap, 0.0));
  CHECK(foe_blocks(me, {1.0, 3.1}, false, gap, 0.0));  // still in the zone when I arrive
  CHECK(foe_blocks(me, {1.0, 2.5}, true, gap, 0.0));   // merge: it left 0.5 s before, needs 1 s
  CHECK_FALSE(foe_blocks(me, {0.5, 2.0}, true, gap, 0.0));
  // Ahead of a foe: it must arrive gap_s after I leave.
  CHECK_FALSE(foe_blocks(me, {6.0, 8.0}, false, gap, 0.0));
  CHECK(foe_blocks(me, {5.9, 8.0}, false, gap, 0.0));
  // Overlapping windows always block.
  CHECK(foe_blocks(me, {4.0, 4.5}, false, gap, 0.0));
  // A critical gap on top: a foe 6 s away is not enough when 7 s are demanded.
  CHECK(foe_blocks(me, {6.0, 8.0}, false, gap, 7.0));
  CHECK_FALSE(foe_blocks(me, {7.0, 9.0}, false, gap, 7.0));
}

TEST_CASE("must_commit: once a stop at b is no longer possible, or at the line") {
  // 10 m/s needs 100 / (2 * 4.5) = 11.1 m to stop at 4.5 m/s^2.
  CHECK_FALSE(must_commit(10.0, 4.5, 12.0));
  CHECK(must_commit(10.0, 4.5, 11.0));
  CHECK_FALSE(must_commit(0.5, 4.5, 0.6));
  CHECK(must_commit(0.5, 4.5, 0.4));   // at the line
  CHECK(must_commit(0.0, 4.5, -1.0));  // past it
}

TEST_CASE("stop_at_point: IDM's stop, never harder than the deceleration the distance needs") {
  IdmDriver d;
  d.v0_mps = 13.89;
  d.plus = true;
  // From 14 m/s, 23 m before the point: IDM asks for far more than b; the kinematic need is
  // 196 / 46 = 4.26 m/s^2.
  CHECK(idm_stop_at(d, 14.0, 23.0) < -7.0);
  CHECK(stop_at_point(d, 14.0, 23.0) == doctest::Approx(-196.0 / 46.0));
  // Far out IDM's own (gentler) command stands.
  CHECK(stop_at_point(d, 5.0, 200.0) == doctest::Approx(idm_stop_at(d, 5.0, 200.0)));
  // Standing: IDM's (it holds the car; no kinematic term).
  CHECK(stop_at_point(d, 0.0, 1.0) == doctest::Approx(idm_stop_at(d, 0.0, 1.0)));
  // A slow car within s0 of the point rolls up to it instead of stopping hard s0 short.
  CHECK(idm_stop_at(d, 1.0, 1.5) < -4.0);
  CHECK(stop_at_point(d, 1.0, 1.5) == doctest::Approx(-1.0 / 3.0));
  // Integrated at 0.1 s from 14 m/s, 23 m out, it stops at the point without passing it and
  // without braking harder than the need it started with (plus the last step's rounding).
  double s = 0.0, v = 14.0, worst = 0.0;
  for (int k = 0; k < 200 && v > 0.0; ++k) {
    const double a = stop_at_point(d, v, 23.0 - s);
    worst = std::min(worst, a);
    const LongitudinalState x = integrate(UpdateScheme::kBallistic, {s, v}, a, 0.1);
    s = x.position_m;
    v = x.speed_mps;
  }
  CHECK(v == 0.0);
  CHECK(s <= 23.0);
  CHECK(s > 21.0);
  CHECK(worst > -6.0);
}

TEST_CASE("late_approach: Krauss's braking, late and at the deceleration needed, never too fast to brake at b") {
  IdmDriver d;
  d.b_mps2 = 4.5;
  d.brake_onset = 1.0;
  d.late_braking = true;
  // 14 m/s toward a stop 40 m ahead needs 196 / 80 = 2.45 m/s^2: no braking yet, and it may not
  // speed up past what still lets it brake at b (the free speed).
  const double far = late_approach(d, 14.0, 0.0, 40.0);
  CHECK(far > 0.0);
  const double w = 14.0 + far * 0.1;  // the speed after the step
  CHECK(w * w <= 2.0 * 4.5 * (40.0 - 0.5 * (14.0 + w) * 0.1) + 1e-6);
  // 20 m ahead it needs 4.9 m/s^2 >= b: that deceleration.
  CHECK(late_approach(d, 14.0, 0.0, 20.0) == doctest::Approx(-196.0 / 40.0));
  // A slower limit (a turn at 8 m/s) 10 m ahead: (64 - 196) / 20 = -6.6.
  CHECK(late_approach(d, 14.0, 8.0, 10.0) == doctest::Approx((64.0 - 196.0) / 20.0));
  // With onset 0.5 the same car brakes as soon as the need reaches b/2.
  IdmDriver early = d;
  early.brake_onset = 0.5;
  CHECK(late_approach(early, 14.0, 0.0, 40.0) == doctest::Approx(-196.0 / 80.0));
  // Standing at the point it stays (no creeping in jumps); 5 cm short and slow it stops there.
  CHECK(late_approach(d, 0.0, 0.0, 0.0) == 0.0);
  CHECK(late_approach(d, 0.05, 0.0, 0.05) == doctest::Approx(-0.5));
  // Integrated at 0.1 s from 14 m/s and 60 m out: cruises, then brakes at about b and stops at
  // the point, never past it, never harder than the first need plus rounding.
  double s = 0.0, v = 14.0, worst = 0.0, first_brake_room = -1.0;
  for (int k = 0; k < 300 && !(v == 0.0 && s > 50.0); ++k) {
    const double a = std::min(late_approach(d, v, 0.0, 60.0 - s), 0.0);  // cruising at 14 until then
    if (a < 0.0 && first_brake_room < 0.0) first_brake_room = 60.0 - s;
    worst = std::min(worst, a);
    const LongitudinalState x = integrate(UpdateScheme::kBallistic, {s, v}, a, 0.1);
    s = x.position_m;
    v = x.speed_mps;
  }
  CHECK(v == 0.0);
  CHECK(s <= 60.0 + 1e-2);  // rounding of the last step
  CHECK(s > 59.9);
  CHECK(first_brake_room < 196.0 / (2.0 * 4.5) + 2.0);  // late: within a step of the last moment
  CHECK(worst < -4.4);
  CHECK(worst > -5.0);
  // At its target speed a car is not braked for it, however close the point (it was, 0.4 s
  // before every lane end: the bound assumed it must not pass the point within the step).
  CHECK(late_approach(d, 13.89, 13.89, 0.2) >= 0.0);
  CHECK(late_approach(d, 13.0, 13.89, 0.2) >= 0.0);
  // With late_braking, stop_at_point is this law toward speed 0.
  CHECK(stop_at_point(d, 14.0, 20.0) == doctest::Approx(late_approach(d, 14.0, 0.0, 20.0)));
}

TEST_CASE("krauss_safe_stop_speed: SUMO's Euler staircase, braking at b in steps of dt after the headway") {
  // SUMO's braking distance for the Euler update (MSCFModel::brakeGap): n = floor(v / (b dt))
  // whole steps of b dt, then the headway at v.
  const auto brake_gap = [](double v, double b, double h, double dt) {
    const double q = b * dt;
    const double n = std::floor(v / q);
    return dt * (n * v - q * n * (n + 1.0) / 2.0) + v * h;
  };
  // The cautious approach's value: 4.5 m of visibility at b 4.5, headway 0 (6.59 m/s; the
  // continuous sqrt(2 b d) would be 6.36, and with SMARTS's tau of 1 s it is 3.39).
  CHECK(krauss_safe_stop_speed(4.5, 4.5, 0.0, 0.1) == doctest::Approx(6.5893).epsilon(1e-4));
  CHECK(krauss_safe_stop_speed(4.5, 4.5, 1.0, 0.1) == doctest::Approx(3.3882).epsilon(1e-4));
  for (const double gap : {0.3, 4.5, 20.0, 55.0})
    for (const double h : {0.0, 1.0}) {
      CAPTURE(gap);
      CAPTURE(h);
      const double v = krauss_safe_stop_speed(gap, 4.5, h, 0.1);
      CHECK(brake_gap(v, 4.5, h, 0.1) == doctest::Approx(gap));  // the fastest that still stops within it
      CHECK(brake_gap(v + 0.01, 4.5, h, 0.1) > gap);
    }
  CHECK(krauss_safe_stop_speed(-1.0, 4.5, 0.0, 0.1) == 0.0);
}

TEST_CASE("krauss_safe_follow_speed: SUMO's insertion speed, the stop speed over the gap plus the leader's braking distance") {
  // Behind a standing leader it is the safe stop speed over the gap.
  CHECK(krauss_safe_follow_speed(4.5, 0.0, 4.5, 4.5, 1.0, 0.1) == krauss_safe_stop_speed(4.5, 4.5, 1.0, 0.1));
  // A leader at 10 m/s brakes at 4.5 in 22 whole steps of 0.45: 0.1 (22 10 - 0.45 22 23 / 2) = 10.615 m.
  CHECK(krauss_safe_follow_speed(0.41, 10.0, 4.5, 4.5, 1.0, 0.1) == doctest::Approx(krauss_safe_stop_speed(0.41 + 10.615, 4.5, 1.0, 0.1)));
  // The overtake's column (min gap 3.79, tau 1): inserted 4.2 m behind a car at 10 m/s, SUMO's
  // car enters at 6.5 m/s or so, well below its leader; at s0 + tau v (13.79 m) at about 10.
  const double slow = krauss_safe_follow_speed(4.2 - 3.79, 10.0, 4.5, 4.5, 1.0, 0.1);
  CHECK(slow > 6.0);
  CHECK(slow < 7.0);
  CHECK(krauss_safe_follow_speed(10.0, 10.0, 4.5, 4.5, 1.0, 0.1) == doctest::Approx(10.0).epsilon(0.03));
  // The leader's braking counts at max(b, its b) (the conservative one): a leader that can brake
  // harder stops shorter; one said to brake more gently counts at the follower's b.
  CHECK(krauss_safe_follow_speed(2.0, 10.0, 9.0, 4.5, 1.0, 0.1) < krauss_safe_follow_speed(2.0, 10.0, 4.5, 4.5, 1.0, 0.1));
  CHECK(krauss_safe_follow_speed(2.0, 10.0, 2.0, 4.5, 1.0, 0.1) == krauss_safe_follow_speed(2.0, 10.0, 4.5, 4.5, 1.0, 0.1));
}

TEST_CASE("lane change execution: quintic offset, its pace at low speed, the mandatory safe deceleration") {
  CHECK(lane_change_offset(3.2, 0.0) == doctest::Approx(3.2));
  CHECK(lane_change_offset(3.2, 0.5) == doctest::Approx(1.6));
  CHECK(lane_change_offset(3.2, 1.0) == doctest::Approx(0.0));
  CHECK(lane_change_offset(3.2, 1.5) == doctest::Approx(0.0));  // clamped
  CHECK(lane_change_offset_rate(3.2, 0.0) == 0.0);  // smooth at both ends
  CHECK(lane_change_offset_rate(3.2, 1.0) == 0.0);
  CHECK(lane_change_offset_rate(3.2, 0.5) == doctest::Approx(-3.2 * 1.875));  // the peak
  // Pace: a 3.2 m change over 3 s peaks at 2 m/s laterally; at 0.2 slope that needs 10 m/s.
  CHECK(lane_change_pace(3.2, 3.0, 13.89, 0.2) == 1.0);
  CHECK(lane_change_pace(3.2, 3.0, 5.0, 0.2) == doctest::Approx(0.5));
  CHECK(lane_change_pace(3.2, 3.0, 0.0, 0.2) == 0.0);
  CHECK(lane_change_pace(0.0, 3.0, 0.0, 0.2) == 1.0);
  // Safe deceleration: discretionary b_safe; mandatory from 1.5 x (factor 2) up to 2 x at the end.
  CHECK(lane_change_safe_decel(4.0, 2.0, false, 10.0) == 4.0);
  CHECK(lane_change_safe_decel(4.0, 2.0, true, 300.0) == doctest::Approx(6.0));
  CHECK(lane_change_safe_decel(4.0, 2.0, true, 25.0) == doctest::Approx(7.0));
  CHECK(lane_change_safe_decel(4.0, 2.0, true, 0.0) == doctest::Approx(8.0));
}
