// Where a training run stands (experiment --status, training.md) and the one-writer lock on run
// folders, from synthetic run folders.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>

#include "eval/experiment.hpp"
#include "core/folder_lock.hpp"
#include "eval/training_runs.hpp"
#include "eval/ship.hpp"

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
  CHECK(r.sitting_s == std::vector<double>{100.5, 20.0, 9.5});
  CHECK(r.machines.empty());  // the run's own log is not there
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

TEST_CASE("the shipping rule: the median final training success, the lower seed on ties or between two middle ones") {
  // Five seeds, no tie: the third of the sorted rates.
  CHECK(shipped_seed({{1, 0.90}, {2, 0.80}, {3, 0.95}, {4, 0.85}, {5, 0.70}}) == 4);
  // The median rate shared by several seeds: the lowest of them, wherever it sorts.
  CHECK(shipped_seed({{1, 0.85}, {2, 0.85}, {3, 0.85}, {4, 0.80}, {5, 0.90}}) == 1);
  CHECK(shipped_seed({{5, 0.85}, {3, 0.85}, {1, 0.95}, {2, 0.60}, {4, 0.70}}) == 3);
  // Four seeds: the lower-numbered of the two middle ones.
  CHECK(shipped_seed({{1, 0.95}, {2, 0.85}, {3, 0.80}, {4, 0.60}}) == 2);
  CHECK(shipped_seed({{1, 0.80}, {2, 0.60}, {3, 0.85}, {4, 0.95}}) == 1);
  CHECK(shipped_seed({{7, 0.5}}) == 7);
  CHECK_THROWS_AS(shipped_seed({}), std::invalid_argument);
}

TEST_CASE("sha256 against FIPS 180-4's examples and the block boundaries") {
  CHECK(sha256_hex("") == "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  CHECK(sha256_hex("abc") == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  CHECK(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq") ==
        "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  // 55, 56 and 64 bytes: the length fits the last block, then needs a second one.
  CHECK(sha256_hex(std::string(55, 'a')) == "9f4390f8d30c2dd92ec9f095b65e2b9ae9b0a925a5258e241c9f1e910f734318");
  CHECK(sha256_hex(std::string(56, 'a')) == "b35439a4ac6f0948b6d6f9e3c6af0f5f590ce20f1bde7090ef7970686ec6738a");
  CHECK(sha256_hex(std::string(64, 'a')) == "ffe054fe7ae0cb6dc65c3af9b61d5209f439851db43d0ba5997337df154668eb");
  CHECK(sha256_hex(std::string(1000000, 'a')) == "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST_CASE("shipping choices: one per trained method, none until every seed is done; the machines of the run's log") {
  const fs::path out = fresh_dir("interplay_test_shipping");
  ExperimentConfig c;
  c.scenario_files = {"scenarios/overtake.yaml"};
  c.training_seeds = {1, 2, 3};
  c.ours.also_sumo = true;  // benched in two worlds, trained once: one choice
  c.no_interaction.enabled = c.no_exploration.enabled = c.sac.enabled = c.td3.enabled = false;
  const ExperimentPlan plan = plan_experiment(c, out);
  const double rates[] = {0.9, 0.7, 0.8};
  for (int s = 1; s <= 3; ++s)
    for (const char* m : {"ours", "ppo"}) {
      const fs::path run = out / "train" / (std::string(m) + "-seed" + std::to_string(s));
      write(run / "planner_log.csv", "episodes,timesteps,collision,success,success_rate\n1,10,0,1,0.5\n2,10,0,1," +
                                         std::to_string(rates[s - 1] + (m[0] == 'p' ? 0.05 * s : 0.0)) + "\n");
      if (s < 3) write(run / ".experiment-done", "");
    }
  write(out / "train" / "ours-seed1" / "interplay.log",
        "[2026-12-24 12:36:02.317] [debug] machine: AMD EPYC, kernel set avx512, 2 cores\n"
        "[2026-12-24 14:10:02.317] [debug] machine: AMD EPYC, kernel set avx512, 2 cores\n"
        "[2026-12-25 09:00:00.000] [debug] machine: Intel Xeon, kernel set avx2, 2 cores\n");
  auto choices = shipping_choices(plan);
  REQUIRE(choices.size() == 2);
  CHECK(choices[0].method == "ours");
  CHECK(choices[0].shipped == -1);  // seed 3 is still training
  CHECK(choices[0].unfinished == std::vector<int>{3});
  CHECK(shipping_markdown(choices).find("| Ours | seed 1: 90.0 %, seed 2: 70.0 %, seed 3: 80.0 % (training) | – (not every seed is trained) |") !=
        std::string::npos);
  CHECK_THROWS_WITH_AS(ship_models(plan, "x.yaml", out, out / "models"), doctest::Contains("not every training is done (ours: seed3; ppo: seed3)"),
                       std::runtime_error);
  for (const char* m : {"ours", "ppo"}) write(out / "train" / (std::string(m) + "-seed3") / ".experiment-done", "");
  choices = shipping_choices(plan);
  CHECK(choices[0].shipped == 3);  // 0.7, 0.8, 0.9: seed 3's 0.8
  CHECK(choices[0].product == out / "train" / "ours-seed3" / "model.ipred");
  CHECK(choices[1].method == "ppo");
  CHECK(choices[1].rl);
  CHECK(choices[1].shipped == 1);  // 0.95, 0.80, 0.95: the median 0.95 is seed 1's and seed 3's
  CHECK(shipped_name("ours", false) == "interplay.ipred");
  CHECK(shipped_name("no_interaction", false) == fs::path("ablations/no_interaction.ipred"));
  CHECK(shipped_name("sac", true) == fs::path("rl/sac.policy.pt"));
  const auto runs = summarise_training(plan, out);
  CHECK(runs[0].machines == std::vector<std::string>{"AMD EPYC, kernel set avx512, 2 cores", "Intel Xeon, kernel set avx2, 2 cores"});
}

TEST_CASE("training left: the unfinished runs at the pace of their method's finished ones") {
  const auto run = [](std::string method, bool rl, bool done, long long units, long long planned, double wall_s) {
    TrainingRunSummary r;
    r.method = method;
    r.label = method == "ours" ? "Ours" : method == "td3" ? "TD3" : method;
    r.rl = rl;
    r.done = done;
    (rl ? r.sim_steps : r.episodes) = units;
    (rl ? r.planned_sim_steps : r.planned_episodes) = planned;
    r.wall_s = wall_s;
    return r;
  };
  // Ours: two finished runs, 6000 s and 5000 s for 1000 episodes each (5.5 s per episode);
  // one at episode 200 (800 left), one not started (no length read yet: the finished runs' 1000
  // episodes): 1800 * 5.5 = 9900 s.
  // SAC: 3600 s for 100 000 steps; one run at 40 000 of 100 000: 2160 s. TD3: nothing finished.
  const std::vector<TrainingRunSummary> runs{run("ours", false, true, 1000, 1000, 6000.0), run("ours", false, true, 1000, 1000, 5000.0),
                                             run("ours", false, false, 200, 1000, 900.0),  run("ours", false, false, 0, 0, 0.0),
                                             run("sac", true, true, 100000, 100000, 3600.0), run("sac", true, false, 40000, 100000, 1000.0),
                                             run("td3", true, false, 50000, 100000, 2500.0), run("td3", true, false, 0, 100000, 0.0)};
  const TrainingLeft left = training_left(runs);
  CHECK(left.seconds == doctest::Approx(9900.0 + 2160.0));
  CHECK(left.runs == 3);
  REQUIRE(left.no_pace.size() == 1);
  CHECK(left.no_pace[0] == "TD3");
  CHECK(training_left({run("ours", false, true, 1000, 1000, 6000.0)}).runs == 0);
}
