#include "interplay/learn/online.hpp"

#include <chrono>
#include <deque>
#include <map>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <thread>

#include "checkpoint_dir.hpp"
#include "interplay/learn/run_state.hpp"
#include "interplay/planner/closed_loop.hpp"
#include "interplay/sim/counterfactual.hpp"
#include "interplay/sim/observation.hpp"
#include "interplay/sim/files.hpp"
#include "interplay/sim/config_error.hpp"
#include "interplay/sim/scenario.hpp"
#include "interplay/sim/config.hpp"

namespace interplay::learn {

namespace fs = std::filesystem;

namespace {

void write_config_yaml(TrainConfig c, const fs::path& file) {
  sim::write_file_atomic(file, "# merged training configuration of this run (interplay config --dump train lists every key)\n" +
                                   sim::dump_yaml(sim::describe(c), true));
}

// Everything a run carries from episode to episode.
struct Run {
  TrainConfig config;
  fs::path dir;
  std::vector<std::shared_ptr<const sim::Scenario>> scenarios;
  std::unique_ptr<predictor::NeuralPredictor> model;
  std::unique_ptr<Trainer> trainer;
  ReplayBuffer buffer;
  sim::Rng sample_rng{0};
  std::deque<int> recent;
  int next_episode = 0;

  // A whole folder per checkpoint, swapped in when complete (checkpoint_dir.hpp): a kill at any
  // moment leaves one complete checkpoint whose files agree with each other.
  void checkpoint() {
    const fs::path next = begin_checkpoint(dir);
    model->save(next / "model.ipred");
    trainer->save_state(next / "trainer.pt");
    TrainState s;
    s.config = config;
    s.next_episode = next_episode;
    std::copy(sample_rng.state(), sample_rng.state() + 4, s.sample_rng.begin());
    s.recent.assign(recent.begin(), recent.end());
    s.buffer_records = buffer.episodes();
    for (const char* f : {"predictor_log.csv", "planner_log.csv", "buffer.bin"}) s.bytes[f] = fs::file_size(dir / f);
    sim::write_file_atomic(next / "state.json", train_state_text(s));  // written last: the folder is complete
    commit_checkpoint(dir);
    model->save(dir / "model.ipred");
  }
};

void loop(Run& run, const std::function<void(const EpisodeReport&)>& progress, const std::atomic<bool>* stop) {
  const TrainConfig& c = run.config;
  std::ofstream plog(run.dir / "predictor_log.csv", std::ios::app), elog(run.dir / "planner_log.csv", std::ios::app);
  std::ofstream blog(run.dir / "buffer.bin", std::ios::app | std::ios::binary);
  for (int k = run.next_episode; k < c.episodes; ++k) {
    if (stop && stop->load()) break;
    const auto t0 = std::chrono::steady_clock::now();
    const std::size_t si = static_cast<std::size_t>(k) % run.scenarios.size();
    const auto& sc = run.scenarios[si];
    // The episode: the planner with the current predictor (evaluation mode), exploring with
    // probability epsilon; each episode has its own traffic and exploration streams.
    planner::ClosedLoopParams cl;
    cl.planner = c.planner;
    cl.replan_every = c.replan_every;
    cl.planner.exploration_epsilon = epsilon_at(c, k);
    const std::uint64_t seed = sim::derive_seed(c.seed, 1000000 + static_cast<std::uint64_t>(k));
    sim::Episode ep(sc, c.episode);
    ep.reset(seed);
    sim::Rng rng(sim::derive_seed(seed, 0x504C414E));
    // Counterfactual branches: their own stream, so the episode itself is what it would be without.
    sim::Rng branch_rng(sim::derive_seed(seed, 0x43464143));
    std::vector<sim::EpisodeLog> branches;
    const auto on_plan = [&](const planner::PlanResult& r, const sim::Observation&) {
      if (c.counterfactual_branches <= 0 || r.chosen < 0) return;
      std::vector<int> others;
      for (int j = 0; j < static_cast<int>(r.candidates.size()); ++j)
        if (j != r.chosen) others.push_back(j);
      for (int b = 0; b < c.counterfactual_branches && !others.empty(); ++b) {
        const auto pick = static_cast<std::size_t>(branch_rng.below(others.size()));
        const int j = others[pick];
        others.erase(others.begin() + static_cast<std::ptrdiff_t>(pick));
        branches.push_back(sim::branch_log(ep, r.candidates[static_cast<std::size_t>(j)].trajectory, c.counterfactual_steps,
                                           sim::Observation::kHistory));
      }
    };
    planner::drive_episode(ep, *run.model, cl, rng, on_plan);
    const sim::EpisodeLog& log = ep.log();
    EpisodeReport r;
    r.episode = k + 1;
    r.episodes = c.episodes;
    r.scenario = sc->name;
    r.outcome = sim::to_string(log.outcome);
    r.timesteps = log.ego_steps;
    r.epsilon = cl.planner.exploration_epsilon;
    const bool success = log.outcome == sim::EpisodeEvent::kReachedGoal;
    run.recent.push_back(success);
    if (run.recent.size() > 60) run.recent.pop_front();
    int ok = 0;
    for (int x : run.recent) ok += x;
    r.success_rate = static_cast<double>(ok) / static_cast<double>(run.recent.size());
    write_episode_record(blog, log, static_cast<int>(si));
    blog.flush();
    run.buffer.add(sc, log, static_cast<int>(si));
    for (sim::EpisodeLog& b : branches) {
      write_episode_record(blog, b, static_cast<int>(si));
      run.buffer.add(sc, std::move(b), static_cast<int>(si));
    }
    blog.flush();
    r.branches = static_cast<long>(branches.size());
    elog << r.episode << "," << r.timesteps << "," << (log.outcome == sim::EpisodeEvent::kCollision) << "," << success << ","
         << r.success_rate << "\n";
    // Training: once enough episodes are stored, steps on batches drawn across episodes.
    if (k + 1 >= c.min_buffer_episodes && run.buffer.samples() > 0) {  // real episodes: branches do not count
      for (int s = 0; s < c.steps_per_episode; ++s) {
        const StepStats st = run.trainer->step(run.buffer.sample(c.batch, run.sample_rng));
        r.loss += st.loss / c.steps_per_episode;
        r.ade += st.ade / c.steps_per_episode;
        r.fde += st.fde / c.steps_per_episode;
        r.learning_rate = st.learning_rate;
      }
      r.gradient_steps = run.trainer->steps();
      plog << r.gradient_steps << "," << r.loss << "," << r.learning_rate << "," << r.ade << "," << r.fde << "\n";
    }
    plog.flush();
    elog.flush();
    run.next_episode = k + 1;
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (progress) progress(r);
    if (c.checkpoint_every > 0 && run.next_episode % c.checkpoint_every == 0) run.checkpoint();
  }
  run.checkpoint();
}

std::vector<std::shared_ptr<const sim::Scenario>> load_scenarios(const TrainConfig& c) {
  std::vector<std::shared_ptr<const sim::Scenario>> out;
  for (const auto& f : c.scenario_files) out.push_back(std::make_shared<const sim::Scenario>(sim::load_scenario(f)));
  if (out.empty()) throw std::runtime_error("training needs at least one scenario file");
  return out;
}

// Cuts a file back to `bytes` (logs and buffer written after the checkpoint are dropped).
void truncate_to(const fs::path& file, std::uintmax_t bytes) {
  if (!fs::exists(file) || fs::file_size(file) < bytes)
    throw std::runtime_error(file.string() + ": shorter than the checkpoint says (" + std::to_string(bytes) + " bytes)");
  fs::resize_file(file, bytes);
}

}  // namespace

namespace {
// The thread count a run records: 0 means every core of this machine.
TrainConfig resolved(TrainConfig c) {
  if (c.threads <= 0) c.threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return c;
}
}  // namespace

void run_training(const TrainConfig& config, const fs::path& dir, const std::function<void(const EpisodeReport&)>& progress,
                  const std::atomic<bool>* stop) {
  const TrainConfig c = resolved(config);
  if (!complete_checkpoint(dir).empty())
    throw std::runtime_error(dir.string() + ": already holds a training run: resume it (--resume) or choose another folder");
  sim::make_folder(dir);
  Run run;
  run.config = c;
  run.dir = dir;
  run.scenarios = load_scenarios(c);
  write_config_yaml(c, dir / "config.yaml");
  run.model = predictor::NeuralPredictor::create(c.use_interaction, sim::derive_seed(c.seed, 11));
  run.trainer = std::make_unique<Trainer>(*run.model, c.optim, c.threads);
  run.sample_rng = sim::Rng(sim::derive_seed(c.seed, 12));
  std::ofstream(dir / "predictor_log.csv") << "steps,loss,lr,ADE,FDE\n";
  std::ofstream(dir / "planner_log.csv") << "episodes,timesteps,collision,success,success_rate\n";
  std::ofstream(dir / "buffer.bin", std::ios::binary | std::ios::trunc);
  loop(run, progress, stop);
}

void resume_training(const fs::path& dir, int episodes_override, int threads_override,
                     const std::function<void(const EpisodeReport&)>& progress, const std::atomic<bool>* stop) {
  const fs::path ckpt = complete_checkpoint(dir);
  if (ckpt.empty()) throw std::runtime_error((dir / "checkpoint" / "state.json").string() + ": cannot open: no checkpoint to resume from");
  const fs::path state_file = ckpt / "state.json";
  const TrainState s = parse_train_state(sim::read_file(state_file), state_file.string());
  Run run;
  run.config = s.config;
  run.next_episode = s.next_episode;
  const std::uint64_t rng[4] = {s.sample_rng[0], s.sample_rng[1], s.sample_rng[2], s.sample_rng[3]};
  run.sample_rng.set_state(rng);
  run.recent.assign(s.recent.begin(), s.recent.end());
  run.dir = dir;
  run.scenarios = load_scenarios(run.config);
  for (const auto& [f, n] : s.bytes) truncate_to(dir / f, n);
  read_episode_records(dir / "buffer.bin", s.buffer_records, run.scenarios, run.buffer);
  if (episodes_override > 0) run.config.episodes = episodes_override;
  run.model = predictor::NeuralPredictor::load(ckpt / "model.ipred");
  if (threads_override > 0) run.config.threads = threads_override;
  run.trainer = std::make_unique<Trainer>(*run.model, run.config.optim, run.config.threads);
  run.trainer->load_state(ckpt / "trainer.pt");
  write_config_yaml(run.config, dir / "config.yaml");
  loop(run, progress, stop);
}

}  // namespace interplay::learn
