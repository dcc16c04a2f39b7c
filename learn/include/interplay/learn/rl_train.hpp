#pragma once
// `interplay train-rl`: the paper's RL baselines (Table 1) trained in the driving environment on
// the three scenarios in rotation, with the same flows, logs, checkpoints and resume as
// `interplay train` (online.hpp), and trained policies that `interplay bench --policy` drives.
// Plain C++: the LibTorch side is in libinterplay_neural (rl_train.cpp).

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "interplay/learn/driving_env.hpp"
#include "interplay/learn/rl.hpp"

namespace interplay::learn {

enum class RlAlgo { kPpo, kSac, kTd3 };
const char* to_string(RlAlgo a);

/// Defaults: RL_BASELINES.md §5 (Stable-Baselines3 1.x values; the deliberate choices there:
/// TD3 with N(0, 0.1) exploration and SB3 >= 2.3's per-step schedule, learning_starts 100, a
/// buffer holding the whole budget, PPO 2048 x 64 x 10), the attention extractor on every network.
struct RlTrainConfig {
  RlAlgo algo = RlAlgo::kPpo;
  std::vector<std::string> scenario_files{"scenarios/intersection.yaml", "scenarios/merge.yaml", "scenarios/overtake.yaml"};
  std::uint64_t seed = 1;
  /// Simulator steps of training: the run ends with the episode in which it is reached. The
  /// default is the sum of `timesteps` in models/rl/budget.planner_log.csv, the 1000 episodes of
  /// the first protocol-length `interplay train` run (seed 1): the shipped RL policies were trained
  /// with it, so it stays fixed when the shipped model is retrained (--budget-from takes another
  /// run's log).
  int budget_steps = 122108;
  int checkpoint_every = 50;  ///< episodes between checkpoints
  int threads = 1;            ///< torch intra-op threads (results depend on it)
  DrivingEnvConfig env;
  rl::PpoConfig ppo;
  rl::SacConfig sac;
  rl::Td3Config td3;

  RlTrainConfig() {
    ppo.extractor.kind = sac.extractor.kind = td3.extractor.kind = rl::ExtractorConfig::Kind::kAttention;
    sac.buffer_size = td3.buffer_size = 1000000;  // more than the budget's decisions: nothing is ever evicted
  }

  template <class V>
  void visit(V& v) {
    v.choice("algo", algo, {{"ppo", RlAlgo::kPpo}, {"sac", RlAlgo::kSac}, {"td3", RlAlgo::kTd3}}, "the algorithm");
    v.list("scenarios", scenario_files, "scenario files; episode k runs scenario k mod n");
    v.field("seed", seed, 0.0, 9.0e15, "run seed: traffic (the flows of `interplay train` with this seed), weights, actions");
    v.field("budget_steps", budget_steps, 1, 2000000000, "steps",
            "simulator steps of training (default: the 1000 training episodes in models/rl/budget.planner_log.csv); the last episode is finished");
    v.field("checkpoint_every", checkpoint_every, 1, 10000000, "", "episodes between checkpoints");
    v.field("threads", threads, 1, 256, "", "torch intra-op threads (a run is reproducible for a thread count)");
    v.section("env", env, "the driving environment: action mapping, decision rate, reward cost, traffic");
    v.section("ppo", ppo, "PPO (used when algo = ppo)");
    v.section("sac", sac, "SAC (used when algo = sac)");
    v.section("td3", td3, "TD3 (used when algo = td3)");
  }
};

/// Reads a configuration (YAML, every key optional, defaulting to `base`); ConfigErrors name file,
/// line and key.
RlTrainConfig load_rl_train_config(const std::filesystem::path& file, RlTrainConfig base = {});
/// Sum of the `timesteps` column of a planner_log.csv of `interplay train` (throws naming the file
/// and line for anything else).
long budget_from_planner_log(const std::filesystem::path& file);

struct RlEpisodeReport {
  int episode = 0;  ///< 1-based
  std::string scenario, outcome;
  long timesteps = 0;      ///< this episode's simulator steps
  long sim_steps = 0;      ///< all so far
  long budget = 0;
  double episode_return = 0.0;
  double success_rate = 0.0;  ///< last 60 episodes
  long updates = 0;
  rl::Metrics metrics;     ///< the last update's
  double seconds = 0.0;
};

/// Trains into `run_dir`: config.yaml, planner_log.csv (episodes, timesteps, collision, success,
/// success_rate as `interplay train` writes it, then sim_steps, return, scenario, outcome,
/// updates, seconds), rl_log.csv (each episode's last update metrics, long format), policy.pt (the
/// agent without its memory: `bench --policy`), checkpoint/ (agent with replay buffer or
/// rollout, state.json; atomic, every checkpoint_every episodes, on a stop and at the end).
/// `stop` is polled between decisions; a stop checkpoints at the last finished episode.
void run_rl_training(const RlTrainConfig& config, const std::filesystem::path& run_dir,
                     const std::function<void(const RlEpisodeReport&)>& progress, const std::atomic<bool>* stop = nullptr);
/// Continues from the last checkpoint with the saved configuration (`budget_override` > 0 raises
/// the budget); the result equals an uninterrupted run.
void resume_rl_training(const std::filesystem::path& run_dir, long budget_override,
                        const std::function<void(const RlEpisodeReport&)>& progress, const std::atomic<bool>* stop = nullptr);

class DrivingPolicy;
/// Reads a policy.pt (or a checkpoint's agent.pt) for deterministic driving; `threads`: torch's
/// intra-op threads (process-wide). Throws std::runtime_error naming the file when it is not one.
std::unique_ptr<DrivingPolicy> load_policy(const std::string& file, int threads);

/// A trained policy (policy.pt): deterministic actions for driving observations.
class DrivingPolicy {
 public:
  virtual ~DrivingPolicy() = default;
  virtual std::vector<float> act(const std::vector<float>& obs) = 0;
  virtual const DrivingEnvConfig& env() const = 0;
  virtual std::string algo() const = 0;
  /// Drives an episode in progress to its end.
  void drive(sim::Episode& episode);
};

}  // namespace interplay::learn

namespace interplay::learn {

/// Speed of the RL baselines (`interplay perf rl`): figures only, never asserted.
struct RlPerf {
  std::string algo;
  int threads = 1;
  int d_model = 0;
  double env_step_ms = 0.0;     ///< median: one decision of the environment (N simulator steps, reward)
  double act_ms = 0.0;          ///< median: one deterministic policy decision (batch 1)
  double update_ms = 0.0;       ///< median: one update (SAC/TD3: a gradient step; PPO: a whole rollout's epochs)
  double updates_per_decision = 0.0;
  double sim_steps_per_decision = 0.0;
  long budget_steps = 0;
  double estimated_training_min = 0.0;  ///< budget / steps per decision x (env + sampled act + updates per decision)
};

/// Collects `decisions` decisions with random actions from the configuration's scenarios, then
/// times the agent's decisions and `updates` of its updates on them.
RlPerf benchmark_rl(const RlTrainConfig& config, int decisions, int updates);

}  // namespace interplay::learn
