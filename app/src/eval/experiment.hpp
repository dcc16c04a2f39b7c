#pragma once
// `interplay experiment`: the paper's evaluation from one configuration (issue 13). The methods
// (ours, the two ablations, CVTR, PPO, SAC, TD3), each trained per training seed or given as a
// fixed model, are planned as jobs that are ordinary `interplay` commands (train / train-rl,
// bench shards, bench-merge), run on the local cores (resuming: finished jobs are not redone),
// and summarised as the paper's Tables 1 and 2 and Figure 5.

#include <atomic>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace interplay::app {

/// Whose traffic a method's benches run in (bench --world).
enum class BenchWorld { kInterplay, kSumo };
inline const char* world_name(BenchWorld w) { return w == BenchWorld::kSumo ? "sumo" : "interplay"; }

/// One method: trained by the experiment (per training seed), or a fixed model or policy file.
struct MethodSpec {
  bool enabled = true;
  std::string config;  ///< training configuration file ("" = the defaults)
  std::string fixed;   ///< a model (.ipred / .json) or policy (policy.pt) instead of training ("" = train)
  BenchWorld world = BenchWorld::kInterplay;  ///< whose traffic its benches run in (training is interplay's)
  bool also_sumo = false;  ///< also benched in the SUMO world: rows "(sumo world)" beside its own

  template <class V>
  void visit(V& v) {
    v.field("enabled", enabled, "include this method");
    v.choice("world", world, {{"interplay", BenchWorld::kInterplay}, {"sumo", BenchWorld::kSumo}},
             "whose traffic its benches run in: interplay or sumo (bench --world; training always runs in interplay's)");
    v.field("also_sumo", also_sumo, "also bench it in the SUMO world: its rows labelled (sumo world), the same trained model");
    v.field("config", config, "training configuration file (empty: the defaults)");
    v.field("fixed", fixed, "a trained model or policy file to use instead of training (empty: train)");
  }
};

inline MethodSpec disabled_method() {
  MethodSpec m;
  m.enabled = false;
  return m;
}

struct ExperimentConfig {
  std::vector<std::string> scenario_files{"scenarios/intersection.yaml", "scenarios/merge.yaml", "scenarios/overtake.yaml"};
  std::string test_seeds = "0-49";  ///< the bench's flows, as `bench --seeds` reads them
  std::string extra_test_seeds;     ///< a second test set for tighter intervals ("": none)
  std::vector<int> training_seeds{1, 2, 3, 4, 5};
  int train_episodes = 1000;        ///< ours and the ablations
  int rl_budget_steps = 0;          ///< the RL baselines (0: train-rl's default)
  int bench_shards = 1;             ///< bench jobs per method and seed
  int bench_workers = 0;            ///< each bench job's workers (0: every core)
  bool cvtr = true;                 ///< the CVTR row (nothing to train)
  bool cvtr_also_sumo = false;      ///< the CVTR row also in the SUMO world
  bool oracle = false;              ///< the oracle row (privileged: true futures; the interplay world)
  bool rule = false;                ///< the rule-based ego's row (bench --rule)
  int counterfactual_branches = 1;  ///< the counterfactual method's branches per planning cycle
  BenchWorld cvtr_world = BenchWorld::kInterplay;  ///< the CVTR row's world
  /// Traffic and world values for every bench, as `bench --set traffic.driver.KEY=VALUE` or
  /// `world.KEY=VALUE` (benches only: training reads the traffic from the scenario files). The
  /// shipped experiment pins the traffic and world its models were trained in this way.
  std::vector<std::string> traffic_sets;
  MethodSpec ours, no_interaction, no_exploration, ppo, sac, td3;
  MethodSpec counterfactual = disabled_method();  ///< not part of the paper's protocol: off unless asked for

  template <class V>
  void visit(V& v) {
    v.list("scenarios", scenario_files, "scenario files (training and testing)");
    v.field("test_seeds", test_seeds, "the test flows, e.g. 0-49 (the paper: 50 per scenario)");
    v.field("extra_test_seeds", extra_test_seeds,
            "a second set of test flows for tighter intervals, e.g. 50-249 (empty: none); its tables carry the set in their names");
    v.list("training_seeds", training_seeds, 0, 2000000000, "", "one training run per seed and method (the paper: five)");
    v.field("train_episodes", train_episodes, 1, 10000000, "", "training episodes of ours and the ablations");
    v.field("rl_budget_steps", rl_budget_steps, 0, 2000000000, "steps", "simulator steps of each RL run (0: train-rl's default)");
    v.field("bench_shards", bench_shards, 1, 100000, "", "bench jobs per method and seed (for a cluster)");
    v.field("bench_workers", bench_workers, 0, 256, "", "worker threads of each bench job (0: every core)");
    v.field("cvtr", cvtr, "the CVTR row (w/ CVTR: the planner with the kinematic predictor)");
    v.field("cvtr_also_sumo", cvtr_also_sumo, "the CVTR row also benched in the SUMO world (its own rows)");
    v.field("rule", rule, "the rule-based ego's row (bench --rule; nothing to train)");
    v.field("oracle", oracle, "the oracle row: the planner with every candidate's true futures from a fork of the world (privileged; its benches run in the interplay world)");
    v.field("counterfactual_branches", counterfactual_branches, 1, 64, "",
            "the counterfactual method: candidates the ego did not execute, per planning cycle, rolled out as training samples (train --counterfactual)");
    v.choice("cvtr_world", cvtr_world, {{"interplay", BenchWorld::kInterplay}, {"sumo", BenchWorld::kSumo}},
             "whose traffic the CVTR row's benches run in: interplay or sumo");
    v.list("traffic_sets", traffic_sets,
           "traffic and world values for every bench, as bench --set traffic.driver.KEY=VALUE or world.KEY=VALUE (benches only: a trained method is an error)");
    v.section("ours", ours, "the interaction-aware predictor (interplay train)");
    v.section("no_interaction", no_interaction, "the w/o interaction ablation (train --no-interaction)");
    v.section("no_exploration", no_exploration, "the w/o exploration ablation (train --no-exploration)");
    v.section("ppo", ppo, "PPO (interplay train-rl --algo ppo)");
    v.section("sac", sac, "SAC (interplay train-rl --algo sac)");
    v.section("td3", td3, "TD3 (interplay train-rl --algo td3)");
    v.section("counterfactual", counterfactual,
              "ours trained with counterfactual data (interplay train --counterfactual; docs/counterfactual.md); off by default");
  }
};

/// One unit of work: an `interplay` command line (without the binary).
struct ExperimentJob {
  std::string id;      ///< e.g. train/ours-seed1, bench/ppo-seed1/shard0, merge/cvtr
  std::string stage;   ///< train, bench, merge
  std::vector<std::string> args;
  std::vector<std::string> resume_args;  ///< train jobs: continue an interrupted run (empty: rerun)
  std::filesystem::path output;          ///< the folder it writes
  std::vector<std::string> after;        ///< the jobs it needs finished first (a bench: its training; a merge: its shards)
};

/// A method's row source: its label, its id and, per training seed, the merged bench folder and
/// the training folder ("" when fixed).
struct MethodRun {
  std::string id, label;
  std::vector<std::string> seeds;              ///< "seed1", ... or "fixed"
  std::vector<std::filesystem::path> bench;    ///< merged bench folder per seed
  std::vector<std::filesystem::path> training; ///< training folder per seed ("" when fixed)
  std::vector<std::string> products;           ///< the model or policy file per seed ("" for CVTR)
  bool rl = false;                             ///< an RL baseline (trained by train-rl)
};

struct ExperimentPlan {
  std::vector<ExperimentJob> jobs;  ///< in stage order
  std::vector<MethodRun> methods;        ///< on test_seeds (with the `_sumo` variants of also_sumo)
  std::vector<MethodRun> extra_methods;  ///< the same on extra_test_seeds (ids tagged `_seedsA-B`)
};

/// Plans the jobs into `out` (scenario and file paths as given). Throws std::runtime_error for an
/// empty plan or a bad seed list.
ExperimentPlan plan_experiment(const ExperimentConfig& config, const std::filesystem::path& out);

/// The file a job leaves in its output folder once it exited 0 (holding its command line).
inline constexpr const char* kDoneMarker = ".experiment-done";

/// Whether a job has finished (its marker, written after it exited 0).
bool job_done(const ExperimentJob& job);
/// Runs the unfinished jobs with `self` (the interplay binary), `parallel` at a time, each as soon
/// as the jobs it needs have finished (in plan order among those ready), each one's output
/// appended to out/logs/; `progress(done, total, job, seconds)` after each.
/// A failed job stops the run after the running ones finish (std::runtime_error naming it and its
/// log). Once `*stop` turns true no job starts and the running ones get SIGINT (training saves a
/// checkpoint); returns false when stopped so, true when every job finished.
bool run_jobs(const ExperimentPlan& plan, const std::filesystem::path& self, const std::filesystem::path& out, int parallel,
              const std::function<void(std::size_t, std::size_t, const ExperimentJob&, double)>& progress,
              const std::atomic<bool>* stop = nullptr);

/// Tables 1 and 2 (.md, .json, .csv), Figure 5 (a, b, c as .svg and .png) and Figure 6 (with the
/// first model of ours and of w/o interaction) from the finished jobs; the files written.
std::vector<std::filesystem::path> write_report(const ExperimentPlan& plan, const ExperimentConfig& config, const std::filesystem::path& out);

/// Slurm job-array scripts (train.sbatch, bench.sbatch, merge.sbatch, report.sbatch, submit.sh)
/// into `dir`; every array task is one of the plan's commands. `config_file` is the experiment's
/// configuration (the report step reruns `interplay experiment ... --report-only`).
std::vector<std::filesystem::path> write_slurm(const ExperimentPlan& plan, const std::filesystem::path& self,
                                               const std::filesystem::path& config_file, const std::filesystem::path& out,
                                               const std::filesystem::path& dir);

}  // namespace interplay::app
