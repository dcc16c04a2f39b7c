#pragma once
// The simulator's speed benchmarks (`interplay perf frenet`, `interplay perf sim`): they return
// figures; nothing here prints, and no test asserts on them.

#include <cstdint>

#include "interplay/sim/scenario.hpp"

#include "interplay/sim/params.hpp"

namespace interplay::sim {

struct FrenetPerf {
  long queries = 0;
  double on_lane_per_s = 0.0;     ///< project() of points on lanes
  double anywhere_per_s = 0.0;    ///< project() of points anywhere in the network's bounds
  double max_roundtrip_error_m = 0.0;  ///< (x, y) -> (lane, s, d) -> (x, y) over the on-lane set
  double miss_fraction = 0.0;     ///< on-lane points that found no lane (should be 0)
};

/// Times Frenet projection over `queries` seeded random points.
FrenetPerf benchmark_frenet(const Scenario& scenario, long queries, std::uint64_t seed);

struct SimPerf {
  int vehicles = 0;
  double road_length_m = 0.0;
  long steps = 0;
  bool collisions = true;
  double seconds = 0.0;
  double steps_per_s = 0.0;
  double vehicle_updates_per_s = 0.0;
  double ns_per_vehicle_update = 0.0;
  long lane_changes = 0;
  long traffic_collisions = 0;
};

/// The traffic benchmark: a 3-lane straight road (2 km, or 20 km from 500 vehicles on) with a
/// periodic boundary (the end leads to the start), IDM + MOBIL at 0.1 s, `vehicles` cars, `steps`
/// steps on one thread. `driver` is the traffic's driver values beyond the cars' own IDM values
/// (the scenario defaults' `traffic.driver`: junction, lane-change and Krauss options).
SimPerf benchmark_sim(int vehicles, long steps, bool collisions, std::uint64_t seed, const DriverParams& driver = {});
}  // namespace interplay::sim
