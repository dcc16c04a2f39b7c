// The RL training configuration, the default budget's source and policy driving (no LibTorch).

#include <fstream>
#include <sstream>
#include <stdexcept>

#include "interplay/sim/files.hpp"
#include "interplay/learn/rl_train.hpp"
#include "interplay/sim/config.hpp"

namespace interplay::learn {

const char* to_string(RlAlgo a) {
  switch (a) {
    case RlAlgo::kPpo: return "ppo";
    case RlAlgo::kSac: return "sac";
    case RlAlgo::kTd3: return "td3";
  }
  return "?";
}

RlTrainConfig load_rl_train_config(const std::filesystem::path& file, RlTrainConfig c) {
  sim::load_yaml_file(sim::describe(c), file);
  return c;
}

long budget_from_planner_log(const std::filesystem::path& file) {
  std::istringstream in(sim::read_file(file));
  std::string line;
  if (!std::getline(in, line) || line.rfind("episodes,timesteps", 0) != 0)
    throw std::runtime_error(file.string() + ":1: expected the header \"episodes,timesteps,...\" of a planner_log.csv");
  long total = 0, rows = 0;
  for (int n = 2; std::getline(in, line); ++n) {
    if (line.empty()) continue;
    std::stringstream ss(line);
    std::string episode, steps;
    std::getline(ss, episode, ',');
    std::getline(ss, steps, ',');
    std::size_t used = 0;
    long v = -1;
    try {
      v = std::stol(steps, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != steps.size() || v < 0)
      throw std::runtime_error(file.string() + ":" + std::to_string(n) + ": timesteps: expected a count, got \"" + steps + "\"");
    total += v;
    ++rows;
  }
  if (rows == 0) throw std::runtime_error(file.string() + ": no episodes");
  return total;
}

void DrivingPolicy::drive(sim::Episode& ep) {
  while (!ep.done()) execute_action(ep, act(observe_driving(ep, env())), env());
}

}  // namespace interplay::learn
