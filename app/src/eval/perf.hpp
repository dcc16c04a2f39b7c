#pragma once
// Speed benchmarks (`interplay perf ...`) as JSON. They print figures; tests never assert on wall time.

#include <nlohmann/json.hpp>

#include "interplay/sim/benchmark.hpp"

namespace interplay::app {

using sim::benchmark_frenet;
using sim::benchmark_sim;
using sim::FrenetPerf;
using sim::SimPerf;

nlohmann::json to_json(const FrenetPerf& p);
nlohmann::json to_json(const SimPerf& p);

}  // namespace interplay::app
