#pragma once
// Speed of a gradient step (`interplay perf train`): figures only, never asserted.

#include <cstdint>
#include <string>
#include <vector>

#include "interplay/learn/trainer.hpp"

namespace interplay::learn {

struct TrainPerf {
  int threads = 1;
  int batch = 32;
  int steps = 0;                   ///< timed steps (after warm-up)
  std::string kernels;             ///< "avx512" or "portable"
  double sample_ms = 0.0;          ///< median: drawing and assembling a batch from the replay buffer
  StepTiming parts;                ///< medians of each part
  double step_ms = 0.0;            ///< median of whole steps (forward, loss, backward, clip, Adam)
  double step_min_ms = 0.0;
  double gflops = 0.0;             ///< the reference's FLOP count of a B = 32 step / step_ms
  double reference_step_ms = 0.0;  ///< median: the reference's LibTorch modules with torch::optim::Adam (0: not run)
  int reference_steps = 0;
};

/// Fills a replay buffer with a few seeded episodes of each scenario (rule-based ego), then times
/// `steps` gradient steps (after 3 warm-up steps) of a fresh model on batches drawn from it, and
/// `reference_steps` steps of the same model through the reference's modules.
TrainPerf benchmark_training(const std::vector<std::string>& scenario_files, int threads, int batch, int steps,
                             int reference_steps, std::uint64_t seed);

/// The multiply-add work of one B = 32 step of the reference implementation (forward, backward),
/// the unit of the GFLOP/s figures: 3 x 290.8 MFLOP per sample.
constexpr double kReferenceStepFlop = 27.9e9;

}  // namespace interplay::learn
