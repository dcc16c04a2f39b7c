#pragma once
// Reinforcement-learning baselines of the paper's Table 1 (PPO, SAC, TD3; issue 12): environments,
// the algorithms behind one interface, and their training loops. LibTorch stays behind pimpls
// (learn/src/rl_*.cpp); this header is plain C++. ../shared/RL_BASELINES.md is the spec: Stable-
// Baselines3 (1.x) defaults and its correctness details (timeout bootstrap, per-minibatch
// advantage normalisation, the stable tanh log-probability, TD3's delayed updates).

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace interplay::learn::rl {

/// A Box (continuous, each dimension in [low, high]) or Discrete(n) space.
struct Space {
  bool discrete = false;
  int n = 0;                 ///< Discrete: number of actions
  std::vector<float> low;    ///< Box: per dimension
  std::vector<float> high;
  int dim() const { return discrete ? 1 : static_cast<int>(low.size()); }
};

/// One environment step. `terminated`: a terminal state (goal, crash; the target is the reward
/// alone). `truncated`: cut by a time limit (the target bootstraps from the next state).
struct StepResult {
  std::vector<float> obs;
  double reward = 0.0;
  bool terminated = false;
  bool truncated = false;
};

/// Gym-style environment. A continuous action arrives clipped to the action space; a discrete one
/// as a single value (the index).
class Env {
 public:
  virtual ~Env() = default;
  virtual Space observation_space() const = 0;
  virtual Space action_space() const = 0;
  virtual std::vector<float> reset(std::uint64_t seed) = 0;
  virtual StepResult step(const std::vector<float>& action) = 0;
};

/// Generalised advantage estimation over a rollout of T steps. values[t] = V(s_t);
/// next_values[t] = V(s_{t+1}), the state the step led to (the terminal observation at an
/// episode's end). terminated[t]: s_{t+1} is terminal (no bootstrap); episode_end[t]: the episode
/// ended at step t, by termination or truncation (the recursion does not cross it). A truncated
/// step bootstraps from V(s_{t+1}), as SB3's timeout bootstrap does.
///   delta_t = r_t + gamma (1 - terminated_t) next_values_t - values_t
///   A_t     = delta_t + gamma lambda (1 - episode_end_t) A_{t+1},  A_T = 0
///   returns = A + values (the critic's target)
struct Gae {
  std::vector<double> advantages;
  std::vector<double> returns;
};
Gae compute_gae(const std::vector<double>& rewards, const std::vector<double>& values, const std::vector<double>& next_values,
                const std::vector<char>& terminated, const std::vector<char>& episode_end, double gamma, double lambda);

/// Named scalars of one update (losses, entropy coefficient, clip fraction, ...).
using Metrics = std::map<std::string, double>;

/// What the networks see: the observation as it is (classic control), or the attention feature
/// extractor of RL_BASELINES.md §5 over the driving observation (learn/driving_env.hpp's layout:
/// the predictor's encoders with fresh weights, 3 x d_model features). Each network that SB3 gives
/// its own extractor has its own (SAC's and TD3's actor and critic; PPO's one is shared).
struct ExtractorConfig {
  enum class Kind { kFlat, kAttention };
  Kind kind = Kind::kFlat;
  int d_model = 128;
  int heads = 8;
  int ffn = 512;
  int hidden = 64;  ///< the state and waypoint MLPs: in -> hidden -> d_model

  template <class V>
  void visit(V& v) {
    v.choice("kind", kind, {{"flat", Kind::kFlat}, {"attention", Kind::kAttention}},
             "flat: the observation as is; attention: the predictor's encoders (driving observations)");
    v.field("d_model", d_model, 8, 1024, "", "attention: feature width (the paper's 128; 64 saves CPU)");
    v.field("heads", heads, 1, 64, "", "attention: heads (d_model must divide by it)");
    v.field("ffn", ffn, 8, 8192, "", "attention: feed-forward width of each block");
    v.field("hidden", hidden, 4, 4096, "", "attention: the state and waypoint MLPs' hidden width");
  }
};

/// Stable-Baselines3 (1.x) defaults; the classic-control tests use the tuned values written there.
struct SacConfig {
  std::vector<int> hidden = {256, 256};
  double learning_rate = 3e-4;  ///< actor, critics and the entropy coefficient
  int buffer_size = 1000000;
  int batch_size = 256;
  double gamma = 0.99;
  double tau = 0.005;           ///< Polyak factor of the target critics
  int learning_starts = 100;   ///< uniform random actions before this many steps
  int train_freq = 1;           ///< environment steps between updates
  int gradient_steps = 1;       ///< updates each time
  double init_entropy_coef = 1.0;  ///< automatic temperature, log alpha learned from here
  double target_entropy = 0.0;     ///< 0: -dim(A)
  ExtractorConfig extractor;

  template <class V>
  void visit(V& v) {
    v.list("hidden", hidden, 1, 4096, "", "actor and critic MLP widths (ReLU)");
    v.field("learning_rate", learning_rate, 1e-7, 1.0, "", "Adam: actor, critics, entropy coefficient");
    v.field("buffer_size", buffer_size, 1, 100000000, "", "replay capacity (transitions)");
    v.field("batch_size", batch_size, 1, 65536, "", "minibatch");
    v.field("gamma", gamma, 0.0, 1.0, "", "discount");
    v.field("tau", tau, 0.0, 1.0, "", "Polyak factor of the target critics");
    v.field("learning_starts", learning_starts, 0, 100000000, "", "uniform random actions before this many steps");
    v.field("train_freq", train_freq, 1, 100000, "", "environment steps between updates");
    v.field("gradient_steps", gradient_steps, 1, 100000, "", "updates each time");
    v.field("init_entropy_coef", init_entropy_coef, 1e-8, 1e3, "", "automatic temperature: alpha starts here");
    v.field("target_entropy", target_entropy, -1e3, 0.0, "", "0: -dim(A)");
    v.section("extractor", extractor, "the feature extractor (actor and critic have one each)");
  }
};

struct Td3Config {
  std::vector<int> hidden = {400, 300};
  double learning_rate = 1e-3;
  int buffer_size = 1000000;
  int batch_size = 256;  ///< SB3 >= 2.3 (100 before, with per-episode training)
  double gamma = 0.99;
  double tau = 0.005;
  int learning_starts = 100;
  int train_freq = 1;
  int gradient_steps = 1;
  int policy_delay = 2;           ///< actor and targets updated every policy_delay critic updates
  double target_policy_noise = 0.2;
  double target_noise_clip = 0.5;
  double exploration_noise = 0.1;  ///< N(0, sigma) on the actor's output while collecting; 0 = SB3's default (none)
  ExtractorConfig extractor;

  template <class V>
  void visit(V& v) {
    v.list("hidden", hidden, 1, 4096, "", "actor and critic MLP widths (ReLU)");
    v.field("learning_rate", learning_rate, 1e-7, 1.0, "", "Adam: actor and critics");
    v.field("buffer_size", buffer_size, 1, 100000000, "", "replay capacity (transitions)");
    v.field("batch_size", batch_size, 1, 65536, "", "minibatch (SB3 >= 2.3: 256)");
    v.field("gamma", gamma, 0.0, 1.0, "", "discount");
    v.field("tau", tau, 0.0, 1.0, "", "Polyak factor of the targets");
    v.field("learning_starts", learning_starts, 0, 100000000, "", "uniform random actions before this many steps");
    v.field("train_freq", train_freq, 1, 100000, "", "environment steps between updates");
    v.field("gradient_steps", gradient_steps, 1, 100000, "", "critic updates each time");
    v.field("policy_delay", policy_delay, 1, 1000, "", "actor and targets updated every this many critic updates");
    v.field("target_policy_noise", target_policy_noise, 0.0, 10.0, "", "target policy smoothing: N(0, this) on the target action");
    v.field("target_noise_clip", target_noise_clip, 0.0, 10.0, "", "... clipped to +-this");
    v.field("exploration_noise", exploration_noise, 0.0, 10.0, "", "N(0, this) on the actor's action while collecting (0: SB3's default, none)");
    v.section("extractor", extractor, "the feature extractor (actor and critic have one each, with targets)");
  }
};

struct PpoConfig {
  std::vector<int> hidden = {64, 64};  ///< policy and value MLPs (tanh)
  double learning_rate = 3e-4;
  int n_steps = 2048;      ///< rollout length per update
  int batch_size = 64;     ///< minibatch
  int n_epochs = 10;
  double gamma = 0.99;
  double gae_lambda = 0.95;
  double clip_range = 0.2;
  double ent_coef = 0.0;
  double vf_coef = 0.5;
  double max_grad_norm = 0.5;
  bool normalize_advantage = true;  ///< per minibatch, eps 1e-8 (skipped for a minibatch of one)
  double log_std_init = 0.0;        ///< Box actions: state-independent log sigma starts here
  ExtractorConfig extractor;

  template <class V>
  void visit(V& v) {
    v.list("hidden", hidden, 1, 4096, "", "policy and value MLP widths (tanh)");
    v.field("learning_rate", learning_rate, 1e-7, 1.0, "", "Adam (eps 1e-5)");
    v.field("n_steps", n_steps, 1, 10000000, "", "rollout length per update");
    v.field("batch_size", batch_size, 1, 1000000, "", "minibatch");
    v.field("n_epochs", n_epochs, 1, 1000, "", "passes over each rollout");
    v.field("gamma", gamma, 0.0, 1.0, "", "discount");
    v.field("gae_lambda", gae_lambda, 0.0, 1.0, "", "GAE lambda");
    v.field("clip_range", clip_range, 0.0, 10.0, "", "clipped objective: ratio in 1 +- this");
    v.field("ent_coef", ent_coef, 0.0, 10.0, "", "entropy bonus");
    v.field("vf_coef", vf_coef, 0.0, 100.0, "", "value loss weight");
    v.field("max_grad_norm", max_grad_norm, 0.0, 1e6, "", "gradient norm clip");
    v.field("normalize_advantage", normalize_advantage, "per-minibatch advantage normalisation");
    v.field("log_std_init", log_std_init, -20.0, 2.0, "", "Box actions: initial state-independent log sigma");
    v.section("extractor", extractor, "the feature extractor (shared by policy and value)");
  }
};

/// One algorithm: acts and learns from its own experience (off-policy: a replay buffer; PPO: a
/// rollout). The driver (train()) feeds it transitions; it decides when to update.
class Agent {
 public:
  virtual ~Agent() = default;
  /// The action for `obs`: sampled (exploring) or deterministic (PPO's mean or argmax, SAC's
  /// tanh(mu), TD3's actor), in the env's action space (clipped to the Box).
  virtual std::vector<float> act(const std::vector<float>& obs, bool deterministic) = 0;
  /// The step's outcome; `next_obs` is the state the action led to (the terminal observation at an
  /// episode's end). Returns the metrics of any update this triggered (empty when none).
  virtual Metrics observe(const std::vector<float>& obs, const std::vector<float>& action, const StepResult& r) = 0;
  virtual long updates() const = 0;
  virtual std::string name() const = 0;
  /// The agent's networks, random stream and counters, and with `memory` everything needed to go
  /// on training (optimisers, the replay buffer or the rollout in progress), to `file` (a
  /// LibTorch archive; written to file.tmp, then renamed). `meta`: text stored alongside (the
  /// configuration that rebuilds the agent; read_agent_meta).
  virtual void save(const std::string& file, bool memory, const std::string& meta) = 0;
  /// Reads what save() wrote into an agent made with the same spaces and configuration; throws
  /// std::runtime_error naming the file when it is not such an archive.
  virtual void load(const std::string& file) = 0;
};

std::unique_ptr<Agent> make_sac(const Space& obs, const Space& act, const SacConfig& c, std::uint64_t seed);
std::unique_ptr<Agent> make_td3(const Space& obs, const Space& act, const Td3Config& c, std::uint64_t seed);
std::unique_ptr<Agent> make_ppo(const Space& obs, const Space& act, const PpoConfig& c, std::uint64_t seed);

/// The algorithm name and `meta` text of an agent archive; throws std::runtime_error naming the
/// file when it is not one.
std::pair<std::string, std::string> read_agent_meta(const std::string& file);

/// What a training run did: each finished episode's return, length and the environment step at
/// which it ended; the metrics of the last update.
struct LearnLog {
  std::vector<double> episode_returns;
  std::vector<long> episode_lengths;
  std::vector<long> episode_end_steps;
  Metrics last_update;
};

/// Runs `agent` in `env` for `steps` environment steps; episode k is reset with seed + k.
LearnLog train(Env& env, Agent& agent, long steps, std::uint64_t seed);

/// Mean return of `episodes` deterministic episodes (seeds seed, seed + 1, ...).
double evaluate(Env& env, Agent& agent, int episodes, std::uint64_t seed);

}  // namespace interplay::learn::rl
