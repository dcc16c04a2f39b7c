#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>

#include "interplay/sim/idm.hpp"
#include "interplay/sim/mobil.hpp"

using namespace interplay::sim;

namespace {
constexpr double kExact = 1e-12;
IdmDriver driver(double v0) {
  IdmDriver d;
  d.v0_mps = v0;  // a 2.6, b 4.5, T 1, s0 2.5, delta 4, floor 9
  return d;
}
}  // namespace

TEST_CASE("IDM: hand-computed values (Treiber's formula with the max(0, .) clamp)") {
  const IdmDriver d = driver(15.0);
  // s* = 2.5 + 10 + 10*2 / (2 sqrt(2.6*4.5)) = 15.4235267...
  CHECK(idm_desired_gap(d, 10.0, 2.0) == doctest::Approx(15.423526731023431).epsilon(kExact));
  // a = 2.6 [1 - (10/15)^4 - (15.4235/20)^2]
  CHECK(idm_acceleration(d, 10.0, 20.0, 2.0) == doctest::Approx(0.5401661037395566).epsilon(kExact));
  // A fast-receding leader: the dynamic term would be negative; the clamp leaves s* = s0.
  CHECK(idm_desired_gap(d, 5.0, -20.0) == doctest::Approx(2.5).epsilon(kExact));
  CHECK(idm_acceleration(d, 5.0, 10.0, -20.0) == doctest::Approx(2.4054012345679014).epsilon(kExact));
  // Free road at v0: zero; above v0 (a lowered limit) the linear term 2.6 (1 - 20/15).
  CHECK(idm_free_acceleration(d, 15.0) == doctest::Approx(0.0).epsilon(kExact));
  CHECK(idm_free_acceleration(d, 20.0) == doctest::Approx(-0.8666666666666665).epsilon(kExact));
  // No gap, or a hopeless one: the emergency floor.
  CHECK(idm_acceleration(d, 10.0, 0.0, 0.0) == -9.0);
  CHECK(idm_acceleration(d, 20.0, 1.0, 20.0) == -9.0);
  // A standing obstacle is a leader of speed 0.
  CHECK(idm_stop_at(d, 8.0, 30.0) == idm_acceleration(d, 8.0, 30.0, 8.0));
}

TEST_CASE("update schemes: ballistic and semi-implicit Euler, never reversing") {
  LongitudinalState x{100.0, 10.0};
  auto b = integrate(UpdateScheme::kBallistic, x, 2.0, 0.1);
  CHECK(b.position_m == doctest::Approx(100.0 + 1.0 + 0.01).epsilon(kExact));
  CHECK(b.speed_mps == doctest::Approx(10.2).epsilon(kExact));
  auto e = integrate(UpdateScheme::kEuler, x, 2.0, 0.1);
  CHECK(e.position_m == doctest::Approx(100.0 + 1.02).epsilon(kExact));
  CHECK(e.speed_mps == doctest::Approx(10.2).epsilon(kExact));
  // Stops inside the step: v^2 / (2 |a|) = 0.25 / 18.
  b = integrate(UpdateScheme::kBallistic, {0.0, 0.5}, -9.0, 0.1);
  CHECK(b.speed_mps == 0.0);
  CHECK(b.position_m == doctest::Approx(0.25 / 18.0).epsilon(kExact));
  e = integrate(UpdateScheme::kEuler, {0.0, 0.5}, -9.0, 0.1);
  CHECK(e.speed_mps == 0.0);
  CHECK(e.position_m == 0.0);
}

TEST_CASE("property sweep: a follower at a secure gap behind a leader that brakes to a stop never collides") {
  // Grid of speeds and gaps; the leader brakes at b = 4.5 to a standstill (the worst comfortable
  // case). The follower starts at least at the gap it needs to stop behind the leader at 9 m/s^2.
  const IdmDriver d = driver(30.0);
  int cases = 0;
  for (double vf = 0.0; vf <= 30.0; vf += 2.5)
    for (double vl = 0.0; vl <= 30.0; vl += 2.5)
      for (double extra : {0.0, 5.0, 20.0, 60.0}) {
        const double secure = d.s0_m + std::max(0.0, (vf * vf - vl * vl) / (2.0 * d.emergency_mps2)) + vf * 0.1;
        for (auto scheme : {UpdateScheme::kBallistic, UpdateScheme::kEuler}) {
          LongitudinalState f{0.0, vf}, l{secure + extra + 5.0, vl};
          double min_gap = 1e9, min_a = 0.0;
          for (int k = 0; k < 600; ++k) {
            const double gap = l.position_m - 5.0 - f.position_m;
            min_gap = std::min(min_gap, gap);
            const double a = idm_acceleration(d, f.speed_mps, gap, f.speed_mps - l.speed_mps);
            min_a = std::min(min_a, a);
            f = integrate(scheme, f, a, 0.1);
            l = integrate(scheme, l, -4.5, 0.1);
          }
          CAPTURE(vf);
          CAPTURE(vl);
          CAPTURE(extra);
          CHECK(min_gap > 0.0);
          CHECK(min_a >= -d.emergency_mps2);
          ++cases;
        }
      }
  CHECK(cases == 13 * 13 * 4 * 2);
}

TEST_CASE("MOBIL: hand-computed incentive, safety and keep-right bias") {
  // c gains 1.0, the new follower loses 0.6, the old follower gains 0.2.
  const MobilAccelerations a{0.0, 1.0, 0.5, -0.1, -0.5, -0.3};
  CHECK(mobil_gain(a, 0.5) == doctest::Approx(1.0 + 0.5 * (-0.6 + 0.2)).epsilon(kExact));  // 0.8
  MobilDriver d{0.5, 0.2, 0.3, 4.0};
  CHECK(mobil_accept(a, d, +1));   // left: 0.8 > 0.2 + 0.3
  CHECK(mobil_accept(a, d, -1));   // right: 0.8 > 0.2 - 0.3
  d.bias_mps2 = 0.7;
  CHECK_FALSE(mobil_accept(a, d, +1));  // left: 0.8 < 0.9
  CHECK(mobil_accept(a, d, -1));
  // Safety: the new follower would have to brake at 4.5 > b_safe = 4.
  const MobilAccelerations unsafe{0.0, 3.0, 0.0, -4.5, 0.0, 0.0};
  CHECK_FALSE(mobil_safe(unsafe, 4.0));
  CHECK_FALSE(mobil_accept(unsafe, MobilDriver{0.0, 0.0, 0.0, 4.0}, -1));
  CHECK(mobil_safe(unsafe, 5.0));
  // A selfish driver (p = 0) ignores the others.
  CHECK(mobil_gain(a, 0.0) == doctest::Approx(1.0).epsilon(kExact));
}

TEST_CASE("IDM+: the min of the two terms; at the desired gap a car near v0 holds its speed (IDM brakes)") {
  IdmDriver d;
  d.v0_mps = 10.0;
  const double v = 9.9, gap = idm_desired_gap(d, v, 0.0);  // s0 + v T
  CHECK(idm_acceleration(d, v, gap, 0.0) < -0.9 * d.a_max_mps2 * 0.9);  // IDM: free term ~0, interaction -a
  d.plus = true;
  CHECK(idm_acceleration(d, v, gap, 0.0) == doctest::Approx(0.0).epsilon(1e-12));
  // Far from the leader IDM+ is the free-road law; close to it, the interaction term alone.
  CHECK(idm_acceleration(d, 5.0, 1000.0, 0.0) == doctest::Approx(idm_free_acceleration(d, 5.0)).epsilon(1e-6));
  const double close = 0.5 * idm_desired_gap(d, 5.0, 0.0);
  CHECK(idm_acceleration(d, 5.0, close, 0.0) == doctest::Approx(d.a_max_mps2 * (1.0 - 4.0)));
}

TEST_CASE("capped free-road law: a_max up to v0, landing on v0 without overshoot; smooth is IDM's") {
  IdmDriver d;
  d.v0_mps = 10.0;
  d.free_road = FreeRoad::kCapped;
  CHECK(idm_free_acceleration(d, 0.0) == doctest::Approx(d.a_max_mps2));
  CHECK(idm_free_acceleration(d, 9.0) == doctest::Approx(d.a_max_mps2));  // IDM: a_max (1 - 0.9^4) = 0.34 a_max
  CHECK(idm_free_acceleration(d, 9.95) == doctest::Approx(0.05 / kCapStep_s));  // the last step lands on v0
  CHECK(idm_free_acceleration(d, 10.0) == doctest::Approx(0.0));
  CHECK(idm_free_acceleration(d, 12.0) < 0.0);  // above a lowered limit: the linear slow-down, as IDM
  d.free_road = FreeRoad::kSmooth;
  CHECK(idm_free_acceleration(d, 9.0) == doctest::Approx(d.a_max_mps2 * (1.0 - 0.6561)));
}

TEST_CASE("ACC (IDM + constant-acceleration heuristic): calmer than IDM for a leader pulling away, IDM where IDM is calmer") {
  IdmDriver d;
  d.v0_mps = 13.89;
  d.plus = true;
  // CAH by hand (Treiber & Kesting eq. 11.25). Leader faster, accelerating at 1: the first case
  // (v_l (v - v_l) = 8 (-3) = -24 <= -2 s a_l = -8): v^2 a_l / (v_l^2 - 2 s a_l).
  CHECK(cah_acceleration(d, 5.0, 4.0, 8.0, 1.0) == doctest::Approx(25.0 / 56.0));
  // Closing on a leader that keeps its speed: -(v - v_l)^2 / (2 s).
  CHECK(cah_acceleration(d, 10.0, 20.0, 6.0, 0.0) == doctest::Approx(-16.0 / 40.0));
  // Leader braking, slower than the follower could stop behind: the first case v^2 a_l / (v_l^2 - 2 s a_l).
  CHECK(cah_acceleration(d, 10.0, 20.0, 10.0, -2.0) == doctest::Approx(100.0 * -2.0 / (100.0 + 80.0)));
  // A leader's acceleration above a_max counts as a_max.
  CHECK(cah_acceleration(d, 5.0, 4.0, 8.0, 9.0) == doctest::Approx(25.0 * 2.6 / (64.0 - 8.0 * 2.6)));
  // Just inserted 3 m behind a faster leader: IDM brakes hard, ACC (c = 0.99) much less.
  const double idm = idm_acceleration(d, 5.0, 3.0, 5.0 - 8.0);
  d.coolness = 0.99;
  const double acc = idm_acceleration(d, 5.0, 3.0, 5.0 - 8.0, 1.0);
  CHECK(idm < -3.0);
  CHECK(acc > idm + 1.0);
  const double a_cah = 25.0 / 58.0;
  CHECK(acc == doctest::Approx(0.01 * idm + 0.99 * (a_cah + d.b_mps2 * std::tanh((idm - a_cah) / d.b_mps2))));
  // Where IDM asks for more than CAH (a free road ahead) ACC is IDM.
  CHECK(idm_acceleration(d, 5.0, 200.0, 0.0, 0.0) == doctest::Approx(idm_acceleration(d, 5.0, 200.0, 0.0)));
  // Coolness 0 is plain IDM whatever the leader does.
  d.coolness = 0.0;
  CHECK(idm_acceleration(d, 5.0, 3.0, -3.0, 1.0) == doctest::Approx(idm));
}

TEST_CASE("Krauss's release: behind a faster leader the dynamic term is the braking-distance difference") {
  IdmDriver d = driver(10.0);
  d.plus = true;
  d.T_s = 1.0;
  d.s0_m = 3.79;
  d.krauss_release = true;
  // v 6, leader 10 (dv -4): s* = 3.79 + max(0, 6 + (36 - 100) / 9) = 3.79 (the clamp); IDM's term
  // -24 / (2 sqrt(11.7)) = -3.508 leaves 3.79 + 2.492.
  CHECK(idm_desired_gap(d, 6.0, -4.0) == doctest::Approx(3.79).epsilon(kExact));
  CHECK(idm_desired_gap(d, 9.0, -1.0) == doctest::Approx(3.79 + 9.0 - 19.0 / 9.0).epsilon(kExact));
  // Closing in (dv > 0) and stops are IDM's.
  IdmDriver plain = d;
  plain.krauss_release = false;
  CHECK(idm_desired_gap(d, 8.0, 2.0) == idm_desired_gap(plain, 8.0, 2.0));
  CHECK(idm_stop_at(d, 8.0, 30.0) == idm_stop_at(plain, 8.0, 30.0));
  CHECK(idm_desired_gap(plain, 6.0, -4.0) == doctest::Approx(3.79 + 6.0 - 24.0 / (2.0 * std::sqrt(2.6 * 4.5))).epsilon(kExact));
  // A car at 6.5 m/s 4.2 m behind a leader at 10 (SUMO's insertion behind the overtake's column):
  // with the release it accelerates and settles at s0 + v T without braking or falling back
  // beyond it; IDM's term makes it brake and keep a wider gap for good (both capped at 10).
  const auto follow = [](const IdmDriver& dr) {
    double x = 0.0, v = 6.5, xl = 4.2, lowest = 0.0;
    for (int k = 0; k < 400; ++k) {
      const double a = idm_acceleration(dr, v, xl - x, v - 10.0);
      lowest = std::min(lowest, a);
      const auto next = integrate(UpdateScheme::kBallistic, {x, v}, a, 0.1);
      x = next.position_m;
      v = std::min(next.speed_mps, 10.0);
      xl += 1.0;
    }
    return std::pair{xl - x, lowest};
  };
  d.free_road = FreeRoad::kCapped;
  plain.free_road = FreeRoad::kCapped;
  const auto [gap_release, lowest_release] = follow(d);
  const auto [gap_idm, lowest_idm] = follow(plain);
  CHECK(gap_release == doctest::Approx(3.79 + 10.0).epsilon(0.01));
  CHECK(lowest_release >= 0.0);
  CHECK(gap_idm > 3.79 + 10.0 + 0.5);
  CHECK(lowest_idm < -1.0);
}
