#pragma once
// The state file (state.json) of a training checkpoint, `interplay train` and `train-rl`: what a
// run carries between episodes besides its model and optimiser files. Read and checked without
// LibTorch (a fuzz target runs the parsers): every field is validated before use, duplicate keys
// are errors, and each error is one line naming the file and the field.

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "interplay/learn/online.hpp"
#include "interplay/learn/rl_train.hpp"

namespace interplay::learn {

struct TrainState {
  TrainConfig config;
  int next_episode = 0;
  std::array<std::uint64_t, 4> sample_rng{};
  std::vector<int> recent;  ///< outcomes (1 success) of the last <= 60 episodes
  std::size_t buffer_records = 0;
  std::map<std::string, std::uintmax_t> bytes;  ///< predictor_log.csv, planner_log.csv, buffer.bin at the checkpoint
};

struct RlTrainState {
  RlTrainConfig config;
  int next_episode = 0;
  long sim_steps = 0;
  std::vector<int> recent;
  std::map<std::string, std::uintmax_t> bytes;  ///< planner_log.csv, rl_log.csv at the checkpoint
};

std::string train_state_text(const TrainState& s);
/// Throws std::runtime_error / sim::ConfigError naming `file` and the field.
TrainState parse_train_state(const std::string& text, const std::string& file);

std::string rl_train_state_text(const RlTrainState& s);
RlTrainState parse_rl_train_state(const std::string& text, const std::string& file);

}  // namespace interplay::learn
