// The RL baselines' driving environment, attention extractor, agent archives and train-rl
// (issue 12, RL_BASELINES.md §5). LibTorch first: glog's CHECK macros must be replaced by
// doctest's, not the other way round.
#include <torch/torch.h>

#include <doctest/doctest.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "interplay/learn/driving_env.hpp"
#include "interplay/learn/rl.hpp"
#include "interplay/learn/rl_train.hpp"
#include "interplay/sim/scenario.hpp"
#include "rl_nets.hpp"

using namespace interplay;
using namespace interplay::learn;

namespace {

std::shared_ptr<const sim::Scenario> scenario(const char* name) {
  return std::make_shared<const sim::Scenario>(sim::load_scenario(std::string(INTERPLAY_SOURCE_DIR) + "/scenarios/" + name + ".yaml"));
}

std::string read(const std::filesystem::path& f) {
  std::ifstream in(f);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// planner_log.csv without its wall-time column.
std::string without_seconds(const std::string& csv) {
  std::stringstream in(csv), out;
  std::string line;
  while (std::getline(in, line)) out << line.substr(0, line.rfind(',')) << "\n";
  return out.str();
}

}  // namespace

TEST_CASE("driving actions: a0 -1 stops, +1 is 16 m/s; a1 switches paths at +-1/3, clipped at the edges") {
  const DrivingEnvConfig c;
  CHECK(decode_action({-1.0f, 0.0f}, 1, 3, c).target_speed_mps == 0.0);
  CHECK(decode_action({1.0f, 0.0f}, 1, 3, c).target_speed_mps == doctest::Approx(16.0));
  CHECK(decode_action({0.0f, 0.0f}, 1, 3, c).target_speed_mps == doctest::Approx(8.0));
  CHECK(decode_action({5.0f, 0.0f}, 1, 3, c).target_speed_mps == doctest::Approx(16.0));  // clipped
  CHECK(decode_action({0.0f, 0.3f}, 1, 3, c).path == 1);
  CHECK(decode_action({0.0f, 0.34f}, 1, 3, c).path == 2);   // left (paths run right to left)
  CHECK(decode_action({0.0f, -0.34f}, 1, 3, c).path == 0);
  CHECK(decode_action({0.0f, 1.0f}, 2, 3, c).path == 2);    // no path further left
  CHECK(decode_action({0.0f, -1.0f}, 0, 3, c).path == 0);
  CHECK(decode_action({0.0f, -1.0f}, 0, 3, c).lane_offset == -1);
  CHECK_THROWS_AS(decode_action({0.0f}, 0, 3, c), std::invalid_argument);
}

TEST_CASE("driving environment: observation layout, reward = -(weighted executed cost), termination apart from truncation") {
  DrivingEnv env({scenario("overtake")}, DrivingEnvConfig{});
  CHECK(env.observation_space().dim() == DrivingObs::kSize);
  CHECK(env.action_space().dim() == 2);
  const std::vector<float> obs = env.reset(7);
  REQUIRE(obs.size() == static_cast<std::size_t>(DrivingObs::kSize));
  // The ego's current state is real (mask 1, x nudged off 0), a waypoint mask is 0 or 1.
  CHECK(obs[static_cast<std::size_t>(DrivingObs::kStateMaskOffset + DrivingObs::kHistory - 1)] == 1.0f);
  for (int i = DrivingObs::kStateMaskOffset; i < DrivingObs::kSize; ++i)
    CHECK((obs[static_cast<std::size_t>(i)] == 0.0f || obs[static_cast<std::size_t>(i)] == 1.0f));
  const planner::CostWeights w;
  int steps = 0;
  rl::StepResult r;
  do {
    r = env.step({0.5f, 0.0f});  // 12 m/s, keep the lane
    const SegmentOutcome& s = env.last();
    const planner::CostBreakdown& b = s.cost;
    CHECK(r.reward == doctest::Approx(-b.total));
    CHECK(b.total == doctest::Approx(w.target * b.target + w.speed * b.speed + w.jerk * b.jerk + w.lateral_accel * b.lateral_accel +
                                     w.distance_to_agents * b.distance_to_agents + w.time_to_collision * b.time_to_collision +
                                     w.collision * b.collision));
    CHECK(s.steps >= 1);
    CHECK(s.steps <= 5);
    CHECK(!(r.terminated && r.truncated));
    steps += s.steps;
  } while (!r.terminated && !r.truncated);
  const sim::EpisodeEvent e = env.episode().log().outcome;
  CHECK(r.truncated == (e == sim::EpisodeEvent::kTimeout));
  CHECK(r.terminated == (e != sim::EpisodeEvent::kTimeout));
  CHECK(env.last().cost.collision == (e == sim::EpisodeEvent::kCollision ? 1.0 : 0.0));
  CHECK(steps == env.episode().log().ego_steps);
  CHECK_THROWS_AS(env.step({0.0f, 0.0f}), std::logic_error);
  // Same seed, same actions: the same episode.
  std::vector<double> a, b;
  for (auto* out : {&a, &b}) {
    env.reset(3);
    for (int k = 0; k < 20; ++k) out->push_back(env.step({0.2f, k % 7 == 0 ? 0.9f : 0.0f}).reward);
  }
  CHECK(a == b);
}

TEST_CASE("a stand-still policy times out: truncated, never terminated") {
  // Stopped at the start for the whole episode (the intersection's approach: nothing reaches the ego).
  DrivingEnvConfig c;
  DrivingEnv env({scenario("intersection")}, c);
  env.reset(11);
  rl::StepResult r;
  int n = 0;
  do {
    r = env.step({-1.0f, 0.0f});
    ++n;
  } while (!r.terminated && !r.truncated);
  INFO("outcome " << sim::to_string(env.episode().log().outcome) << " after " << n << " decisions");
  if (env.episode().log().outcome == sim::EpisodeEvent::kTimeout) {
    CHECK(r.truncated);
    CHECK(!r.terminated);
    CHECK(env.episode().log().ego_steps == env.episode().scenario().simulation.episode_steps);
  } else {
    CHECK(r.terminated);  // a car ran into the standing ego
  }
}

namespace {
rl::ExtractorConfig small_attention() {
  rl::ExtractorConfig c;
  c.kind = rl::ExtractorConfig::Kind::kAttention;
  c.d_model = 32;
  c.heads = 4;
  c.ffn = 64;
  c.hidden = 16;
  return c;
}
}  // namespace

TEST_CASE("attention extractor: padding never matters, the neighbours' order does not change the ego's feature") {
  DrivingEnv env({scenario("merge")}, DrivingEnvConfig{});
  std::vector<float> obs = env.reset(5);
  for (int k = 0; k < 30; ++k) {
    const rl::StepResult r = env.step({0.6f, 0.0f});
    if (r.terminated || r.truncated) break;
    obs = r.obs;
  }
  rl::detail::AttentionExtractor ex(small_attention());
  sim::Rng rng(3);
  rl::detail::init_linear_default(*ex, rng);
  torch::NoGradGuard no_grad;
  const auto feature = [&](const std::vector<float>& o) {
    return ex->forward(torch::from_blob(const_cast<float*>(o.data()), {1, DrivingObs::kSize}, torch::kFloat32).clone());
  };
  const torch::Tensor base = feature(obs);
  CHECK(base.size(1) == 96);
  CHECK(torch::isfinite(base).all().item<bool>());
  // Garbage wherever the masks say padding.
  int padded = 0;
  std::vector<float> garbage = obs;
  for (int a = 0; a < DrivingObs::kAgents; ++a)
    for (int t = 0; t < DrivingObs::kHistory; ++t)
      if (obs[static_cast<std::size_t>(DrivingObs::kStateMaskOffset + a * DrivingObs::kHistory + t)] == 0.0f) {
        ++padded;
        for (int f = 0; f < DrivingObs::kStateDim; ++f)
          garbage[static_cast<std::size_t>((a * DrivingObs::kHistory + t) * DrivingObs::kStateDim + f)] = 123.0f + static_cast<float>(f);
      }
  for (int w = 0; w < DrivingObs::kPaths * DrivingObs::kWaypoints; ++w)
    if (obs[static_cast<std::size_t>(DrivingObs::kMapMaskOffset + w)] == 0.0f) {
      ++padded;
      for (int f = 0; f < DrivingObs::kWaypointDim; ++f) garbage[static_cast<std::size_t>(DrivingObs::kMapOffset + w * 4 + f)] = -77.0f;
    }
  REQUIRE(padded > 0);
  CHECK(torch::equal(feature(garbage), base));
  // Neighbours 1 and 2 swapped (states and masks).
  std::vector<float> swapped = obs;
  const int per = DrivingObs::kHistory * DrivingObs::kStateDim;
  for (int i = 0; i < per; ++i) std::swap(swapped[static_cast<std::size_t>(per + i)], swapped[static_cast<std::size_t>(2 * per + i)]);
  for (int t = 0; t < DrivingObs::kHistory; ++t)
    std::swap(swapped[static_cast<std::size_t>(DrivingObs::kStateMaskOffset + DrivingObs::kHistory + t)],
              swapped[static_cast<std::size_t>(DrivingObs::kStateMaskOffset + 2 * DrivingObs::kHistory + t)]);
  CHECK(torch::allclose(feature(swapped), base, 1e-5, 1e-5));
  // Batch rows are independent.
  std::vector<float> two = obs;
  two.insert(two.end(), garbage.begin(), garbage.end());
  const torch::Tensor both = ex->forward(torch::from_blob(two.data(), {2, DrivingObs::kSize}, torch::kFloat32).clone());
  CHECK(torch::allclose(both[0], base[0], 1e-5, 1e-5));
}

TEST_CASE("agent archives: a saved agent acts the same after loading; a wrong or corrupt file names itself") {
  const auto dir = std::filesystem::temp_directory_path() / "interplay_test_agents";
  std::filesystem::create_directories(dir);
  DrivingEnv env({scenario("overtake")}, DrivingEnvConfig{});
  std::vector<float> obs = env.reset(2);
  const rl::Space os = env.observation_space(), as = env.action_space();
  rl::SacConfig sc;
  sc.extractor = small_attention();
  sc.hidden = {32, 32};
  sc.batch_size = 8;
  sc.learning_starts = 10;
  rl::Td3Config tc;
  tc.extractor = sc.extractor;
  tc.hidden = {32, 32};
  tc.batch_size = 8;
  tc.learning_starts = 10;
  rl::PpoConfig pc;
  pc.extractor = sc.extractor;
  pc.n_steps = 16;
  pc.batch_size = 8;
  pc.n_epochs = 2;
  std::vector<std::unique_ptr<rl::Agent>> agents;
  agents.push_back(rl::make_sac(os, as, sc, 1));
  agents.push_back(rl::make_td3(os, as, tc, 1));
  agents.push_back(rl::make_ppo(os, as, pc, 1));
  for (auto& agent : agents) {
    CAPTURE(agent->name());
    // A few updates so that optimisers hold state.
    std::vector<float> o = obs;
    for (int k = 0; k < 20; ++k) {
      const auto a = agent->act(o, false);
      const rl::StepResult r = env.step(a);
      agent->observe(o, a, r);
      o = r.terminated || r.truncated ? env.reset(3) : r.obs;
    }
    CHECK(agent->updates() > 0);
    const std::string file = (dir / (agent->name() + ".pt")).string();
    agent->save(file, true, "meta text");
    CHECK(rl::read_agent_meta(file) == std::make_pair(agent->name(), std::string("meta text")));
    std::unique_ptr<rl::Agent> copy = agent->name() == "sac" ? rl::make_sac(os, as, sc, 99)
                                      : agent->name() == "td3" ? rl::make_td3(os, as, tc, 99)
                                                               : rl::make_ppo(os, as, pc, 99);
    copy->load(file);
    CHECK(copy->updates() == agent->updates());
    CHECK(copy->act(o, true) == agent->act(o, true));
    CHECK(copy->act(o, false) == agent->act(o, false));  // the random stream came along
    // Both go on with the same transitions through further updates: still the same agent.
    const long before = agent->updates();
    for (int k = 0; k < 20; ++k) {
      const auto a = agent->act(o, false);
      CHECK(copy->act(o, false) == a);
      const rl::StepResult r = env.step(a);
      agent->observe(o, a, r);
      copy->observe(o, a, r);
      o = r.terminated || r.truncated ? env.reset(4) : r.obs;
    }
    CHECK(agent->updates() > before);
    CHECK(copy->act(o, true) == agent->act(o, true));
    // Another algorithm's archive, another configuration, a corrupt file.
    std::unique_ptr<rl::Agent> other = agent->name() == "ppo" ? rl::make_sac(os, as, sc, 1) : rl::make_ppo(os, as, pc, 1);
    CHECK_THROWS_WITH_AS(other->load(file), doctest::Contains(file.c_str()), std::runtime_error);
    rl::PpoConfig wide = pc;
    wide.hidden = {48, 48};
    if (agent->name() == "ppo") CHECK_THROWS_WITH_AS(rl::make_ppo(os, as, wide, 1)->load(file), doctest::Contains("shape"), std::runtime_error);
  }
  const std::string bad = (dir / "bad.pt").string();
  std::ofstream(bad) << "not an archive";
  CHECK_THROWS_WITH_AS(agents[0]->load(bad), doctest::Contains(bad.c_str()), std::runtime_error);
  CHECK_THROWS_WITH_AS(rl::read_agent_meta(bad), doctest::Contains(bad.c_str()), std::runtime_error);
  CHECK_THROWS_WITH_AS(load_policy(bad, 1), doctest::Contains(bad.c_str()), std::runtime_error);
  std::filesystem::remove_all(dir);
}

TEST_CASE("train-rl: logs on both axes, a policy file, and an interrupted then resumed run equals an uninterrupted one") {
  const auto root = std::filesystem::temp_directory_path() / "interplay_test_train_rl";
  std::filesystem::remove_all(root);
  RlTrainConfig c;
  c.scenario_files = {std::string(INTERPLAY_SOURCE_DIR) + "/scenarios/intersection.yaml",
                      std::string(INTERPLAY_SOURCE_DIR) + "/scenarios/overtake.yaml"};
  c.algo = RlAlgo::kPpo;
  c.budget_steps = 1500;
  c.checkpoint_every = 2;
  c.ppo.extractor = small_attention();
  c.ppo.n_steps = 64;
  c.ppo.batch_size = 16;
  c.ppo.n_epochs = 2;
  run_rl_training(c, root / "whole", {});
  std::atomic<bool> stop{false};
  int seen = 0;
  run_rl_training(c, root / "cut", [&](const RlEpisodeReport& r) {
    if (++seen == 3) stop.store(true);
    CHECK(r.budget == 1500);
  }, &stop);
  CHECK_THROWS_WITH_AS(run_rl_training(c, root / "cut", {}), doctest::Contains("already holds"), std::runtime_error);
  resume_rl_training(root / "cut", 0, {});
  INFO("whole:\n" << read(root / "whole" / "planner_log.csv") << "cut:\n" << read(root / "cut" / "planner_log.csv"));
  const std::string whole = read(root / "whole" / "planner_log.csv");
  CHECK(whole.rfind("episodes,timesteps,collision,success,success_rate,sim_steps,", 0) == 0);
  CHECK(without_seconds(read(root / "cut" / "planner_log.csv")) == without_seconds(whole));
  CHECK(read(root / "cut" / "rl_log.csv") == read(root / "whole" / "rl_log.csv"));
  // The last sim_steps reach the budget.
  std::stringstream lines(whole);
  std::string line, last;
  while (std::getline(lines, line)) last = line;
  std::stringstream cols(last);
  std::string col;
  for (int i = 0; i < 6; ++i) std::getline(cols, col, ',');
  CHECK(std::stol(col) >= 1500);
  // The policy drives an episode deterministically.
  auto policy = load_policy((root / "whole" / "policy.pt").string(), 1);
  CHECK(policy->algo() == "ppo");
  std::uint64_t hashes[2];
  for (auto& h : hashes) {
    sim::Episode ep(scenario("overtake"));
    ep.reset(4);
    policy->drive(ep);
    CHECK(ep.done());
    h = sim::hash_log(ep.log());
  }
  CHECK(hashes[0] == hashes[1]);
  // The shipped policies load and drive (their benches: tests/app/shipped_tables.sh).
  for (const std::string algo : {"ppo", "sac", "td3"}) {
    CAPTURE(algo);
    auto shipped = load_policy(std::string(INTERPLAY_SOURCE_DIR) + "/models/rl/" + algo + ".policy.pt", 1);
    CHECK(shipped->algo() == algo);
    CHECK(shipped->env().decision_steps == 5);
    sim::Episode ep(scenario("merge"));
    ep.reset(0);
    shipped->drive(ep);
    CHECK(ep.done());
  }
  // The default budget's source.
  CHECK(budget_from_planner_log(std::string(INTERPLAY_SOURCE_DIR) + "/models/rl/budget.planner_log.csv") == RlTrainConfig{}.budget_steps);
  std::ofstream(root / "bad.csv") << "episodes,timesteps\n1,12\n2,x\n";
  CHECK_THROWS_WITH_AS(budget_from_planner_log(root / "bad.csv"), doctest::Contains("bad.csv:3: timesteps"), std::runtime_error);
  std::filesystem::remove_all(root);
}
