// `interplay train`: online learning (paper Algorithm 1), resumable; Ctrl-C saves a checkpoint.

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "commands.hpp"
#include "core/folder_lock.hpp"
#include "interplay/learn/online.hpp"
#include "core/neural_plugin.hpp"
#include "core/stop.hpp"
#include "core/version.hpp"

namespace interplay::app {

void add_train(CLI::App& cli, Commands& c) {
  struct Opts {
    std::vector<std::string> scenarios;
    std::string out_dir = "runs/train", resume;
    ConfigOptions config;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = cli.add_subcommand("train", "online learning of the interaction-aware predictor (paper Algorithm 1)");
  shipped_data(cmd->add_option("scenarios", o->scenarios, "scenario files (default: the three paper scenarios)"));
  cmd->add_option("-o,--out", o->out_dir, "run folder (model, logs, merged config)");
  cmd->add_option("--resume", o->resume, "continue the run in this folder from its last checkpoint (only --episodes and --threads apply)");
  o->config.add_to(cmd);
  auto& a = o->config;
  a.alias(cmd, "--episodes", "episodes", "episodes");
  a.alias(cmd, "--steps-per-episode", "steps_per_episode", "gradient steps after each episode");
  a.alias(cmd, "--min-buffer", "min_buffer_episodes", "episodes stored before training starts");
  a.alias(cmd, "--batch", "batch", "batch size");
  a.alias(cmd, "--seed", "seed", "run seed");
  a.alias(cmd, "--checkpoint-every", "checkpoint_every", "episodes between checkpoints");
  a.alias(cmd, "--threads", "threads", "torch threads for the gradient steps (default: every core; planning uses 1)");
  a.alias_flag(cmd, "--no-interaction", "use_interaction", "false", "ablation: the decoder does not see the plan");
  a.alias_flag(cmd, "--no-exploration", "exploration", "false", "ablation: epsilon = 0");
  a.alias(cmd, "--counterfactual", "counterfactual_branches",
          "per planning cycle, candidates the ego did not execute rolled out in forks of the world as training samples (docs/counterfactual.md)");
  c.add(cmd, [o, cmd, &out = c.out, &log = c.log] {
    learn::TrainConfig cfg;
    cfg.scenario_files = paper_scenarios();
    const sim::Schema schema = sim::describe(cfg);
    if (!o->scenarios.empty()) sim::apply_assignment(schema, "scenarios=" + yaml_flow_list(o->scenarios), "scenario arguments");
    o->config.apply(schema);
    int episodes_override = 0, threads_override = 0;
    if (!o->resume.empty()) {
      // A resumed run keeps its own configuration: only the length and the thread count may change.
      for (const char* f : {"--config", "--set", "--steps-per-episode", "--min-buffer", "--batch", "--seed", "--checkpoint-every",
                            "--no-interaction", "--no-exploration", "--counterfactual", "scenarios"})
        if (cmd->count(f)) throw std::runtime_error(std::string(f) + ": not with --resume (the run keeps its saved configuration)");
      if (cmd->count("--episodes")) episodes_override = cfg.episodes;
      if (cmd->count("--threads")) threads_override = cfg.threads;
    }
    // Ctrl-C or SIGTERM: the loop polls the flag between episodes, saves and returns.
    const std::atomic<bool>* stop = stop_on_signals();
    const auto start = std::chrono::steady_clock::now();
    nlohmann::json reports = nlohmann::json::array();
    int total = o->resume.empty() ? cfg.episodes : episodes_override;  // a resumed run's: from its first report
    int first_trained = 0;
    double elapsed_at_first = 0.0;
    const auto report = [&](const learn::EpisodeReport& r) {
      // ETA from the mean pace since training started (episodes before it are much faster).
      if (r.episodes > 0) total = r.episodes;
      if (r.gradient_steps > 0 && first_trained == 0) first_trained = r.episode;
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (r.episode == first_trained) elapsed_at_first = elapsed - r.seconds;
      const int trained = first_trained ? r.episode - first_trained + 1 : 0;
      const double pace = trained ? (elapsed - elapsed_at_first) / trained : r.seconds;
      const double eta = total > 0 ? pace * (total - r.episode) : 0.0;
      if (out.json)
        reports.push_back({{"episode", r.episode}, {"scenario", r.scenario}, {"outcome", r.outcome}, {"epsilon", r.epsilon},
                           {"success_rate", r.success_rate}, {"gradient_steps", r.gradient_steps}, {"loss", r.loss},
                           {"ade", r.ade}, {"fde", r.fde}, {"branches", r.branches}, {"seconds", r.seconds}});
      const std::string of = total > 0 ? "/" + std::to_string(total) : "";
      const std::string eta_text = total > 0 ? ", ETA " + std::to_string(static_cast<int>(eta / 60.0 + 0.5)) + " min" : "";
      char line[512];
      std::snprintf(line, sizeof line, "[train] episode %d%s %-12s %-12s eps %.2f success(60) %.2f steps %ld loss %.4f ADE %.2f FDE %.2f  %.1f s/ep%s",
                    r.episode, of.c_str(), r.scenario.c_str(), r.outcome.c_str(), r.epsilon, r.success_rate, r.gradient_steps, r.loss, r.ade,
                    r.fde, r.seconds, eta_text.c_str());
      // Every episode in the folder's log; on stderr in place on a terminal, else every 10th.
      if (!out.json && log.live()) {
        log.live_line(line);
        log.to_file(line);
      } else if (!out.json && (r.episode % 10 == 0 || r.episode == total)) {
        log.info(line);
      } else {
        log.debug(line);
      }
    };
    const std::string dir = o->resume.empty() ? o->out_dir : o->resume;
    // One training per folder (a resume of a missing folder fails below, naming it).
    std::optional<FolderLock> lock;
    if (o->resume.empty() || std::filesystem::is_directory(dir)) lock.emplace(dir, "a training");
    if (lock) log.open_folder(dir, o->resume.empty() ? std::to_string(cfg.threads) + " torch threads for the gradient steps (0: every core), planning on 1" : "its saved threads" + std::string(threads_override > 0 ? " (--threads " + std::to_string(threads_override) + ")" : ""), o->resume.empty() ? "" : "resumed from " + dir + "'s last checkpoint");
    if (o->resume.empty()) neural().run_training(cfg, o->out_dir, report, stop);
    else neural().resume_training(o->resume, episodes_override, threads_override, report, stop);
    log.end_live_line();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    out.emit({{"run_dir", dir}, {"episodes", reports}, {"wall_s", wall}, {"interrupted", stop_requested()}, {"commit", build_commit()}}, [&] {
      std::printf("%s after %.1f s (code: %s): %s/model.ipred, predictor_log.csv, planner_log.csv, config.yaml, checkpoint/\n",
                  stop_requested() ? "interrupted, checkpoint saved" : "trained", wall, code_text().c_str(), dir.c_str());
    });
    return stop_exit_status();
  });
}

}  // namespace interplay::app
