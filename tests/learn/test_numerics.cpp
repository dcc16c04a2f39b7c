// One numerics: on whatever CPU runs this, every kernel set it supports (AVX-512, AVX2, scalar),
// forced in turn, on 1 and 2 threads, computes the same bits for a planning cycle of the shipped
// model, three training steps of a new model, a short SAC run and a short PPO run (both with the
// attention extractor) — and those bits equal the digests stored in
// tests/learn/numerics_golden.txt, so a CPU nobody here has seen is checked against the machines
// that wrote them. After a deliberate change of the numerics:
//   INTERPLAY_UPDATE_NUMERICS=1 build/bin/test_learn -tc="one numerics*"
// rewrites the file (the commit then says why).

// LibTorch first: glog's CHECK macros must be replaced by doctest's, not the other way round.
#include <torch/torch.h>
// clang-format off
#include <doctest/doctest.h>
// clang-format on

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "interplay/learn/driving_env.hpp"
#include "interplay/learn/replay_buffer.hpp"
#include "interplay/learn/rl.hpp"
#include "interplay/learn/trainer.hpp"
#include "interplay/predictor/neural.hpp"
#include "interplay/sim/ego_driver.hpp"
#include "interplay/sim/episode.hpp"
#include "interplay/sim/hash.hpp"
#include "interplay/sim/rng.hpp"
#include "interplay/sim/scenario.hpp"
#include "kernels.hpp"

namespace fs = std::filesystem;
using namespace interplay;

namespace {

const fs::path kGolden = fs::path(INTERPLAY_SOURCE_DIR) / "tests" / "learn" / "numerics_golden.txt";

std::uint64_t digest(const void* p, std::size_t n, std::uint64_t h = sim::kFnvOffset) { return sim::fnv1a64(p, n, h); }
template <class T>
std::uint64_t digest(const std::vector<T>& v, std::uint64_t h = sim::kFnvOffset) {
  return digest(v.data(), v.size() * sizeof(T), h);
}
std::string hex(std::uint64_t h) {
  char b[17];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(h));
  return b;
}
std::string file_bytes(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// A scene with five agents, full histories and maps, from a seeded stream.
sim::Observation scene(std::uint64_t seed) {
  sim::Rng rng(seed);
  sim::Observation o;
  auto fill = [&](float* p, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) p[i] = static_cast<float>(rng.uniform(0.5, 20.5));
  };
  fill(o.ego_state.data(), o.ego_state.size());
  fill(o.neighbors_state.data(), o.neighbors_state.size());
  fill(o.ego_map.data(), o.ego_map.size());
  fill(o.neighbors_map.data(), o.neighbors_map.size());
  return o;
}

// The shipped model's planning cycle: 21 candidates x 5 agents x 30 steps.
std::uint64_t planning_cycle(int threads) {
  predictor::NeuralOptions opt;
  opt.threads = threads;
  auto model = predictor::NeuralPredictor::load(fs::path(INTERPLAY_SOURCE_DIR) / "models" / "interplay.ipred", opt);
  sim::PlanBatch plans;
  plans.count = 21;
  sim::Rng rng(5);
  plans.data.resize(static_cast<std::size_t>(plans.count) * 30 * 5);
  for (float& x : plans.data) x = static_cast<float>(rng.uniform(0.0, 10.0));
  const sim::Prediction p = model->predict(scene(4), plans);
  return digest(p.data);
}

// Three gradient steps (dropout on) of a new model on a batch of four from a merge episode: the
// saved model's bytes.
std::uint64_t training_steps(int threads) {
  const auto sc = std::make_shared<const sim::Scenario>(sim::load_scenario(fs::path(INTERPLAY_SOURCE_DIR) / "scenarios" / "merge.yaml"));
  sim::Episode ep(sc);
  ep.reset(4);
  while (!ep.done()) ep.step(sim::rule_based_plan(ep.world()));
  learn::ReplayBuffer buf;
  buf.add(sc, ep.log());
  sim::Rng rng(1);
  const learn::TrainingBatch b = buf.sample(4, rng);
  auto model = predictor::NeuralPredictor::create(true, 21);
  learn::Trainer trainer(*model, learn::OptimParams{}, threads);
  std::vector<double> stats;
  for (int k = 0; k < 3; ++k) {
    const learn::StepStats s = trainer.step(b);
    stats.insert(stats.end(), {s.loss, s.ade, s.fde});
  }
  const fs::path f = fs::temp_directory_path() / ("interplay_numerics_" + std::to_string(threads) + ".ipred");
  model->save(f);
  const std::string bytes = file_bytes(f);
  fs::remove(f);
  return digest(stats, digest(bytes.data(), bytes.size()));
}

// Observations in the driving layout (masks mostly on), a reward of the action: enough to drive
// the attention extractor and every update of SAC and PPO.
class RandomDriving : public learn::rl::Env {
 public:
  learn::rl::Space observation_space() const override {
    learn::rl::Space s;
    s.low.assign(learn::DrivingObs::kSize, -1e3f);
    s.high.assign(learn::DrivingObs::kSize, 1e3f);
    return s;
  }
  learn::rl::Space action_space() const override {
    learn::rl::Space s;
    s.low = {-1.0f, -1.0f};
    s.high = {1.0f, 1.0f};
    return s;
  }
  std::vector<float> reset(std::uint64_t seed) override {
    rng_ = sim::Rng(seed);
    t_ = 0;
    return obs();
  }
  learn::rl::StepResult step(const std::vector<float>& a) override {
    learn::rl::StepResult r;
    r.obs = obs();
    r.reward = -(a[0] - 0.3) * (a[0] - 0.3) - 0.5 * a[1] * a[1];
    r.truncated = ++t_ >= 12;
    return r;
  }

 private:
  std::vector<float> obs() {
    using L = learn::DrivingObs;
    std::vector<float> o(L::kSize);
    for (int i = 0; i < L::kStateMaskOffset; ++i) o[static_cast<std::size_t>(i)] = static_cast<float>(rng_.uniform(-5.0, 5.0));
    for (int i = L::kStateMaskOffset; i < L::kSize; ++i) o[static_cast<std::size_t>(i)] = rng_.uniform() < 0.8 ? 1.0f : 0.0f;
    for (int t = 0; t < L::kHistory; ++t) o[static_cast<std::size_t>(L::kStateMaskOffset + t)] = 1.0f;  // the ego is present
    return o;
  }
  sim::Rng rng_{1};
  int t_ = 0;
};

learn::rl::ExtractorConfig small_extractor() {
  learn::rl::ExtractorConfig e;
  e.kind = learn::rl::ExtractorConfig::Kind::kAttention;
  e.d_model = 16;
  e.heads = 2;
  e.ffn = 16;
  e.hidden = 8;
  return e;
}

// A run's digest: its episode returns, its last update's metrics, deterministic actions, and the
// saved agent's bytes.
std::uint64_t rl_run(learn::rl::Agent& agent, long steps) {
  RandomDriving env;
  const learn::rl::LearnLog log = learn::rl::train(env, agent, steps, 3);
  std::uint64_t h = digest(log.episode_returns);
  for (const auto& [k, v] : log.last_update) {
    h = digest(k.data(), k.size(), h);
    h = digest(&v, sizeof v, h);
  }
  for (std::uint64_t s = 0; s < 4; ++s) h = digest(agent.act(env.reset(100 + s), true), h);
  const fs::path f = fs::temp_directory_path() / "interplay_numerics_agent.pt";
  agent.save(f.string(), true, "numerics");
  const std::string bytes = file_bytes(f);
  fs::remove(f);
  return digest(bytes.data(), bytes.size(), h);
}

std::uint64_t sac_run() {
  RandomDriving env;
  learn::rl::SacConfig c;
  c.hidden = {16, 16};
  c.batch_size = 8;
  c.learning_starts = 10;
  c.buffer_size = 100;
  c.extractor = small_extractor();
  auto agent = learn::rl::make_sac(env.observation_space(), env.action_space(), c, 7);
  return rl_run(*agent, 24);
}

std::uint64_t ppo_run() {
  RandomDriving env;
  learn::rl::PpoConfig c;
  c.hidden = {16, 16};
  c.n_steps = 16;
  c.batch_size = 8;
  c.n_epochs = 2;
  c.extractor = small_extractor();
  auto agent = learn::rl::make_ppo(env.observation_space(), env.action_space(), c, 7);
  return rl_run(*agent, 33);
}

std::map<std::string, std::string> read_golden() {
  std::map<std::string, std::string> g;
  std::ifstream in(kGolden);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    std::string key, value;
    ss >> key >> value;
    g[key] = value;
  }
  return g;
}

}  // namespace

TEST_CASE("one numerics: every kernel set x 1 and 2 threads gives the same bits, and the stored digests") {
  using Work = std::uint64_t (*)(int);
  const std::pair<const char*, Work> work[] = {
      {"planning_cycle", planning_cycle},
      {"training_steps", training_steps},
      {"sac_run", [](int) { return sac_run(); }},
      {"ppo_run", [](int) { return ppo_run(); }},
  };
  const int before = torch::get_num_threads();
  std::map<std::string, std::string> first;  // the first set's and thread count's digests
  std::string first_name;
  for (predictor::KernelSet set : predictor::supported_kernel_sets()) {
    const predictor::kernels::IsaScope scope(set);
    for (int threads : {1, 2}) {
      const std::string name = std::string(predictor::kernel_set_name(set)) + " x" + std::to_string(threads);
      CAPTURE(name);
      torch::set_num_threads(threads);
      for (const auto& [key, f] : work) {
        CAPTURE(std::string(key));
        const std::string d = hex(f(threads));
        if (first.count(key) == 0) {
          first[key] = d;
          first_name = name;
        }
        CAPTURE(first_name);
        CHECK(d == first.at(key));
      }
    }
  }
  torch::set_num_threads(before);
  MESSAGE("kernel sets compared: " << predictor::supported_kernel_sets().size() << " (" << predictor::cpu_model() << ")");

  if (std::getenv("INTERPLAY_UPDATE_NUMERICS")) {
    std::ofstream out(kGolden);
    out << "# The one numerics' digests (FNV-1a 64): the same on every CPU, kernel set and thread count.\n"
           "# Written by INTERPLAY_UPDATE_NUMERICS=1 build/bin/test_learn -tc=\"one numerics*\" (tests/learn/test_numerics.cpp).\n";
    for (const auto& [key, d] : first) out << key << " " << d << "\n";
    MESSAGE("wrote " << kGolden.string());
    return;
  }
  const auto golden = read_golden();
  for (const auto& [key, d] : first) {
    CAPTURE(key);
    REQUIRE_MESSAGE(golden.count(key), kGolden.string() << " has no digest for " << key);
    CHECK_MESSAGE(golden.at(key) == d, "this CPU computes " << d << ", the stored digest is " << golden.at(key));
  }
}
