#pragma once
// Speed of the neural predictor (`interplay perf predictor`): figures only, never asserted.

#include <cstdint>
#include <string>

namespace interplay::predictor {

struct PredictorPerf {
  int threads = 1;
  int candidates = 21;
  int agents = 5;
  double planning_cycle_ms = 0.0;       ///< ours: encode once, folded decoder, all candidates in one batch
  double planning_cycle_gflops = 0.0;   ///< useful work / time
  double reference_pattern_ms = 0.0;    ///< K separate B = 1 full forward passes (the reference planner)
  double batched_forward_ms = 0.0;      ///< one full forward pass with B = K
  double flop_per_cycle = 0.0;
};

/// Random but valid scenes (5 present neighbours, full maps) with a model of random weights (or a
/// checkpoint / reference weights when `model` is given). `repeats` timed runs each, median.
PredictorPerf benchmark_predictor(const std::string& model, int threads, int candidates, int repeats, std::uint64_t seed);

}  // namespace interplay::predictor
