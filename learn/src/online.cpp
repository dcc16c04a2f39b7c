#include "interplay/learn/online.hpp"

#include <chrono>
#include <deque>
#include <fstream>

#include "interplay/planner/closed_loop.hpp"
#include "interplay/sim/scenario.hpp"

namespace interplay::learn {

double epsilon_at(const TrainConfig& c, int episode) {
  if (!c.exploration) return 0.0;
  if (c.epsilon_decay_episodes <= 0 || episode >= c.epsilon_decay_episodes) return c.epsilon_end;
  return c.epsilon_start + (c.epsilon_end - c.epsilon_start) * static_cast<double>(episode) / c.epsilon_decay_episodes;
}

namespace {

void write_config(const TrainConfig& c, const std::filesystem::path& file) {
  std::ofstream o(file);
  o << "# merged training configuration of this run\n";
  o << "scenarios:\n";
  for (const auto& s : c.scenario_files) o << "  - " << s << "\n";
  o << "episodes: " << c.episodes << "\nmin_buffer_episodes: " << c.min_buffer_episodes
    << "\nsteps_per_episode: " << c.steps_per_episode << "\nbatch: " << c.batch << "\nepsilon_start: " << c.epsilon_start
    << "\nepsilon_end: " << c.epsilon_end << "\nepsilon_decay_episodes: " << c.epsilon_decay_episodes
    << "\nexploration: " << (c.exploration ? "true" : "false") << "\nuse_interaction: " << (c.use_interaction ? "true" : "false")
    << "\nreplan_every: " << c.replan_every << "\nseed: " << c.seed << "\ncheckpoint_every: " << c.checkpoint_every
    << "\noptim:\n  learning_rate: " << c.optim.learning_rate << "\n  decay: " << c.optim.decay
    << "\n  decay_every_steps: " << c.optim.decay_every_steps << "\n  grad_clip_norm: " << c.optim.grad_clip_norm << "\n";
}

}  // namespace

void run_training(const TrainConfig& c, const std::filesystem::path& dir,
                  const std::function<void(const EpisodeReport&)>& progress, const std::atomic<bool>* stop) {
  std::filesystem::create_directories(dir);
  write_config(c, dir / "config.yaml");
  std::vector<std::shared_ptr<const sim::Scenario>> scenarios;
  for (const auto& f : c.scenario_files) scenarios.push_back(std::make_shared<const sim::Scenario>(sim::load_scenario(f)));
  auto model = predictor::NeuralPredictor::create(c.use_interaction, sim::derive_seed(c.seed, 11));
  Trainer trainer(*model, c.optim);
  ReplayBuffer buffer;
  sim::Rng sample_rng(sim::derive_seed(c.seed, 12));
  std::ofstream plog(dir / "predictor_log.csv"), elog(dir / "planner_log.csv");
  plog << "steps,loss,lr,ADE,FDE\n";
  elog << "episodes,timesteps,collision,success,success_rate\n";
  std::deque<int> recent;
  const auto save = [&] { model->save(dir / "model.ipred"); };
  for (int k = 0; k < c.episodes; ++k) {
    if (stop && stop->load()) break;
    const auto t0 = std::chrono::steady_clock::now();
    const auto& sc = scenarios[static_cast<std::size_t>(k) % scenarios.size()];
    // The episode: the planner with the current predictor (evaluation mode), exploring with
    // probability epsilon; each episode has its own traffic and exploration streams.
    planner::ClosedLoopParams cl;
    cl.replan_every = c.replan_every;
    cl.planner.exploration_epsilon = epsilon_at(c, k);
    const std::uint64_t seed = sim::derive_seed(c.seed, 1000000 + static_cast<std::uint64_t>(k));
    sim::Episode ep(sc);
    ep.reset(seed);
    sim::Rng rng(sim::derive_seed(seed, 0x504C414E));
    planner::drive_episode(ep, *model, cl, rng);
    const sim::EpisodeLog& log = ep.log();
    EpisodeReport r;
    r.episode = k + 1;
    r.scenario = sc->name;
    r.outcome = sim::to_string(log.outcome);
    r.timesteps = log.ego_steps;
    r.epsilon = cl.planner.exploration_epsilon;
    const bool success = log.outcome == sim::EpisodeEvent::kReachedGoal;
    recent.push_back(success);
    if (recent.size() > 60) recent.pop_front();
    int ok = 0;
    for (int x : recent) ok += x;
    r.success_rate = static_cast<double>(ok) / recent.size();
    buffer.add(sc, log);
    elog << r.episode << "," << r.timesteps << "," << (log.outcome == sim::EpisodeEvent::kCollision) << "," << success << ","
         << r.success_rate << "\n";
    // Training: once enough episodes are stored, steps on batches drawn across episodes.
    if (static_cast<int>(buffer.episodes()) >= c.min_buffer_episodes && buffer.samples() > 0) {
      for (int s = 0; s < c.steps_per_episode; ++s) {
        const StepStats st = trainer.step(buffer.sample(c.batch, sample_rng));
        r.loss += st.loss / c.steps_per_episode;
        r.ade += st.ade / c.steps_per_episode;
        r.fde += st.fde / c.steps_per_episode;
        r.learning_rate = st.learning_rate;
      }
      r.gradient_steps = trainer.steps();
      plog << r.gradient_steps << "," << r.loss << "," << r.learning_rate << "," << r.ade << "," << r.fde << "\n";
    }
    plog.flush();
    elog.flush();
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (progress) progress(r);
    if (c.checkpoint_every > 0 && (k + 1) % c.checkpoint_every == 0) save();
  }
  save();
}

}  // namespace interplay::learn
