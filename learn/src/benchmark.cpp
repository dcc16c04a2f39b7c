#include "interplay/learn/benchmark.hpp"

#include <torch/torch.h>

#include <algorithm>
#include <chrono>

#include "interplay/learn/replay_buffer.hpp"
#include "torch_model.hpp"
#include "interplay/sim/ego_driver.hpp"
#include "interplay/sim/scenario.hpp"

namespace interplay::learn {

namespace {

using Clock = std::chrono::steady_clock;

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

double ms(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }

torch::Tensor tensor(const std::vector<float>& v, std::vector<int64_t> shape) {
  return torch::from_blob(const_cast<float*>(v.data()), shape, torch::kFloat);
}

}  // namespace

TrainPerf benchmark_training(const std::vector<std::string>& scenario_files, int threads, int batch, int steps,
                             int reference_steps, std::uint64_t seed) {
  TrainPerf r;
  r.threads = threads;
  r.batch = batch;
  r.steps = steps;
  r.kernels = predictor::kernel_isa();
  ReplayBuffer buffer;
  for (const auto& f : scenario_files) {
    const auto sc = std::make_shared<const sim::Scenario>(sim::load_scenario(f));
    for (std::uint64_t k = 0; k < 2; ++k) {
      sim::Episode ep(sc);
      ep.reset(sim::derive_seed(seed, k));
      while (!ep.done()) ep.step(sim::rule_based_plan(ep.world()));
      buffer.add(sc, ep.log());
    }
  }
  sim::Rng rng(sim::derive_seed(seed, 99));
  auto model = predictor::NeuralPredictor::create(true, seed);
  Trainer trainer(*model, OptimParams{}, threads);
  std::vector<double> sample, total, enc_f, dec_f, loss, dec_b, enc_b, opt;
  for (int k = 0; k < steps + 3; ++k) {
    const auto t0 = Clock::now();
    const TrainingBatch b = buffer.sample(batch, rng);
    const auto t1 = Clock::now();
    StepTiming t;
    trainer.step(b, &t);
    const auto t2 = Clock::now();
    if (k < 3) continue;  // warm-up: allocator, caches
    sample.push_back(ms(t0, t1));
    total.push_back(ms(t1, t2));
    enc_f.push_back(t.encoder_forward);
    dec_f.push_back(t.decoder_forward);
    loss.push_back(t.loss);
    dec_b.push_back(t.decoder_backward);
    enc_b.push_back(t.encoder_backward);
    opt.push_back(t.optimizer);
  }
  r.sample_ms = median(sample);
  r.step_ms = median(total);
  r.step_min_ms = total.empty() ? 0.0 : *std::min_element(total.begin(), total.end());
  r.parts = {median(enc_f), median(dec_f), median(loss), median(dec_b), median(enc_b), median(opt)};
  r.gflops = kReferenceStepFlop * batch / 32.0 / (r.step_ms * 1e6);

  if (reference_steps > 0) {
    // The reference implementation on the same machine: LibTorch's modules (MultiheadAttention,
    // Dropout, the per-step GRUCell loop) and optimizer, the same threads.
    auto reference = predictor::NeuralPredictor::create(true, seed);  // its own tensors (not flattened)
    predictor::PredictorNet& net = predictor::net_of(*reference);
    net->set_fused(false);
    const int before = torch::get_num_threads();
    torch::set_num_threads(threads);
    torch::optim::Adam adam(net->parameters(), torch::optim::AdamOptions(2e-4));
    std::vector<double> ref;
    for (int k = 0; k < reference_steps + 1; ++k) {
      const TrainingBatch b = buffer.sample(batch, rng);
      const int64_t B = b.size;
      const auto t0 = Clock::now();
      net->train();
      adam.zero_grad();
      const torch::Tensor pred = net->forward(tensor(b.ego_state, {B, 11, 5}), tensor(b.neighbors_state, {B, 5, 11, 5}),
                                              tensor(b.ego_map, {B, 3, 51, 4}), tensor(b.neighbors_map, {B, 5, 3, 51, 4}),
                                              tensor(b.plan, {B, 30, 5}));
      const torch::Tensor mask = tensor(b.mask, {B, 5, 30}).unsqueeze(-1);
      const torch::Tensor per = torch::nn::functional::smooth_l1_loss(
          pred, tensor(b.target, {B, 5, 30, 3}), torch::nn::functional::SmoothL1LossFuncOptions().reduction(torch::kNone));
      ((per * mask).sum() / (mask.sum().clamp_min(1.0) * 3.0)).backward();
      torch::nn::utils::clip_grad_norm_(net->parameters(), 5.0);
      adam.step();
      if (k > 0) ref.push_back(ms(t0, Clock::now()));
    }
    torch::set_num_threads(before);
    r.reference_step_ms = median(ref);
    r.reference_steps = reference_steps;
  }
  return r;
}

}  // namespace interplay::learn
