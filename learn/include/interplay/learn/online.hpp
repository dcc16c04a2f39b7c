#pragma once
// Online learning, the paper's Algorithm 1: the ego explores the scenarios with the planner and the
// current predictor, every episode joins the replay buffer, and after each episode the predictor
// takes gradient steps on batches drawn across episodes.

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "interplay/learn/trainer.hpp"
#include "interplay/planner/params.hpp"
#include "interplay/sim/episode.hpp"

namespace interplay::learn {

/// Defaults are the paper's protocol.
struct TrainConfig {
  std::vector<std::string> scenario_files{"scenarios/intersection.yaml", "scenarios/merge.yaml", "scenarios/overtake.yaml"};
  int episodes = 1000;
  int min_buffer_episodes = 20;   ///< no gradient step before this many episodes are stored
  int steps_per_episode = 50;     ///< gradient steps after each episode
  int batch = 32;
  double epsilon_start = 1.0;     ///< probability that a planning cycle ignores the safety cost
  double epsilon_end = 0.05;
  int epsilon_decay_episodes = 475;
  bool exploration = true;        ///< false: epsilon = 0 throughout (the "no exploration" ablation)
  bool use_interaction = true;    ///< false: the decoder without the plan (the ablation)
  int replan_every = 15;          ///< executed steps per plan while training
  std::uint64_t seed = 1;
  int checkpoint_every = 50;      ///< episodes between model checkpoints
  int threads = 0;                ///< torch threads for gradient steps (0: every core); planning keeps 1
  /// Counterfactual data (docs/counterfactual.md): at every planning cycle of a training episode,
  /// this many candidates the ego did not execute are each rolled out in a fork of the world
  /// (sim::branch_log: the ego executing the candidate, traffic reacting) and stored as training
  /// samples beside the episode. 0: the paper's protocol (only what the ego did).
  int counterfactual_branches = 0;
  int counterfactual_steps = 30;  ///< the steps of each branch (its first sample's future)
  OptimParams optim;
  sim::EpisodeParams episode;     ///< world stepping and the ego's execution in training episodes
  planner::PlannerParams planner; ///< the planner of training episodes (exploration_epsilon follows the schedule)

  template <class V>
  void visit(V& v) {
    v.list("scenarios", scenario_files, "scenario files; episodes cycle through them");
    v.field("episodes", episodes, 1, 10000000, "", "training episodes");
    v.field("min_buffer_episodes", min_buffer_episodes, 1, 10000000, "", "no gradient step before this many episodes are stored");
    v.field("steps_per_episode", steps_per_episode, 0, 1000000, "", "gradient steps after each episode");
    v.field("batch", batch, 1, 4096, "", "samples per gradient step");
    v.field("epsilon_start", epsilon_start, 0.0, 1.0, "", "probability that a planning cycle ignores the safety cost, first episode");
    v.field("epsilon_end", epsilon_end, 0.0, 1.0, "", "the same after the decay");
    v.field("epsilon_decay_episodes", epsilon_decay_episodes, 0, 10000000, "", "episodes of the linear decay");
    v.field("exploration", exploration, "false: epsilon = 0 throughout (the w/o exploration ablation)");
    v.field("use_interaction", use_interaction, "false: the decoder does not see the plan (the w/o interaction ablation)");
    v.field("replan_every", replan_every, 1, 30, "steps", "executed steps per plan while training");
    v.field("seed", seed, 0.0, 9.0e15, "run seed: traffic, exploration, initial weights, sampling");
    v.field("checkpoint_every", checkpoint_every, 1, 10000000, "", "episodes between checkpoints");
    v.field("threads", threads, 0, 256, "", "torch threads for gradient steps; 0 = every core (planning uses 1)");
    v.field("counterfactual_branches", counterfactual_branches, 0, 64, "",
            "per planning cycle: candidates the ego did not execute, rolled out in forks of the world and stored as training samples (0: the paper's protocol)");
    v.field("counterfactual_steps", counterfactual_steps, 1, 300, "steps", "length of each counterfactual branch (30: a full 3 s future for its first sample)");
    v.section("optim", optim, "the paper's optimisation");
    v.section("world", episode.world, "traffic stepping in training episodes");
    v.section("execution", episode.execution, "how the ego follows its plan in training episodes");
    v.section("planner", planner, "the planner of training episodes (its exploration_epsilon is replaced by the schedule)");
  }
};

/// Reads a training configuration (YAML; every key optional, defaulting to `base`): unknown keys,
/// wrong types and impossible values are ConfigErrors naming file, line and key.
TrainConfig load_train_config(const std::filesystem::path& file, TrainConfig base = {});

/// The exploration probability of episode `k` (0-based): linear from start to end over the decay
/// episodes, then constant; 0 without exploration.
double epsilon_at(const TrainConfig& c, int episode);

struct EpisodeReport {
  int episode = 0;             ///< 1-based
  int episodes = 0;            ///< the run's length (as configured, or as --episodes extended it)
  std::string scenario;
  std::string outcome;
  long timesteps = 0;
  double epsilon = 0.0;
  double success_rate = 0.0;   ///< over the last 60 episodes
  long gradient_steps = 0;
  double loss = 0.0, ade = 0.0, fde = 0.0, learning_rate = 0.0;  ///< means over this episode's steps (0 before training starts)
  double seconds = 0.0;        ///< wall time of the episode and its training
  long branches = 0;           ///< counterfactual branches stored beside it
};

/// Runs the protocol, writing into `run_dir`: config.yaml (the merged configuration),
/// predictor_log.csv (steps, loss, lr, ADE, FDE), planner_log.csv (episodes, timesteps, collision,
/// success, success_rate), model.ipred, buffer.bin (the replay buffer, appended per episode) and
/// checkpoint/ (model, optimizer, schedule, random streams, counters; written atomically every
/// `checkpoint_every` episodes, on a stop and at the end). `stop` is polled between episodes
/// (Ctrl-C): the run checkpoints and returns. A new run refuses a folder that holds one.
void run_training(const TrainConfig& config, const std::filesystem::path& run_dir,
                  const std::function<void(const EpisodeReport&)>& progress, const std::atomic<bool>* stop = nullptr);

/// Continues the run in `run_dir` from its last checkpoint with its saved configuration (and
/// `episodes` raised to `episodes_override`, `threads` replaced by `threads_override`, when > 0):
/// with the saved thread count the result equals an uninterrupted run. Throws std::runtime_error
/// naming the file for a missing or corrupt checkpoint.
void resume_training(const std::filesystem::path& run_dir, int episodes_override, int threads_override,
                     const std::function<void(const EpisodeReport&)>& progress, const std::atomic<bool>* stop = nullptr);

}  // namespace interplay::learn
