#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <atomic>
#include <cstring>
#include <fstream>
#include <sstream>

#include "interplay/learn/online.hpp"
#include "interplay/learn/replay_buffer.hpp"
#include "interplay/learn/trainer.hpp"
#include "interplay/sim/ego_driver.hpp"
#include "interplay/sim/hash.hpp"
#include "interplay/sim/observation.hpp"

namespace fs = std::filesystem;
using namespace interplay;

namespace {

std::shared_ptr<const sim::Scenario> scenario(const char* name) {
  return std::make_shared<const sim::Scenario>(sim::load_scenario(fs::path(INTERPLAY_SOURCE_DIR) / "scenarios" / (std::string(name) + ".yaml")));
}

sim::EpisodeLog episode(const std::shared_ptr<const sim::Scenario>& sc, std::uint64_t seed) {
  sim::Episode ep(sc);
  ep.reset(seed);
  while (!ep.done()) ep.step(sim::rule_based_plan(ep.world()));
  return ep.log();
}

}  // namespace

TEST_CASE("replay buffer: shapes, ego frame, recorded futures, masks and no leakage past an episode's end") {
  auto sc = scenario("overtake");
  learn::ReplayBuffer buf;
  const sim::EpisodeLog log = episode(sc, 2);
  buf.add(sc, log);
  const std::size_t first = static_cast<std::size_t>(log.ego_first_frame);
  CHECK(buf.samples() == log.frames.size() - first - 1);
  learn::TrainingBatch b;
  b.size = 2;
  b.ego_state.resize(2 * 55);
  b.neighbors_state.resize(2 * 275);
  b.ego_map.resize(2 * 612);
  b.neighbors_map.resize(2 * 3060);
  b.plan.resize(2 * 150);
  b.target.resize(2 * 450);
  b.mask.resize(2 * 150);
  // A timestep in the middle: the plan is the ego's recorded future in its frame (ahead, +x).
  const std::size_t mid = first + 20;
  buf.assemble(0, mid, b, 0);
  CHECK(b.ego_state[10 * 5] == sim::Observation::kNudge);  // the ego at the origin, x nudged
  for (int t = 1; t < 30; ++t) CHECK(b.plan[static_cast<std::size_t>(t * 5)] >= b.plan[static_cast<std::size_t>((t - 1) * 5)] - 1e-4f);
  CHECK(b.plan[29 * 5] > 5.0f);
  // The target of slot 0 is that agent's recorded future (where the mask says so).
  const sim::Observation obs = sim::observe(log, mid, *sc, 0.0);
  const sim::AgentId id = obs.neighbor_ids[0];
  REQUIRE(id >= 0);
  const auto& f5 = log.frames[mid + 5].agents;
  const auto it = std::find_if(f5.begin(), f5.end(), [&](const sim::AgentState& a) { return a.id == id; });
  if (it != f5.end()) {
    CHECK(b.mask[4] == 1.0f);
    const sim::Vec2 p = sim::to_ego_frame(obs.frame, it->pose.position);
    CHECK(b.target[4 * 3] == doctest::Approx(p.x).epsilon(1e-5));
    CHECK(b.target[4 * 3 + 1] == doctest::Approx(p.y).epsilon(1e-5));
  }
  // Two steps before the end: at most 1 valid future step; the rest masked, and the plan holds.
  buf.assemble(0, log.frames.size() - 2, b, 1);
  for (int i = 0; i < 5; ++i)
    for (int t = 1; t < 30; ++t) CHECK(b.mask[150 + static_cast<std::size_t>(i * 30 + t)] == 0.0f);
  CHECK(b.plan[150 + 29 * 5] == b.plan[150 + 1 * 5]);
  // Sampling draws only valid timesteps, deterministically for a seed.
  buf.add(sc, episode(sc, 3));
  sim::Rng r1(5), r2(5);
  const learn::TrainingBatch s1 = buf.sample(16, r1), s2 = buf.sample(16, r2);
  CHECK(s1.ego_state == s2.ego_state);
  CHECK(s1.target == s2.target);
  CHECK(s1.size == 16);
}

TEST_CASE("epsilon schedule: 1 -> 0.05 linearly over 475 episodes, 0 without exploration") {
  learn::TrainConfig c;
  CHECK(learn::epsilon_at(c, 0) == doctest::Approx(1.0));
  CHECK(learn::epsilon_at(c, 475) == doctest::Approx(0.05));
  CHECK(learn::epsilon_at(c, 900) == doctest::Approx(0.05));
  CHECK(learn::epsilon_at(c, 237) == doctest::Approx(1.0 - 0.95 * 237.0 / 475.0));
  c.exploration = false;
  CHECK(learn::epsilon_at(c, 0) == 0.0);
}

TEST_CASE("one gradient step lowers the loss on a fixed batch") {
  auto sc = scenario("merge");
  learn::ReplayBuffer buf;
  buf.add(sc, episode(sc, 4));
  sim::Rng rng(1);
  const learn::TrainingBatch b = buf.sample(8, rng);
  auto model = predictor::NeuralPredictor::create(true, 21);
  learn::OptimParams p;
  p.learning_rate = 1e-3;
  learn::Trainer trainer(*model, p);
  const double before = trainer.evaluate(b).loss;
  for (int k = 0; k < 3; ++k) trainer.step(b);
  const double after = trainer.evaluate(b).loss;
  CHECK(after < before);
  CHECK(trainer.steps() == 3);
}

TEST_CASE("a seeded tiny training run is deterministic and finishes in seconds") {
  learn::TrainConfig c;
  c.scenario_files = {(fs::path(INTERPLAY_SOURCE_DIR) / "scenarios" / "overtake.yaml").string()};
  c.episodes = 3;
  c.min_buffer_episodes = 1;
  c.steps_per_episode = 2;
  c.batch = 4;
  c.seed = 9;
  const fs::path a = fs::temp_directory_path() / "interplay_train_a", b = fs::temp_directory_path() / "interplay_train_b";
  fs::remove_all(a);
  fs::remove_all(b);
  learn::run_training(c, a, {});
  learn::run_training(c, b, {});
  auto read = [](const fs::path& f) {
    std::ifstream in(f, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  CHECK(read(a / "predictor_log.csv") == read(b / "predictor_log.csv"));
  CHECK(read(a / "planner_log.csv") == read(b / "planner_log.csv"));
  CHECK(read(a / "model.ipred") == read(b / "model.ipred"));
  CHECK(read(a / "predictor_log.csv").find("steps,loss,lr,ADE,FDE") == 0);
  CHECK(fs::exists(a / "config.yaml"));
}

TEST_CASE("resume equals an uninterrupted run; a corrupt checkpoint is a clear error") {
  learn::TrainConfig c;
  c.scenario_files = {(fs::path(INTERPLAY_SOURCE_DIR) / "scenarios" / "merge.yaml").string(),
                      (fs::path(INTERPLAY_SOURCE_DIR) / "scenarios" / "overtake.yaml").string()};
  c.episodes = 5;
  c.min_buffer_episodes = 1;
  c.steps_per_episode = 2;
  c.batch = 4;
  c.seed = 3;
  c.checkpoint_every = 100;  // only the stop and the end checkpoint
  const fs::path full = fs::temp_directory_path() / "interplay_resume_full", part = fs::temp_directory_path() / "interplay_resume_part";
  fs::remove_all(full);
  fs::remove_all(part);
  learn::run_training(c, full, {});
  // Interrupted after episode 2 (as Ctrl-C would), then resumed.
  std::atomic<bool> stop{false};
  learn::run_training(c, part, [&](const learn::EpisodeReport& r) { if (r.episode == 2) stop = true; }, &stop);
  CHECK_THROWS_WITH(learn::run_training(c, part, {}), doctest::Contains("already holds a training run"));
  learn::resume_training(part, 0, 0, {});
  auto read = [](const fs::path& f) {
    std::ifstream in(f, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  CHECK(read(full / "model.ipred") == read(part / "model.ipred"));
  CHECK(read(full / "predictor_log.csv") == read(part / "predictor_log.csv"));
  CHECK(read(full / "planner_log.csv") == read(part / "planner_log.csv"));
  CHECK(read(full / "buffer.bin") == read(part / "buffer.bin"));
  // Corruptions: a flipped byte in the buffer, a truncated state file, a missing checkpoint.
  std::string buf = read(part / "buffer.bin");
  buf[buf.size() / 2] ^= 0x20;
  std::ofstream(part / "buffer.bin", std::ios::binary) << buf;
  CHECK_THROWS_WITH(learn::resume_training(part, 0, 0, {}), doctest::Contains("buffer.bin: episode record"));
  std::ofstream(part / "buffer.bin", std::ios::binary) << read(full / "buffer.bin");
  // Hostile state values: each refused with the file and the field, before anything divides by it.
  const std::string state = read(part / "checkpoint" / "state.json");
  auto edit = [&](const std::string& from, const std::string& to) {
    std::string t = state;
    const auto at = t.find(from);
    REQUIRE_MESSAGE(at != std::string::npos, from);
    std::ofstream(part / "checkpoint" / "state.json") << t.replace(at, from.size(), to);
  };
  edit("\"decay_every_steps\": 5000", "\"decay_every_steps\": 0");
  CHECK_THROWS_WITH(learn::resume_training(part, 0, 0, {}), doctest::Contains("optim.decay_every_steps: expected an integer in [1,"));
  edit("\"replan_every\": 15", "\"replan_every\": 0");
  CHECK_THROWS_WITH(learn::resume_training(part, 0, 0, {}), doctest::Contains("replan_every: expected an integer in [1,"));
  edit("\"next_episode\": 5", "\"next_episode\": -2");
  CHECK_THROWS_WITH(learn::resume_training(part, 0, 0, {}), doctest::Contains("state.json: next_episode: expected an integer in [0, 5], got -2"));
  edit("\"format\"", "\"next_episode\": 1, \"format\"");
  CHECK_THROWS_WITH(learn::resume_training(part, 0, 0, {}), doctest::Contains("state.json: duplicate key \"next_episode\""));
  std::ofstream(part / "checkpoint" / "state.json") << "{\"format\": ";
  CHECK_THROWS_WITH(learn::resume_training(part, 0, 0, {}), doctest::Contains("state.json: not valid JSON"));
  // A kill between the checkpoint's two renames leaves only checkpoint.old/: resuming takes it.
  std::ofstream(part / "checkpoint" / "state.json") << state;
  fs::rename(part / "checkpoint", part / "checkpoint.old");
  CHECK_THROWS_WITH(learn::run_training(c, part, {}), doctest::Contains("already holds a training run"));
  CHECK_NOTHROW(learn::resume_training(part, 0, 0, {}));  // finished: it only checkpoints again
  CHECK(fs::exists(part / "checkpoint" / "state.json"));
  CHECK_FALSE(fs::exists(part / "checkpoint.old"));
  CHECK(read(full / "model.ipred") == read(part / "model.ipred"));
  CHECK_THROWS_WITH(learn::resume_training(fs::temp_directory_path() / "interplay_no_run", 0, 0, {}), doctest::Contains("no checkpoint"));
}

TEST_CASE("training configuration: configs/train.yaml is the paper's protocol; bad keys are errors") {
  const learn::TrainConfig c = learn::load_train_config(fs::path(INTERPLAY_SOURCE_DIR) / "configs" / "train.yaml");
  const learn::TrainConfig d;
  CHECK(c.episodes == 1000);
  CHECK(c.episodes == d.episodes);
  CHECK(c.steps_per_episode == 50);
  CHECK(c.batch == 32);
  CHECK(c.epsilon_decay_episodes == 475);
  CHECK(c.replan_every == 15);
  CHECK(c.optim.learning_rate == doctest::Approx(2e-4));
  CHECK(c.optim.decay_every_steps == 5000);
  CHECK(c.scenario_files.size() == 3);
  const fs::path bad = fs::temp_directory_path() / "interplay_bad_train.yaml";
  std::ofstream(bad) << "episodes: 10\noptim:\n  lr: 3\n";
  CHECK_THROWS_WITH(learn::load_train_config(bad), doctest::Contains("interplay_bad_train.yaml:3: optim.lr: unknown key"));
  std::ofstream(bad) << "batch: -4\n";
  CHECK_THROWS_WITH(learn::load_train_config(bad), doctest::Contains("batch: expected an integer in [1, 4096], got -4"));
}

TEST_CASE("gradient steps: bit-identical for a fixed thread count, and across 1 and 2 threads") {
  auto sc = scenario("merge");
  learn::ReplayBuffer buf;
  buf.add(sc, episode(sc, 4));
  sim::Rng rng(1);
  const learn::TrainingBatch b = buf.sample(16, rng);
  auto run = [&](int threads) {
    auto model = predictor::NeuralPredictor::create(true, 21);  // seeds torch's generator: the same dropout masks
    learn::Trainer trainer(*model, learn::OptimParams{}, threads);
    for (int k = 0; k < 3; ++k) trainer.step(b);
    const fs::path f = fs::temp_directory_path() / ("interplay_threads_" + std::to_string(threads) + ".ipred");
    model->save(f);
    std::ifstream in(f, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  const std::string one = run(1), two = run(2);
  CHECK(one == run(1));
  CHECK(two == run(2));
  CHECK(one == two);
}

TEST_CASE("replay buffer records: counts, flags, outcomes and lanes are checked before use, even under a valid checksum") {
  const auto sc = std::make_shared<const sim::Scenario>(sim::load_scenario(fs::path(INTERPLAY_SOURCE_DIR) / "scenarios" / "merge.yaml"));
  sim::EpisodeLog log;
  log.seed = 4;
  log.outcome = sim::EpisodeEvent::kTimeout;
  log.frames.resize(1);
  sim::AgentState a;
  a.id = 3;
  a.lane = 0;
  log.frames[0].agents = {a};
  std::ostringstream good;
  learn::write_episode_record(good, log, 0);
  const std::string record = good.str();
  const fs::path file = fs::temp_directory_path() / "interplay_records.bin";
  // Rewrites body bytes [at, at + n) and the record's checksum, as a crafted (not corrupt) file would.
  auto crafted = [&](std::size_t at, const void* value, std::size_t n) {
    std::string r = record;
    std::memcpy(r.data() + 12 + at, value, n);
    const std::uint64_t sum = sim::fnv1a64(r.data() + 12, r.size() - 20);
    std::memcpy(r.data() + r.size() - 8, &sum, 8);
    std::ofstream(file, std::ios::binary) << r;
  };
  std::vector<std::shared_ptr<const sim::Scenario>> scenarios{sc};
  auto read = [&] {
    learn::ReplayBuffer b;
    learn::read_episode_records(file, 1, scenarios, b);
    return b.episodes();
  };
  crafted(0, "\0\0\0\0", 4);
  CHECK(read() == 1);  // the unchanged record reads back
  const std::uint64_t frames = 1ull << 40;
  crafted(40, &frames, 8);  // body: scenario 4, seed 8, first frame 8, outcome 4, steps 8, collisions 8, frames 8
  CHECK_THROWS_WITH(read(), doctest::Contains("episode record 1 (byte 0): 1099511627776 frames do not fit in the record"));
  const std::int32_t outcome = 9;
  crafted(20, &outcome, 4);
  CHECK_THROWS_WITH(read(), doctest::Contains("unknown outcome 9"));
  const std::int32_t lane = 999;
  crafted(48 + 21 + 4 + 1 + 8 * 9, &lane, 4);  // frame header 21, then id 4, is_ego 1, nine doubles, lane
  CHECK_THROWS_WITH(read(), doctest::Contains("lane 999 is not one of the scenario's"));
  const std::uint8_t flag = 7;
  crafted(48 + 21 + 4, &flag, 1);
  CHECK_THROWS_WITH(read(), doctest::Contains("a flag byte holds 7"));
  std::string big = record;
  const std::uint64_t size = 1ull << 50;
  std::memcpy(big.data() + 4, &size, 8);
  std::ofstream(file, std::ios::binary) << big;
  CHECK_THROWS_WITH(read(), doctest::Contains("claims 1125899906842624 bytes, the file has"));
}

TEST_CASE("counterfactual data: branches beside each episode, the episodes themselves unchanged, resume exact") {
  learn::TrainConfig c;
  c.scenario_files = {(fs::path(INTERPLAY_SOURCE_DIR) / "scenarios" / "merge.yaml").string()};
  c.episodes = 4;
  c.min_buffer_episodes = 3;  // no gradient step before episode 3: episodes 1-3 see the same model in both runs
  c.steps_per_episode = 2;
  c.batch = 4;
  c.seed = 5;
  c.checkpoint_every = 100;
  learn::TrainConfig cf = c;
  cf.counterfactual_branches = 2;
  const fs::path plain = fs::temp_directory_path() / "interplay_cf_plain", full = fs::temp_directory_path() / "interplay_cf_full",
                 part = fs::temp_directory_path() / "interplay_cf_part";
  for (const auto& d : {plain, full, part}) fs::remove_all(d);
  learn::run_training(c, plain, {});
  learn::run_training(cf, full, {});
  std::atomic<bool> stop{false};
  learn::run_training(cf, part, [&](const learn::EpisodeReport& r) { if (r.episode == 2) stop = true; }, &stop);
  learn::resume_training(part, 0, 0, {});
  auto read = [](const fs::path& f) {
    std::ifstream in(f, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  CHECK(read(full / "model.ipred") == read(part / "model.ipred"));
  CHECK(read(full / "buffer.bin") == read(part / "buffer.bin"));
  // The buffer: each real episode, then its branches (two per planning cycle).
  const auto sc = scenario("merge");
  learn::ReplayBuffer pb, fb;
  learn::read_episode_records(plain / "buffer.bin", 4, {sc}, pb);
  const std::size_t records = pb.episodes();
  CHECK(records == 4);
  // Count the counterfactual run's records by reading until the file ends.
  std::size_t n = 4;
  for (;; ++n) {
    learn::ReplayBuffer probe;
    try {
      learn::read_episode_records(full / "buffer.bin", n + 1, {sc}, probe);
    } catch (const std::runtime_error&) {
      break;
    }
  }
  learn::read_episode_records(full / "buffer.bin", n, {sc}, fb);
  std::size_t real = 0, branches = 0;
  for (const auto& s : fb.stored()) {
    if (s.log.ego_first_frame == static_cast<long>(sim::Observation::kHistory) - 1 &&
        s.log.frames.size() <= sim::Observation::kHistory + 30u) {
      ++branches;
      CHECK(s.log.ego_steps > 0);
    } else {
      // The real episodes of the first three (before any gradient step) equal the plain run's.
      if (real < 3) CHECK(sim::hash_log(s.log) == sim::hash_log(pb.stored()[real].log));
      ++real;
    }
  }
  CHECK(real == 4);
  // merge episodes take > 100 steps: at least 7 cycles of 15 steps each, two branches per cycle.
  CHECK(branches >= 4 * 7 * 2);
  CHECK(fb.samples() > 2 * pb.samples());
}
