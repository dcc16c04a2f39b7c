// Where a training run stands (experiment --status, training.md) and the one-writer lock on run
// folders, from synthetic run folders.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>

#include "eval/experiment.hpp"
#include "core/folder_lock.hpp"
#include "eval/training_runs.hpp"

namespace fs = std::filesystem;
using namespace interplay::app;

namespace {

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write(const fs::path& f, const std::string& text) {
  fs::create_directories(f.parent_path());
  std::ofstream(f) << text;
}

}  // namespace

TEST_CASE("training summary: length, first and last 100 episodes, final error, sittings and their code") {
  const fs::path out = fresh_dir("interplay_test_training_runs");
  ExperimentConfig c;
  c.scenario_files = {"scenarios/overtake.yaml"};
  c.training_seeds = {7};
  c.train_episodes = 1000;
  c.no_interaction.enabled = c.no_exploration.enabled = c.ppo.enabled = c.sac.enabled = c.td3.enabled = false;
  c.cvtr = false;
  const ExperimentPlan plan = plan_experiment(c, out);
  const fs::path run = out / "train" / "ours-seed7";
  write(run / "config.yaml", "episodes: 1000\n");
  // 150 episodes: the first 100 with 30 successes and 60 collisions, the last 100 (51-150) with
  // 80 successes and 10 collisions.
  std::string planner = "episodes,timesteps,collision,success,success_rate\n";
  for (int e = 1; e <= 150; ++e) {
    bool success, collision;
    if (e <= 50) success = e <= 15, collision = e > 15 && e <= 45;  // 15 successes, 30 collisions
    else if (e <= 100) success = e <= 65, collision = e > 65 && e <= 95;  // 15, 30
    else success = e <= 150, collision = false;  // 50, 0
    planner += std::to_string(e) + ",10," + (collision ? "1" : "0") + "," + (success ? "1" : "0") + ",0.5\n";
  }
  write(run / "planner_log.csv", planner);
  // Gradient steps every 50 up to 3000: the last 1000 steps are the rows 2050..3000 (20 rows).
  std::string predictor = "steps,loss,lr,ADE,FDE\n";
  for (int s = 50; s <= 3000; s += 50) predictor += std::to_string(s) + ",0.1,0.0002," + (s > 2000 ? "0.5,1.5" : "9,9") + "\n";
  write(run / "predictor_log.csv", predictor);
  write(job_log_file(out, "train/ours-seed7"),
        "[train] episode 10/1000 ...\n"
        "interrupted, checkpoint saved after 100.5 s: runs/x/model.ipred, ...\n"  // before the logs named the code
        "interrupted, checkpoint saved after 20 s (code: interplay 0.1.0, commit abc123): runs/x/model.ipred, ...\n"
        "trained after 9.5 s (code: interplay 0.1.0, commit def456-dirty): runs/x/model.ipred, ...\n");
  const auto runs = summarise_training(plan, out);
  REQUIRE(runs.size() == 1);
  const TrainingRunSummary& r = runs[0];
  CHECK(r.method == "ours");
  CHECK(r.seed == "seed7");
  CHECK(r.started);
  CHECK_FALSE(r.done);
  CHECK_FALSE(r.running);
  CHECK_FALSE(r.rl);
  CHECK(r.episodes == 150);
  CHECK(r.planned_episodes == 1000);
  CHECK(r.sim_steps == 1500);
  CHECK(r.gradient_steps == 3000);
  CHECK(r.early.first == 1);
  CHECK(r.early.last == 100);
  CHECK(r.early.success == doctest::Approx(0.30));
  CHECK(r.early.collision == doctest::Approx(0.60));
  CHECK(r.late.first == 51);
  CHECK(r.late.last == 150);
  CHECK(r.late.success == doctest::Approx(0.65));
  CHECK(r.late.collision == doctest::Approx(0.30));
  REQUIRE(r.has_error);
  CHECK(r.final_ade == doctest::Approx(0.5));
  CHECK(r.final_fde == doctest::Approx(1.5));
  CHECK(r.sittings == 3);
  CHECK(r.wall_s == doctest::Approx(130.0));
  CHECK(r.sittings_with_commit == 2);
  CHECK(r.commits == std::vector<std::string>{"abc123", "def456-dirty"});
  const std::string md = training_markdown(runs);
  CHECK(md.find("| Ours, seed7 | stopped | 150 of 1000 | 1500 | 3000 | 30 % / 65 % | 60 % / 30 % | 0.50 m / 1.50 m | 130 s = 0.0 h (3) "
                "| abc123, def456-dirty; 1 sitting before the logs named it |") != std::string::npos);
  // Every episode logged: trained, though the experiment has not marked it yet.
  for (int e = 151; e <= 1000; ++e) planner += std::to_string(e) + ",10,0,1,1\n";
  write(run / "planner_log.csv", planner);
  CHECK(training_markdown(summarise_training(plan, out)).find("| trained (not yet marked done) |") != std::string::npos);
  {
    FolderLock lock(run, "a training");
    CHECK(summarise_training(plan, out)[0].running);
  }
  CHECK_FALSE(summarise_training(plan, out)[0].running);
}

TEST_CASE("folder lock: one holder at a time, released when its holder goes") {
  const fs::path dir = fresh_dir("interplay_test_folder_lock") / "run";
  CHECK_FALSE(folder_locked(dir));
  {
    FolderLock first(dir, "a training");  // makes the folder
    CHECK(fs::is_directory(dir));
    CHECK(folder_locked(dir));
    // flock locks belong to open file descriptions, so a second open in this process conflicts too.
    try {
      FolderLock second(dir, "a training");
      FAIL("a second lock was granted");
    } catch (const std::runtime_error& e) {
      const std::string what = e.what();
      CHECK(what.find(dir.string() + ": a training is already running in this folder (process ") != std::string::npos);
    }
  }
  CHECK_FALSE(folder_locked(dir));
  FolderLock again(dir, "a training");
  CHECK(folder_locked(dir));
}

TEST_CASE("experiment traffic_sets: every bench job gets them as --set; a trained method or a bad value is an error") {
  const fs::path out = fresh_dir("interplay_test_traffic_sets");
  ExperimentConfig c;
  c.scenario_files = {(fs::path(INTERPLAY_SOURCE_DIR) / "scenarios" / "overtake.yaml").string()};
  c.ours.fixed = (fs::path(INTERPLAY_SOURCE_DIR) / "models" / "interplay.ipred").string();
  c.no_interaction.enabled = c.no_exploration.enabled = c.ppo.enabled = c.sac.enabled = c.td3.enabled = false;
  c.bench_shards = 2;
  c.traffic_sets = {"traffic.driver.idm.time_headway_s=0.95", "traffic.driver.junction.wait_in_box=false"};
  const ExperimentPlan plan = plan_experiment(c, out);
  int benches = 0;
  for (const ExperimentJob& j : plan.jobs) {
    const bool bench = j.stage == "bench";
    benches += bench;
    std::string args;
    for (const std::string& a : j.args) args += a + " ";
    CAPTURE(args);
    const bool has = args.find("--set traffic.driver.idm.time_headway_s=0.95 --set traffic.driver.junction.wait_in_box=false ") !=
                     std::string::npos;
    CHECK(has == bench);
  }
  CHECK(benches == 4);  // CVTR and ours, two shards each
  ExperimentConfig bad = c;
  bad.traffic_sets = {"traffic.driver.idm.no_such_key=1"};
  CHECK_THROWS_WITH_AS(plan_experiment(bad, out), doctest::Contains("no_such_key"), std::exception);
  bad.traffic_sets = {"replan_every=3"};
  CHECK_THROWS_WITH_AS(plan_experiment(bad, out), doctest::Contains("traffic_sets: replan_every=3"), std::exception);
  ExperimentConfig trained = c;
  trained.ours.fixed.clear();
  trained.training_seeds = {1};
  CHECK_THROWS_WITH_AS(plan_experiment(trained, out), doctest::Contains("ours is trained"), std::exception);
}
