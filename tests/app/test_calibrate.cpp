#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>

#include "traffic/calibrate.hpp"
#include "interplay/sim/scenario.hpp"

using namespace interplay;

namespace {

sim::Scenario intersection() {
  return sim::load_scenario(std::filesystem::path(INTERPLAY_SOURCE_DIR) / "scenarios" / "intersection.yaml");
}

const app::SweepPoint& at(const app::Sweep& s, double offset) {
  for (const app::SweepPoint& p : s.points)
    if (std::abs(p.offset - offset) < 1e-9) return p;
  FAIL("no sweep point at offset " << offset);
  return s.points.front();
}

}  // namespace

TEST_CASE("forced entry: both simulators' schedule, a major-road car going straight on") {
  const sim::Scenario sc = intersection();
  const auto plan = app::plan_forced_entry(sc);
  REQUIRE(plan);
  CHECK(sc.graph.lane(plan->approach.back()).name == "from_west/0");  // the near-side major lane, not the minor road opposite
  CHECK(plan->v_prio == doctest::Approx(13.89));
  for (const auto& r : plan->runs) {
    // The priority car starts before its line, and its nominal arrival keeps the offset.
    CHECK(r.prio_s_m <= sc.graph.lane(r.prio_lane).length_m());
    const double t_forced = (plan->forced_zone_m - sc.traffic.vehicle.length_m) / plan->v_forced;
    CHECK(r.t_prio_s - t_forced == doctest::Approx(r.offset).epsilon(0.05 / std::max(std::abs(r.offset), 0.5)));
  }
  // The SUMO routes name both cars, and the forced car ignores its foes.
  const app::SumoForcedRun run = app::forced_entry_sumo_run(sc, *plan, plan->runs.front());
  CHECK(run.routes.find("jmIgnoreFoeProb=\"1\"") != std::string::npos);
  CHECK(run.routes.find("id=\"priority\"") != std::string::npos);
}

TEST_CASE("world.ego_lane: front makes priority cars see a car entering the box when a traffic car would be seen") {
  // Priority cars that see the ego as any car on a connector (not only once it is in the zone, as
  // SUMO's cars see SMARTS's ego): where it counts as on the connector is what ego_lane decides.
  sim::Scenario sc = intersection();
  sc.traffic.driver.junction.ego_seen_in_zone_only = false;
  sim::WorldOptions centre_opts;
  centre_opts.ego_lane = sim::EgoLane::kCentre;
  const auto centre = app::forced_entry_sweep(sc, centre_opts);
  sim::WorldOptions front_opts;
  front_opts.ego_lane = sim::EgoLane::kFront;
  const auto front = app::forced_entry_sweep(sc, front_opts);
  REQUIRE(centre);
  REQUIRE(front);
  // Arriving 0.75 s after the forced car, the priority car starts braking once the forced car's
  // front is in the box: 2.5 m (0.29 s at 8.67 m/s) sooner when that front counts.
  const app::SweepPoint& c = at(*centre, 0.75), &f = at(*front, 0.75);
  REQUIRE(std::isfinite(c.onset_s));
  REQUIRE(std::isfinite(f.onset_s));
  CHECK(f.onset_s - c.onset_s == doctest::Approx(0.2).epsilon(0.6));
  CHECK(f.min_accel_mps2 > c.min_accel_mps2);  // and brakes less hard
  // Far from the junction nothing changes.
  CHECK(at(*front, -2.75).min_accel_mps2 == at(*centre, -2.75).min_accel_mps2);
}

TEST_CASE("calibrate reads both sides at SUMO's fcd precision: a car 2 mm beyond its min gap stands at it") {
  // Two cars on one lane at one sampled instant: the follower 2.5 + 0.002 m behind the leader's
  // rear (SUMO's geometric approach to minGap, as fcd-output writes it: 2.50), and one at 2.5 +
  // 0.006 m (2.51). Speeds are read to 0.01 m/s as well.
  const auto run = [](double extra) {
    std::vector<app::TrafficSample> s;
    s.push_back({1.0, "lead", "r/0", false, 100.0, 0.0, 0.0, 5.0});
    s.push_back({1.0, "car", "r/0", false, 100.0 - 5.0 - 2.5 - extra, 0.0041, 0.0, 5.0});
    return s;
  };
  app::TrafficStats close, farther;
  close.add(run(0.002), 0.1, 1.0);
  farther.add(run(0.006), 0.1, 1.0);
  REQUIRE(close.gaps_m.size() == 1);
  REQUIRE(farther.gaps_m.size() == 1);
  CHECK(close.gaps_m[0] == doctest::Approx(2.5).epsilon(1e-12));
  CHECK(farther.gaps_m[0] == doctest::Approx(2.51).epsilon(1e-12));
  CHECK(close.speeds_mps.size() == 2);
  for (const double v : close.speeds_mps) CHECK(v == 0.0);
}
