#include "interplay/learn/trainer.hpp"

#include <torch/torch.h>

#include <cmath>

#include "interplay/predictor/torch_model.hpp"

namespace interplay::learn {

using torch::Tensor;

struct Trainer::Impl {
  predictor::NeuralPredictor* model = nullptr;
  OptimParams params;
  std::unique_ptr<torch::optim::Adam> adam;
  long steps = 0;

  static Tensor t(const std::vector<float>& v, std::vector<int64_t> shape) {
    return torch::from_blob(const_cast<float*>(v.data()), shape, torch::kFloat);
  }

  // Forward pass and the masked smooth-L1 loss with the position errors.
  std::pair<Tensor, StepStats> forward(const TrainingBatch& b, bool train) {
    predictor::PredictorNet& net = predictor::net_of(*model);
    if (train) net->train();
    else net->eval();
    const int64_t B = b.size;
    const Tensor pred = net->forward(t(b.ego_state, {B, 11, 5}), t(b.neighbors_state, {B, 5, 11, 5}),
                                     t(b.ego_map, {B, 3, 51, 4}), t(b.neighbors_map, {B, 5, 3, 51, 4}),
                                     t(b.plan, {B, 30, 5}));
    const Tensor target = t(b.target, {B, 5, 30, 3});
    const Tensor mask = t(b.mask, {B, 5, 30});
    const Tensor valid = mask.sum().clamp_min(1.0);
    const Tensor per = torch::nn::functional::smooth_l1_loss(pred, target, torch::nn::functional::SmoothL1LossFuncOptions().reduction(torch::kNone));
    const Tensor loss = (per * mask.unsqueeze(-1)).sum() / (valid * 3.0);
    StepStats s;
    {
      torch::NoGradGuard ng;
      const Tensor dist = (pred.narrow(-1, 0, 2) - target.narrow(-1, 0, 2)).norm(2, -1);  // (B, 5, 30)
      s.ade = ((dist * mask).sum() / valid).item<double>();
      const Tensor last = mask.select(-1, 29);
      s.fde = ((dist.select(-1, 29) * last).sum() / last.sum().clamp_min(1.0)).item<double>();
      s.loss = loss.item<double>();
    }
    return {loss, s};
  }
};

Trainer::Trainer(predictor::NeuralPredictor& model, OptimParams params) : impl_(std::make_unique<Impl>()) {
  impl_->model = &model;
  impl_->params = params;
  impl_->adam = std::make_unique<torch::optim::Adam>(predictor::net_of(model)->parameters(),
                                                     torch::optim::AdamOptions(params.learning_rate));
}

Trainer::~Trainer() = default;
long Trainer::steps() const { return impl_->steps; }

void Trainer::save_state(const std::filesystem::path& file) const {
  torch::serialize::OutputArchive archive;
  impl_->adam->save(archive);
  archive.write("steps", torch::tensor(static_cast<int64_t>(impl_->steps)));
  archive.write("torch_rng", torch::globalContext().defaultGenerator(torch::kCPU).get_state());
  const std::filesystem::path tmp = file.string() + ".tmp";
  archive.save_to(tmp.string());
  std::filesystem::rename(tmp, file);
}

void Trainer::load_state(const std::filesystem::path& file) {
  try {
    torch::serialize::InputArchive archive;
    archive.load_from(file.string());
    impl_->adam->load(archive);
    torch::Tensor steps, rng;
    archive.read("steps", steps);
    archive.read("torch_rng", rng);
    impl_->steps = steps.item<int64_t>();
    at::Generator gen = torch::globalContext().defaultGenerator(torch::kCPU);
    gen.set_state(rng);
  } catch (const c10::Error& e) {
    throw std::runtime_error(file.string() + ": not a readable trainer state (corrupt or from another version): " +
                             std::string(e.what_without_backtrace()).substr(0, 200));
  }
}

StepStats Trainer::step(const TrainingBatch& b) {
  Impl& m = *impl_;
  auto [loss, s] = m.forward(b, true);
  m.adam->zero_grad();
  loss.backward();
  torch::nn::utils::clip_grad_norm_(predictor::net_of(*m.model)->parameters(), m.params.grad_clip_norm);
  // Step decay: lr = lr0 * decay^(steps / every), as PyTorch's StepLR.
  const double lr = m.params.learning_rate * std::pow(m.params.decay, static_cast<double>(m.steps / m.params.decay_every_steps));
  for (auto& g : m.adam->param_groups()) static_cast<torch::optim::AdamOptions&>(g.options()).lr(lr);
  m.adam->step();
  ++m.steps;
  predictor::net_of(*m.model)->eval();
  s.step = m.steps;
  s.learning_rate = lr;
  return s;
}

StepStats Trainer::evaluate(const TrainingBatch& b) {
  torch::NoGradGuard ng;
  StepStats s = impl_->forward(b, false).second;
  s.step = impl_->steps;
  return s;
}

}  // namespace interplay::learn
