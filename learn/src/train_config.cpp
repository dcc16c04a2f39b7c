// The training configuration and the exploration schedule (no LibTorch: the binary reads these).

#include "interplay/learn/online.hpp"
#include "interplay/sim/config.hpp"

namespace interplay::learn {

namespace fs = std::filesystem;

TrainConfig load_train_config(const fs::path& file, TrainConfig c) {
  sim::load_yaml_file(sim::describe(c), file);
  return c;
}

double epsilon_at(const TrainConfig& c, int episode) {
  if (!c.exploration) return 0.0;
  if (c.epsilon_decay_episodes <= 0 || episode >= c.epsilon_decay_episodes) return c.epsilon_end;
  return c.epsilon_start + (c.epsilon_end - c.epsilon_start) * static_cast<double>(episode) / c.epsilon_decay_episodes;
}

}  // namespace interplay::learn
