// interplay evaluate: prediction quality where it matters, and every failure attributed
// (docs/counterfactual.md).
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "eval/bench.hpp"
#include "eval/evaluate.hpp"
#include "core/paths.hpp"
#include "commands.hpp"
#include "interplay/sim/files.hpp"

namespace interplay::app {

namespace {

// A predictor or driver argument: cvtr, oracle, ours (the shipped model), no_interaction (the
// shipped ablation) or a model file.
std::string method_of(const std::string& a) {
  if (a == "cvtr" || a == "oracle") return a;
  if (a == "ours" || a == "neural") return "neural:" + data_file("models/interplay.ipred").string();
  if (a == "no_interaction") return "neural:" + data_file("models/ablations/no_interaction.ipred").string();
  return "neural:" + a;
}

}  // namespace

void add_evaluate(CLI::App& cli, Commands& c) {
  struct Opts {
    EvaluateConfig cfg;
    std::vector<std::string> drivers{"ours"}, predictors{"cvtr", "ours", "no_interaction"};
    std::string seeds = "0-49", out_dir;
    ConfigOptions config;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = cli.add_subcommand("evaluate",
                                 "each predictor against every candidate's true future (forks of the world); why failed episodes failed");
  shipped_data(cmd->add_option("scenarios", o->cfg.scenario_files, "scenario files (default: the three paper scenarios)"));
  cmd->add_option("--drive", o->drivers,
                  "who drives the test episodes: cvtr, oracle, ours (the shipped model), no_interaction or a model file (repeatable; default ours)");
  cmd->add_option("--predictor", o->predictors,
                  "predictors evaluated at each cycle: cvtr, ours, no_interaction or a model file (repeatable; default cvtr, ours, no_interaction; the oracle's row is always there)");
  cmd->add_option("--seeds", o->seeds, "traffic-flow seeds, e.g. 0-49");
  cmd->add_option("--every", o->cfg.every, "evaluate the predictors at every n-th planning cycle (the attribution sees every cycle)")
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--interacting", o->cfg.interacting_m, "m: an agent whose true future differs this much between two candidates interacts with the ego")
      ->check(CLI::Range(0.01, 100.0));
  cmd->add_option("--window", o->cfg.window_s, "s: the attribution looks at the planning cycles this long before a failure")->check(CLI::Range(0.1, 60.0));
  cmd->add_option("--workers", o->cfg.workers, "worker threads (default: all cores)")->check(CLI::Range(1, 256));
  cmd->add_option("-o,--out", o->out_dir, "folder for evaluate.md, evaluate.json and reaction.svg/.png");
  o->config.add_to(cmd);
  o->config.take_traffic_sets();
  o->config.alias(cmd, "--replan-every", "replan_every", "steps between plans");
  c.add(cmd, [o, &out = c.out, &log = c.log] {
    EvaluateConfig cfg = o->cfg;
    o->config.apply(sim::describe(cfg.settings));
    cfg.traffic_sets = o->config.traffic_sets();
    if (cfg.scenario_files.empty()) cfg.scenario_files = paper_scenarios();
    cfg.seeds = parse_seed_list(o->seeds);
    cfg.drivers.clear();
    cfg.predictors.clear();
    for (const auto& d : o->drivers) cfg.drivers.push_back(method_of(d));
    for (const auto& p : o->predictors) cfg.predictors.push_back(method_of(p));
    if (cfg.workers <= 0) cfg.workers = default_workers();
    if (!o->out_dir.empty()) {
      sim::make_folder(o->out_dir);
      log.open_folder(o->out_dir, std::to_string(cfg.workers) + " workers");
    }
    const auto t0 = std::chrono::steady_clock::now();
    const EvaluateResult r = run_evaluate(cfg, [&](const std::string& what) {
      log.info("[evaluate] " + what + " (" + std::to_string(static_cast<int>(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count())) +
               " s so far)");
    });
    const std::string md = evaluate_markdown(r);
    if (!o->out_dir.empty()) {
      const std::filesystem::path d(o->out_dir);
      sim::write_file_atomic(d / "evaluate.md", md);
      sim::write_file_atomic(d / "evaluate.json", to_json(r).dump(2) + "\n");
      write_reaction_figure(r, d / "reaction.svg");
      write_reaction_figure(r, d / "reaction.png");
    }
    out.emit(to_json(r), [&] {
      std::printf("%s", md.c_str());
      if (!o->out_dir.empty()) std::printf("wrote %s/evaluate.md, evaluate.json, reaction.svg, reaction.png\n", o->out_dir.c_str());
    });
    return 0;
  });
}

}  // namespace interplay::app
