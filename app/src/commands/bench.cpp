// `interplay bench` and `interplay bench-merge`: the paper's protocol headless, in shards if wished.

#include <algorithm>
#include <cstdio>
#include <optional>
#include <filesystem>
#include <fstream>
#include <map>

#include "eval/bench.hpp"
#include "interplay/sim/files.hpp"
#include "interplay/predictor/json_read.hpp"
#include "commands.hpp"
#include "core/neural_plugin.hpp"
#include "core/paths.hpp"

namespace interplay::app {

namespace {

int write_bench(const BenchResult& result, const std::string& out_dir, const Output& out) {
  if (!out_dir.empty()) {
    sim::make_folder(out_dir);
    const std::filesystem::path d(out_dir);
    // Traffic values set on the command line change what every scenario file says: they are part
    // of the result's description.
    std::string traffic_md, traffic_yaml;
    for (const std::string& a : result.config.traffic_sets) {
      traffic_md += (traffic_md.empty() ? "" : ", ") + ("`" + a + "`");
      traffic_yaml += "#   --set " + a + "\n";
    }
    write_file((d / "bench.md").string(),
               table_markdown(result) + (traffic_md.empty() ? "" : "\nTraffic set on the command line, in every scenario: " + traffic_md + "\n") +
                   (result.config.world == "interplay" ? "" : "\nWorld: " + result.config.world + " (`--world " + result.config.world + "`)\n"));
    write_file((d / "episodes.csv").string(), episodes_csv(result));
    write_file((d / "bench.json").string(), to_json(result).dump(2) + "\n");
    RunSettings settings = result.config.settings;
    write_file((d / "config.yaml").string(),
               "# merged configuration of this benchmark\n" +
                   (traffic_yaml.empty() ? "" : "# traffic values set on the command line (not keys of this file; give them as --set again):\n" + traffic_yaml) +
                   sim::dump_yaml(sim::describe(settings), true));
  }
  out.emit(to_json(result), [&] {
    std::printf("%s", table_markdown(result).c_str());
    for (const std::string& a : result.config.traffic_sets) std::printf("traffic: --set %s (every scenario)\n", a.c_str());
    if (result.config.world != "interplay") std::printf("world: %s\n", result.config.world.c_str());
    std::map<std::string, int> failures;
    for (const auto& e : result.episodes)
      if (e.outcome != "reached_goal") ++failures[e.scenario + ": " + e.outcome];
    if (!failures.empty()) {
      std::printf("\nfailures:");
      for (const auto& [k, n] : failures) std::printf(" %s x%d;", k.c_str(), n);
      std::printf("\n");
    }
    if (!out_dir.empty()) std::printf("wrote %s/bench.md, episodes.csv, bench.json, config.yaml\n", out_dir.c_str());
  });
  return 0;
}

}  // namespace

void add_bench(CLI::App& cli, Commands& c) {
  struct Opts {
    BenchConfig cfg;
    std::vector<std::string> predictors, models, policies;
    std::string seeds = "0-49", shard = "0/1", out_dir;
    bool rule = false;
    ConfigOptions config;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = cli.add_subcommand("bench", "scenarios x methods x seeded flows, the paper's table");
  shipped_data(cmd->add_option("scenarios", o->cfg.scenario_files, "scenario files (default: the three paper scenarios)"));
  cmd->add_option("--predictor", o->predictors,
                  "methods: cvtr, oracle (privileged: true futures from a fork of the world) and/or neural (each --model is one neural method)")
      ->check(CLI::IsMember({"cvtr", "oracle", "neural"}));
  cmd->add_option("--model", o->models, "checkpoints (.ipred) or reference weights (.json), one method each");
  cmd->add_option("--policy", o->policies, "RL policies of `interplay train-rl` (policy.pt), one method each (deterministic actions)");
  cmd->add_flag("--rule", o->rule, "the rule-based ego (run --driver rule) as one more method");
  cmd->add_option("--seeds", o->seeds, "traffic-flow seeds, e.g. 0-49 or 1,5,9");
  cmd->add_option("--workers", o->cfg.workers, "worker threads (default: all cores)")->check(CLI::Range(1, 256));
  cmd->add_option("--world", o->cfg.world, "whose traffic: interplay (its own) or sumo (Eclipse SUMO's; docs/sumo-world.md)")
      ->check(CLI::IsMember(world_names()));
  cmd->add_option("--shard", o->shard, "run only shard i of n (i/n); combine with bench-merge");
  cmd->add_option("-o,--out", o->out_dir, "folder for bench.md, episodes.csv, bench.json, config.yaml");
  o->config.add_to(cmd);
  o->config.take_traffic_sets();
  o->config.alias(cmd, "--replan-every", "replan_every", "steps between plans");
  c.add(cmd, [o, &out = c.out, &log = c.log] {
    BenchConfig cfg = o->cfg;
    o->config.apply(sim::describe(cfg.settings));
    cfg.traffic_sets = o->config.traffic_sets();
    if (cfg.scenario_files.empty()) cfg.scenario_files = paper_scenarios();
    // Methods in the order given: cvtr, then one neural method per model; by default the paper's
    // comparison, CVTR and the shipped model.
    std::vector<std::string> predictors = o->predictors, models = o->models;
    if (predictors.empty() && models.empty() && o->policies.empty() && !o->rule) predictors = {"cvtr", "neural"};
    const bool neural = std::find(predictors.begin(), predictors.end(), "neural") != predictors.end();
    if (neural && models.empty()) models = {data_file("models/interplay.ipred").string()};
    cfg.methods.clear();
    if (std::find(predictors.begin(), predictors.end(), "cvtr") != predictors.end()) cfg.methods.push_back("cvtr");
    if (std::find(predictors.begin(), predictors.end(), "oracle") != predictors.end()) cfg.methods.push_back("oracle");
    for (const auto& f : models) cfg.methods.push_back("neural:" + f);
    for (const auto& f : o->policies) cfg.methods.push_back("policy:" + f);
    if (o->rule) cfg.methods.push_back("rule");
    cfg.seeds = parse_seed_list(o->seeds);
    std::tie(cfg.shard_index, cfg.shard_count) = parse_shard(o->shard);
    if (cfg.workers <= 0) cfg.workers = default_workers();
    for (const auto& m : cfg.methods) {  // an unknown method or a bad model or policy fails now
      if (is_policy_method(m)) (void)app::neural().load_policy(m.substr(7), 1);
      else if (m != "rule") (void)make_predictor(m);
    }
    if (!o->out_dir.empty()) {
      sim::make_folder(o->out_dir);
      log.open_folder(o->out_dir, std::to_string(cfg.workers) + " workers");
    }
    std::optional<Progress> progress;
    const auto result = run_bench(cfg, [&](std::size_t done, std::size_t total) {
      if (!progress) progress.emplace(log, "bench", total);
      progress->update(done, "episodes");
    });
    if (progress) progress->finish();
    return write_bench(result, o->out_dir, out);
  });
}

void add_bench_merge(CLI::App& cli, Commands& c) {
  struct Opts {
    std::vector<std::string> files;
    std::string out_dir;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = cli.add_subcommand("bench-merge", "combine bench shards (bench.json files) exactly");
  cmd->add_option("results", o->files, "bench.json of each shard")->required();
  cmd->add_option("-o,--out", o->out_dir, "folder for the combined bench.md, episodes.csv, bench.json");
  c.add(cmd, [o, &out = c.out] {
    std::vector<BenchResult> parts;
    for (const std::string& f : o->files) parts.push_back(bench_from_json(predictor::read_json_file(f), f));
    return write_bench(merge_bench(parts), o->out_dir, out);
  });
}

}  // namespace interplay::app
