#pragma once
// Speed benchmarks (`interplay perf ...`). They print figures; tests never assert on wall time.

#include <cstdint>
#include <nlohmann/json.hpp>

#include "interplay/sim/scenario.hpp"

namespace interplay::app {

struct FrenetPerf {
  long queries = 0;
  double on_lane_per_s = 0.0;     ///< project() of points on lanes
  double anywhere_per_s = 0.0;    ///< project() of points anywhere in the network's bounds
  double max_roundtrip_error_m = 0.0;  ///< (x, y) -> (lane, s, d) -> (x, y) over the on-lane set
  double miss_fraction = 0.0;     ///< on-lane points that found no lane (should be 0)
};

/// Times Frenet projection over `queries` seeded random points.
FrenetPerf benchmark_frenet(const sim::Scenario& scenario, long queries, std::uint64_t seed);
nlohmann::json to_json(const FrenetPerf& p);

}  // namespace interplay::app
