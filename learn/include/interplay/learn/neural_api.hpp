#pragma once
// The LibTorch side of interplay (the neural predictor, its kernels, training) is one shared
// library, libinterplay_neural.so, that the binary loads only for the commands that need it: the
// others start without LibTorch's second of loading. This table is its whole interface.

#include <atomic>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "interplay/learn/benchmark.hpp"
#include "interplay/learn/online.hpp"
#include "interplay/learn/rl_train.hpp"
#include "interplay/predictor/benchmark.hpp"
#include "interplay/predictor/neural.hpp"
#include "interplay/sim/prediction.hpp"

namespace interplay::learn {

struct NeuralApi {
  /// An interplay checkpoint (.ipred) or the reference's weights (.json) as a planner predictor.
  std::unique_ptr<sim::Predictor> (*load_predictor)(const std::string& file, const std::string& device);
  predictor::ParityReport (*check_parity)(const std::filesystem::path& weights_json, const std::filesystem::path& case_dir);
  predictor::PredictorPerf (*benchmark_predictor)(const std::string& model, int threads, int candidates, int repeats,
                                                  std::uint64_t seed);
  TrainPerf (*benchmark_training)(const std::vector<std::string>& scenario_files, int threads, int batch, int steps,
                                  int reference_steps, std::uint64_t seed);
  void (*run_training)(const TrainConfig& config, const std::filesystem::path& run_dir,
                       const std::function<void(const EpisodeReport&)>& progress, const std::atomic<bool>* stop);
  void (*resume_training)(const std::filesystem::path& run_dir, int episodes_override, int threads_override,
                          const std::function<void(const EpisodeReport&)>& progress, const std::atomic<bool>* stop);
  std::string (*kernel_isa)();
  void (*run_rl_training)(const RlTrainConfig& config, const std::filesystem::path& run_dir,
                          const std::function<void(const RlEpisodeReport&)>& progress, const std::atomic<bool>* stop);
  void (*resume_rl_training)(const std::filesystem::path& run_dir, long budget_override,
                             const std::function<void(const RlEpisodeReport&)>& progress, const std::atomic<bool>* stop);
  std::unique_ptr<DrivingPolicy> (*load_policy)(const std::string& file, int threads);
  RlPerf (*benchmark_rl)(const RlTrainConfig& config, int decisions, int updates);
  /// Runs `f` with the named kernel set forced (benchmarks: every set in one run, on one machine).
  void (*with_kernels)(const std::string& set, const std::function<void()>& f);
};

}  // namespace interplay::learn

/// The table (C linkage, so the binary finds it with dlsym).
extern "C" const interplay::learn::NeuralApi* interplay_neural_api();
