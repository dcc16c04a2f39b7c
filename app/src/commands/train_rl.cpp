// `interplay train-rl`: the paper's RL baselines (PPO, SAC, TD3) in the driving environment,
// resumable; Ctrl-C saves a checkpoint.

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "commands.hpp"
#include "core/folder_lock.hpp"
#include "interplay/learn/rl_train.hpp"
#include "core/neural_plugin.hpp"
#include "core/paths.hpp"
#include "core/stop.hpp"
#include "core/version.hpp"

namespace interplay::app {

void add_train_rl(CLI::App& cli, Commands& c) {
  struct Opts {
    std::string out_dir = "runs/train-rl", resume, budget_from;
    ConfigOptions config;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = cli.add_subcommand("train-rl", "train an RL baseline of the paper's Table 1 (PPO, SAC, TD3) on the three scenarios");
  cmd->add_option("-o,--out", o->out_dir, "run folder (policy.pt, logs, merged config, checkpoint/)");
  cmd->add_option("--resume", o->resume, "continue the run in this folder from its last checkpoint (only --budget applies)");
  cmd->add_option("--budget-from", o->budget_from, "the budget: the simulator steps of this planner_log.csv of `interplay train`");
  o->config.add_to(cmd);
  auto& a = o->config;
  a.alias(cmd, "--algo", "algo", "ppo, sac or td3");
  a.alias(cmd, "--seed", "seed", "run seed");
  a.alias(cmd, "--budget", "budget_steps", "simulator steps of training (default: those of the shipped model's training)");
  a.alias(cmd, "--checkpoint-every", "checkpoint_every", "episodes between checkpoints");
  a.alias(cmd, "--threads", "threads", "torch intra-op threads");
  c.add(cmd, [o, cmd, &out = c.out, &log = c.log] {
    learn::RlTrainConfig cfg;
    cfg.scenario_files = paper_scenarios();
    o->config.apply(sim::describe(cfg));
    if (!o->budget_from.empty()) {
      if (cmd->count("--budget")) throw std::runtime_error("--budget-from: not with --budget");
      const long b = learn::budget_from_planner_log(o->budget_from);
      if (b > 2000000000L) throw std::runtime_error(o->budget_from + ": a budget of " + std::to_string(b) + " steps is too large");
      cfg.budget_steps = static_cast<int>(b);
    }
    long budget_override = 0;
    if (!o->resume.empty()) {
      for (const char* f : {"--config", "--set", "--algo", "--seed", "--checkpoint-every", "--threads", "--out"})
        if (cmd->count(f)) throw std::runtime_error(std::string(f) + ": not with --resume (the run keeps its saved configuration)");
      if (cmd->count("--budget") || !o->budget_from.empty()) budget_override = cfg.budget_steps;
    }
    // Ctrl-C or SIGTERM: the loop polls the flag between episodes, saves and returns.
    const std::atomic<bool>* stop = stop_on_signals();
    const auto start = std::chrono::steady_clock::now();
    nlohmann::json reports = nlohmann::json::array();
    const auto report = [&](const learn::RlEpisodeReport& r) {
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (out.json)
        reports.push_back({{"episode", r.episode}, {"scenario", r.scenario}, {"outcome", r.outcome}, {"timesteps", r.timesteps},
                           {"sim_steps", r.sim_steps}, {"return", r.episode_return}, {"success_rate", r.success_rate},
                           {"updates", r.updates}, {"seconds", r.seconds}});
      const double frac = r.budget > 0 ? static_cast<double>(r.sim_steps) / static_cast<double>(r.budget) : 0.0;
      const double eta = frac > 0.0 ? elapsed * (1.0 - frac) / frac : 0.0;
      char line[512];
      std::snprintf(line, sizeof line, "[train-rl] episode %d %-12s %-12s return %8.1f success(60) %.2f steps %ld/%ld updates %ld  %.1f s/ep, ETA %d min",
                    r.episode, r.scenario.c_str(), r.outcome.c_str(), r.episode_return, r.success_rate, r.sim_steps, r.budget, r.updates,
                    r.seconds, static_cast<int>(eta / 60.0 + 0.5));
      // Every episode in the folder's log; on stderr in place on a terminal, else every 10th.
      if (!out.json && log.live()) {
        log.live_line(line);
        log.to_file(line);
      } else if (!out.json && (r.episode % 10 == 0 || r.sim_steps >= r.budget)) {
        log.info(line);
      } else {
        log.debug(line);
      }
    };
    const std::string dir = o->resume.empty() ? o->out_dir : o->resume;
    // One training per folder (a resume of a missing folder fails below, naming it).
    std::optional<FolderLock> lock;
    if (o->resume.empty() || std::filesystem::is_directory(dir)) lock.emplace(dir, "a training");
    if (lock) log.open_folder(dir, "its configuration's threads", o->resume.empty() ? "" : "resumed from " + dir + "'s last checkpoint");
    if (o->resume.empty()) neural().run_rl_training(cfg, o->out_dir, report, stop);
    else neural().resume_rl_training(o->resume, budget_override, report, stop);
    log.end_live_line();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    out.emit({{"run_dir", dir}, {"episodes", reports}, {"wall_s", wall}, {"interrupted", stop_requested()}, {"commit", build_commit()}}, [&] {
      std::printf("%s after %.1f s (code: %s): %s/policy.pt, planner_log.csv, rl_log.csv, config.yaml, checkpoint/\n",
                  stop_requested() ? "interrupted, checkpoint saved" : "trained", wall, code_text().c_str(), dir.c_str());
    });
    return stop_exit_status();
  });
}

}  // namespace interplay::app
