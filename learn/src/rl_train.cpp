// `interplay train-rl` (rl_train.hpp): the RL baselines' training loop with logs, checkpoints and
// resume, and trained policies for the bench.

#include "threads.hpp"
#include "interplay/learn/rl_train.hpp"

#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <deque>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "checkpoint_dir.hpp"
#include "interplay/learn/run_state.hpp"
#include "interplay/sim/config.hpp"
#include "interplay/sim/files.hpp"
#include "interplay/sim/scenario.hpp"

namespace interplay::learn {

namespace fs = std::filesystem;

namespace {

constexpr const char* kPolicyFormat = "interplay-rl-policy-1";
constexpr int kSuccessWindow = 60;

std::string config_json(RlTrainConfig c) { return sim::to_json_text(sim::describe(c)); }

RlTrainConfig config_from_json(const std::string& json, const std::string& label) {
  RlTrainConfig c;
  sim::from_json_text(sim::describe(c), json, label);
  return c;
}


std::unique_ptr<rl::Agent> make_agent(const RlTrainConfig& c, const rl::Space& obs, const rl::Space& act) {
  const std::uint64_t seed = sim::derive_seed(c.seed, 21);
  switch (c.algo) {
    case RlAlgo::kPpo: return rl::make_ppo(obs, act, c.ppo, seed);
    case RlAlgo::kSac: return rl::make_sac(obs, act, c.sac, seed);
    case RlAlgo::kTd3: return rl::make_td3(obs, act, c.td3, seed);
  }
  throw std::logic_error("unknown algorithm");
}

std::vector<std::shared_ptr<const sim::Scenario>> load_scenarios(const RlTrainConfig& c) {
  std::vector<std::shared_ptr<const sim::Scenario>> out;
  for (const auto& f : c.scenario_files) out.push_back(std::make_shared<const sim::Scenario>(sim::load_scenario(f)));
  if (out.empty()) throw std::runtime_error("train-rl needs at least one scenario file");
  return out;
}

std::string policy_meta(const RlTrainConfig& c) {
  nlohmann::json j;
  j["format"] = kPolicyFormat;
  j["config"] = nlohmann::json::parse(config_json(c));
  return j.dump();
}

struct RlRun {
  RlTrainConfig config;
  fs::path dir;
  std::unique_ptr<DrivingEnv> env;
  std::unique_ptr<rl::Agent> agent;
  int next_episode = 0;
  long sim_steps = 0;
  std::deque<int> recent;

  // A whole folder per checkpoint, swapped in when complete (checkpoint_dir.hpp).
  void checkpoint() {
    const fs::path next = begin_checkpoint(dir);
    agent->save((next / "agent.pt").string(), true, policy_meta(config));
    RlTrainState s;
    s.config = config;
    s.next_episode = next_episode;
    s.sim_steps = sim_steps;
    s.recent.assign(recent.begin(), recent.end());
    for (const char* f : {"planner_log.csv", "rl_log.csv"}) s.bytes[f] = fs::file_size(dir / f);
    sim::write_file_atomic(next / "state.json", rl_train_state_text(s));  // written last: the folder is complete
    commit_checkpoint(dir);
    agent->save((dir / "policy.pt").string(), false, policy_meta(config));
  }
};

void loop(RlRun& run, const std::function<void(const RlEpisodeReport&)>& progress, const std::atomic<bool>* stop) {
  const RlTrainConfig& c = run.config;
  const predictor::IntraOpThreads threads(c.threads);
  std::ofstream elog(run.dir / "planner_log.csv", std::ios::app), mlog(run.dir / "rl_log.csv", std::ios::app);
  for (int k = run.next_episode; run.sim_steps < c.budget_steps; ++k) {
    if (stop && stop->load()) break;
    const auto t0 = std::chrono::steady_clock::now();
    const std::size_t si = static_cast<std::size_t>(k) % run.env->scenario_count();
    run.env->select_scenario(si);
    // The flows of `interplay train` with the same seed, episode by episode.
    std::vector<float> obs = run.env->reset(sim::derive_seed(c.seed, 1000000 + static_cast<std::uint64_t>(k)));
    RlEpisodeReport r;
    for (;;) {
      const std::vector<float> a = run.agent->act(obs, false);
      const rl::StepResult step = run.env->step(a);
      rl::Metrics m = run.agent->observe(obs, a, step);
      if (!m.empty()) r.metrics = std::move(m);
      r.episode_return += step.reward;
      run.sim_steps += run.env->last().steps;
      if (step.terminated || step.truncated) break;
      obs = step.obs;
    }
    const sim::EpisodeLog& log = run.env->episode().log();
    r.episode = k + 1;
    r.scenario = run.env->episode().scenario().name;
    r.outcome = sim::to_string(log.outcome);
    r.timesteps = log.ego_steps;
    r.sim_steps = run.sim_steps;
    r.budget = c.budget_steps;
    r.updates = run.agent->updates();
    const bool success = log.outcome == sim::EpisodeEvent::kReachedGoal;
    run.recent.push_back(success);
    if (run.recent.size() > kSuccessWindow) run.recent.pop_front();
    int ok = 0;
    for (int x : run.recent) ok += x;
    r.success_rate = static_cast<double>(ok) / static_cast<double>(run.recent.size());
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    elog << r.episode << "," << r.timesteps << "," << (log.outcome == sim::EpisodeEvent::kCollision) << "," << success << ","
         << r.success_rate << "," << r.sim_steps << "," << r.episode_return << "," << r.scenario << "," << r.outcome << "," << r.updates
         << "," << r.seconds << "\n";
    for (const auto& [name, value] : r.metrics) mlog << r.episode << "," << r.sim_steps << "," << r.updates << "," << name << "," << value << "\n";
    elog.flush();
    mlog.flush();
    run.next_episode = k + 1;
    if (progress) progress(r);
    if (run.next_episode % c.checkpoint_every == 0) run.checkpoint();
  }
  run.checkpoint();
}

void truncate_to(const fs::path& file, std::uintmax_t bytes) {
  if (!fs::exists(file) || fs::file_size(file) < bytes)
    throw std::runtime_error(file.string() + ": shorter than the checkpoint says (" + std::to_string(bytes) + " bytes)");
  fs::resize_file(file, bytes);
}

void write_config_yaml(RlTrainConfig c, const fs::path& file) {
  sim::write_file_atomic(file, "# merged configuration of this RL training run (interplay config train-rl lists every key)\n" +
                                   sim::dump_yaml(sim::describe(c), true));
}

class LoadedPolicy final : public DrivingPolicy {
 public:
  LoadedPolicy(RlTrainConfig c, std::unique_ptr<rl::Agent> agent) : config_(std::move(c)), agent_(std::move(agent)) {}
  std::vector<float> act(const std::vector<float>& obs) override { return agent_->act(obs, true); }
  const DrivingEnvConfig& env() const override { return config_.env; }
  std::string algo() const override { return to_string(config_.algo); }

 private:
  RlTrainConfig config_;
  std::unique_ptr<rl::Agent> agent_;
};

rl::Space obs_space() {
  rl::Space s;
  s.low.assign(static_cast<std::size_t>(DrivingObs::kSize), -1e6f);
  s.high.assign(static_cast<std::size_t>(DrivingObs::kSize), 1e6f);
  return s;
}
rl::Space act_space() {
  rl::Space s;
  s.low = {-1.0f, -1.0f};
  s.high = {1.0f, 1.0f};
  return s;
}

}  // namespace

void run_rl_training(const RlTrainConfig& c, const fs::path& dir, const std::function<void(const RlEpisodeReport&)>& progress,
                     const std::atomic<bool>* stop) {
  if (!complete_checkpoint(dir).empty())
    throw std::runtime_error(dir.string() + ": already holds a training run: resume it (--resume) or choose another folder");
  RlRun run;
  run.config = c;
  run.dir = dir;
  run.env = std::make_unique<DrivingEnv>(load_scenarios(c), c.env);
  run.agent = make_agent(c, run.env->observation_space(), run.env->action_space());
  sim::make_folder(dir);
  write_config_yaml(c, dir / "config.yaml");
  std::ofstream(dir / "planner_log.csv") << "episodes,timesteps,collision,success,success_rate,sim_steps,return,scenario,outcome,updates,seconds\n";
  std::ofstream(dir / "rl_log.csv") << "episodes,sim_steps,updates,metric,value\n";
  loop(run, progress, stop);
}

void resume_rl_training(const fs::path& dir, long budget_override, const std::function<void(const RlEpisodeReport&)>& progress,
                        const std::atomic<bool>* stop) {
  const fs::path ckpt = complete_checkpoint(dir);
  if (ckpt.empty()) throw std::runtime_error((dir / "checkpoint" / "state.json").string() + ": cannot open: no checkpoint to resume from");
  const fs::path state_file = ckpt / "state.json";
  const RlTrainState s = parse_rl_train_state(sim::read_file(state_file), state_file.string());
  RlRun run;
  run.dir = dir;
  run.config = s.config;
  run.next_episode = s.next_episode;
  run.sim_steps = s.sim_steps;
  run.recent.assign(s.recent.begin(), s.recent.end());
  for (const auto& [f, n] : s.bytes) truncate_to(dir / f, n);
  if (budget_override > 0) run.config.budget_steps = static_cast<int>(budget_override);
  run.env = std::make_unique<DrivingEnv>(load_scenarios(run.config), run.config.env);
  run.agent = make_agent(run.config, run.env->observation_space(), run.env->action_space());
  run.agent->load((ckpt / "agent.pt").string());
  write_config_yaml(run.config, dir / "config.yaml");
  loop(run, progress, stop);
}

std::unique_ptr<DrivingPolicy> load_policy(const std::string& file, int threads) {
  const auto [algo, meta] = rl::read_agent_meta(file);
  RlTrainConfig c;
  try {
    const nlohmann::json j = nlohmann::json::parse(meta);
    if (j.at("format") != kPolicyFormat) throw std::runtime_error("unknown policy format");
    c = config_from_json(j.at("config").dump(), file + " (policy configuration)");
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(file + ": the policy's description is corrupt: " + e.what());
  }
  if (algo != to_string(c.algo)) throw std::runtime_error(file + ": the archive holds " + algo + " but describes " + to_string(c.algo));
  torch::set_num_threads(std::max(1, threads));
  auto agent = make_agent(c, obs_space(), act_space());
  agent->load(file);
  return std::make_unique<LoadedPolicy>(std::move(c), std::move(agent));
}

}  // namespace interplay::learn

namespace interplay::learn {

RlPerf benchmark_rl(const RlTrainConfig& config, int decisions, int updates) {
  using Clock = std::chrono::steady_clock;
  const auto ms = [](Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
  const auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
  };
  RlTrainConfig c = config;
  RlPerf p;
  p.algo = to_string(c.algo);
  p.threads = c.threads;
  p.budget_steps = c.budget_steps;
  const predictor::IntraOpThreads threads(c.threads);
  DrivingEnv env(load_scenarios(c), c.env);
  // Transitions with uniform random actions, episodes in rotation.
  struct Tr {
    std::vector<float> obs, act;
    rl::StepResult r;
  };
  std::vector<Tr> trs;
  std::vector<double> env_ms;
  sim::Rng rng(sim::derive_seed(c.seed, 77));
  long sim_steps = 0;
  for (int k = 0; static_cast<int>(trs.size()) < decisions; ++k) {
    env.select_scenario(static_cast<std::size_t>(k) % env.scenario_count());
    std::vector<float> obs = env.reset(sim::derive_seed(c.seed, 1000000 + static_cast<std::uint64_t>(k)));
    for (;;) {
      std::vector<float> a{static_cast<float>(rng.uniform(-1.0, 1.0)), static_cast<float>(rng.uniform(-1.0, 1.0))};
      const auto t0 = Clock::now();
      rl::StepResult r = env.step(a);
      env_ms.push_back(ms(t0, Clock::now()));
      sim_steps += env.last().steps;
      trs.push_back({obs, a, r});
      if (r.terminated || r.truncated || static_cast<int>(trs.size()) >= decisions) break;
      obs = r.obs;
    }
  }
  p.env_step_ms = median(env_ms);
  p.sim_steps_per_decision = static_cast<double>(sim_steps) / static_cast<double>(trs.size());
  // Updates as training triggers them.
  if (c.algo == RlAlgo::kPpo) c.ppo.n_steps = std::min(c.ppo.n_steps, static_cast<int>(trs.size()));
  if (c.algo == RlAlgo::kSac) c.sac.learning_starts = 0;
  if (c.algo == RlAlgo::kTd3) c.td3.learning_starts = 0;
  auto agent = make_agent(c, env.observation_space(), env.action_space());
  p.d_model = c.algo == RlAlgo::kPpo ? c.ppo.extractor.d_model : c.algo == RlAlgo::kSac ? c.sac.extractor.d_model : c.td3.extractor.d_model;
  std::vector<double> act_ms, upd_ms;
  int done = 0;
  long total_updates = 0;
  for (std::size_t i = 0; done < updates; i = (i + 1) % trs.size()) {
    const Tr& t = trs[i];
    const auto t0 = Clock::now();
    (void)agent->act(t.obs, true);
    act_ms.push_back(ms(t0, Clock::now()));
    (void)agent->act(t.obs, false);  // PPO stores its sample for the rollout
    const auto t1 = Clock::now();
    const long before = agent->updates();
    (void)agent->observe(t.obs, t.act, t.r);
    if (agent->updates() > before) {
      upd_ms.push_back(ms(t1, Clock::now()));
      total_updates += agent->updates() - before;
      ++done;
    }
    if (i + 1 == trs.size() && done == 0 && c.algo != RlAlgo::kPpo) break;
  }
  p.act_ms = median(act_ms);
  p.update_ms = median(upd_ms);
  const double decisions_per_update = c.algo == RlAlgo::kPpo ? c.ppo.n_steps
                                      : c.algo == RlAlgo::kSac ? static_cast<double>(c.sac.train_freq) / c.sac.gradient_steps
                                                               : static_cast<double>(c.td3.train_freq) / c.td3.gradient_steps;
  p.updates_per_decision = 1.0 / decisions_per_update;
  const double budget_decisions = static_cast<double>(c.budget_steps) / std::max(p.sim_steps_per_decision, 1.0);
  p.estimated_training_min = budget_decisions * (p.env_step_ms + p.act_ms + p.updates_per_decision * p.update_ms) / 60000.0;
  (void)total_updates;
  return p;
}

}  // namespace interplay::learn
