#include "interplay/predictor/benchmark.hpp"

#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <vector>

#include "interplay/predictor/neural.hpp"
#include "torch_model.hpp"

namespace interplay::predictor {

namespace {

using Clock = std::chrono::steady_clock;

template <class F>
double median_ms(int repeats, F&& f) {
  f();  // warm-up (allocator, caches)
  std::vector<double> t;
  for (int i = 0; i < repeats; ++i) {
    const auto t0 = Clock::now();
    f();
    t.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

// A scene in the paper's shapes: every history step, agent and waypoint present (no exact zeros).
sim::Observation random_observation(torch::Generator& gen) {
  sim::Observation o;
  auto fill = [&](float* p, std::size_t n) {
    const torch::Tensor t = torch::rand({static_cast<int64_t>(n)}, gen) * 20.0 + 0.5;
    std::copy(t.data_ptr<float>(), t.data_ptr<float>() + n, p);
  };
  fill(o.ego_state.data(), o.ego_state.size());
  fill(o.neighbors_state.data(), o.neighbors_state.size());
  fill(o.ego_map.data(), o.ego_map.size());
  fill(o.neighbors_map.data(), o.neighbors_map.size());
  return o;
}

}  // namespace

PredictorPerf benchmark_predictor(const std::string& model, int threads, int candidates, int repeats, std::uint64_t seed) {
  PredictorPerf r;
  r.threads = threads;
  r.candidates = candidates;
  NeuralOptions opt;
  opt.threads = threads;
  std::unique_ptr<NeuralPredictor> pred;
  if (model.empty()) pred = NeuralPredictor::create(true, seed, opt);
  else if (model.size() > 5 && model.substr(model.size() - 5) == ".json") pred = NeuralPredictor::from_reference(model, opt);
  else pred = NeuralPredictor::load(model, opt);
  torch::Generator gen = torch::make_generator<torch::CPUGeneratorImpl>(seed);
  const sim::Observation obs = random_observation(gen);
  sim::PlanBatch plans;
  plans.count = candidates;
  plans.data.resize(static_cast<std::size_t>(candidates) * 30 * 5);
  const torch::Tensor pt = torch::rand({candidates * 30 * 5}, gen) * 10.0;
  std::copy(pt.data_ptr<float>(), pt.data_ptr<float>() + pt.numel(), plans.data.begin());

  r.planning_cycle_ms = median_ms(repeats, [&] { (void)pred->predict(obs, plans); });

  // The reference's patterns on the same weights, through the reference's modules.
  PredictorNet& net = net_of(*pred);
  net->set_fused(false);
  auto t = [&](const float* p, std::vector<int64_t> shape) {
    return torch::from_blob(const_cast<float*>(p), shape, torch::kFloat).clone();
  };
  const torch::Tensor ego = t(obs.ego_state.data(), {1, 11, 5}), nb = t(obs.neighbors_state.data(), {1, 5, 11, 5});
  const torch::Tensor em = t(obs.ego_map.data(), {1, 3, 51, 4}), nm = t(obs.neighbors_map.data(), {1, 5, 3, 51, 4});
  const torch::Tensor plan = t(plans.data.data(), {candidates, 30, 5});
  {
    torch::NoGradGuard ng;
    net->eval();
    r.reference_pattern_ms = median_ms(std::max(1, repeats / 4), [&] {
      for (int k = 0; k < candidates; ++k) (void)net->forward(ego, nb, em, nm, plan.narrow(0, k, 1));
    });
    r.batched_forward_ms = median_ms(std::max(1, repeats / 4), [&] {
      (void)net->forward(ego.expand({candidates, 11, 5}), nb.expand({candidates, 5, 11, 5}), em.expand({candidates, 3, 51, 4}),
                         nm.expand({candidates, 5, 3, 51, 4}), plan);
    });
  }
  net->set_fused(true);
  // Useful work of a planning cycle: the scene encoder once (36 % of the reference's 290.8 MFLOP
  // per sample) plus K x 5 agents x 30 GRU steps (hidden GEMM, folded input, decode head).
  const double per_step = 2.0 * (384.0 * 1152.0 + 2.0 * 3.0 * 1152.0 + 384.0 * 64.0 + 64.0 * 3.0);
  r.flop_per_cycle = 0.36 * 290.8e6 + static_cast<double>(candidates) * r.agents * 30.0 * per_step;
  r.planning_cycle_gflops = r.flop_per_cycle / (r.planning_cycle_ms * 1e6);
  return r;
}

}  // namespace interplay::predictor
