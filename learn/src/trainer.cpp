#include "interplay/learn/trainer.hpp"

#include <ATen/Parallel.h>
#include <torch/torch.h>

#include <chrono>
#include <cmath>

#include "kernels.hpp"
#include "threads.hpp"
#include "torch_model.hpp"

namespace interplay::learn {

using torch::Tensor;

namespace {

constexpr double kBeta1 = 0.9, kBeta2 = 0.999, kEps = 1e-8;  // PyTorch's Adam defaults (the paper's)
constexpr int64_t kTrainerFormat = 2;                        // 1: torch::optim::Adam's archive

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point& t) {
  const auto now = Clock::now();
  const double d = std::chrono::duration<double, std::milli>(now - t).count();
  t = now;
  return d;
}

// Σ x² in double over fixed chunks summed in order: the same bits for any thread count.
double sum_of_squares(const Tensor& flat) {
  constexpr int64_t kChunk = 1 << 15;
  const int64_t n = flat.numel(), chunks = (n + kChunk - 1) / kChunk;
  std::vector<double> partial(static_cast<std::size_t>(chunks));
  const float* x = flat.data_ptr<float>();
  at::parallel_for(0, chunks, 1, [&](int64_t c0, int64_t c1) {
    for (int64_t c = c0; c < c1; ++c) {
      double s = 0.0;
      for (int64_t i = c * kChunk; i < std::min(n, (c + 1) * kChunk); ++i) s += static_cast<double>(x[i]) * x[i];
      partial[static_cast<std::size_t>(c)] = s;
    }
  });
  double total = 0.0;
  for (double p : partial) total += p;
  return total;
}

// base^n by squaring, in double: the same bits on every CPU (libm's pow has CPU-specific variants).
double power(double base, long n) {
  double result = 1.0, b = base;
  for (long e = n; e > 0; e >>= 1) {
    if (e & 1) result *= b;
    b *= b;
  }
  return result;
}

// The paper's loss: smooth-L1 (β = 1) over the valid targets' coordinates, mean over them. The
// value is summed in double in order; the gradient is element-wise.
class MaskedSmoothL1 : public torch::autograd::Function<MaskedSmoothL1> {
 public:
  static Tensor forward(torch::autograd::AutogradContext* ctx, Tensor pred, Tensor target, Tensor mask) {
    const Tensor p = pred.contiguous(), t = target.contiguous(), m = mask.contiguous();
    const int64_t rows = m.numel();  // (B, 5, 30) targets of 3 coordinates
    const float *pp = p.data_ptr<float>(), *tp = t.data_ptr<float>(), *mp = m.data_ptr<float>();
    double sum = 0.0, valid = 0.0;
    for (int64_t r = 0; r < rows; ++r) {
      valid += mp[r];
      if (mp[r] == 0.0f) continue;
      for (int c = 0; c < 3; ++c) {
        const double d = std::abs(static_cast<double>(pp[r * 3 + c]) - static_cast<double>(tp[r * 3 + c]));
        sum += mp[r] * (d < 1.0 ? 0.5 * d * d : d - 0.5);
      }
    }
    const double denom = 3.0 * std::max(valid, 1.0);
    ctx->save_for_backward({p, t, m});
    ctx->saved_data["denom"] = denom;
    return torch::tensor(static_cast<float>(sum / denom));
  }
  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx, torch::autograd::variable_list grads) {
    const auto saved = ctx->get_saved_variables();
    const Tensor &p = saved[0], &t = saved[1], &m = saved[2];
    const float scale = static_cast<float>(static_cast<double>(grads[0].item<float>()) / ctx->saved_data["denom"].toDouble());
    Tensor g = torch::empty_like(p);
    const float *pp = p.data_ptr<float>(), *tp = t.data_ptr<float>(), *mp = m.data_ptr<float>();
    float* gp = g.data_ptr<float>();
    for (int64_t r = 0; r < m.numel(); ++r)
      for (int c = 0; c < 3; ++c) {
        const float d = pp[r * 3 + c] - tp[r * 3 + c];
        const float slope = d < -1.0f ? -1.0f : d > 1.0f ? 1.0f : d;
        gp[r * 3 + c] = slope * mp[r] * scale;
      }
    return {g, Tensor(), Tensor()};
  }
};

}  // namespace

struct Trainer::Impl {
  predictor::NeuralPredictor* model = nullptr;
  OptimParams params;
  int threads = 1;
  Tensor flat_param, flat_grad, adam_m, adam_v;
  long steps = 0;

  static Tensor t(const std::vector<float>& v, std::vector<int64_t> shape) {
    return torch::from_blob(const_cast<float*>(v.data()), shape, torch::kFloat);
  }

  // Every parameter becomes a view into one buffer, its gradient a view into another: the clip
  // and Adam are then a handful of vectorised passes instead of a few hundred small ones.
  void flatten() {
    predictor::PredictorNet& net = predictor::net_of(*model);
    int64_t total = 0;
    for (const auto& p : net->parameters()) total += p.numel();
    flat_param = torch::empty({total});
    flat_grad = torch::zeros({total});
    int64_t off = 0;
    torch::NoGradGuard ng;
    for (auto& p : net->parameters()) {
      const int64_t n = p.numel();
      Tensor slot = flat_param.narrow(0, off, n);
      slot.copy_(p.detach().reshape({n}));
      p.set_data(slot.view(p.sizes()));
      p.mutable_grad() = flat_grad.narrow(0, off, n).view(p.sizes());
      off += n;
    }
    adam_m = torch::zeros({total});
    adam_v = torch::zeros({total});
  }

  // Forward pass and the masked smooth-L1 loss with the position errors.
  std::pair<Tensor, StepStats> forward(const TrainingBatch& b, bool train, StepTiming* timing, Clock::time_point& clock) {
    predictor::PredictorNet& net = predictor::net_of(*model);
    if (train) net->train();
    else net->eval();
    const int64_t B = b.size;
    // Absent agents (padded slots) have no targets and influence nothing: left out (skip_absent).
    const bool skip = net->fused();
    const predictor::Encoded e = net->encode(t(b.ego_state, {B, 11, 5}), t(b.neighbors_state, {B, 5, 11, 5}),
                                             t(b.ego_map, {B, 3, 51, 4}), t(b.neighbors_map, {B, 5, 3, 51, 4}), skip);
    if (timing) timing->encoder_forward = ms_since(clock);
    const Tensor plan = t(b.plan, {B, 30, 5});
    // Each agent is decoded up to its last target: later steps carry no loss (exact zeros there).
    Tensor last = torch::zeros({B, 5}, torch::kLong);
    for (int64_t r = 0; r < B * 5; ++r)
      for (int64_t s = 30; s > 0; --s)
        if (b.mask[static_cast<std::size_t>(r * 30 + s - 1)] != 0.0f) {
          last.data_ptr<std::int64_t>()[r] = s;
          break;
        }
    const Tensor pred = skip ? net->decode_fused(e, plan, true, last) : net->decode(e, plan);
    if (timing) {
      timing->decoder_forward = ms_since(clock);
      if (train && e.decoder_init_hidden.requires_grad()) {
        // Fires once the decoder's backward has produced its input gradient.
        e.decoder_init_hidden.register_hook([timing, &clock](const Tensor& g) {
          timing->decoder_backward = ms_since(clock);
          return g;
        });
      }
    }
    const Tensor target = t(b.target, {B, 5, 30, 3});
    const Tensor mask = t(b.mask, {B, 5, 30});
    const Tensor loss = MaskedSmoothL1::apply(pred, target, mask);
    StepStats s;
    {
      // Position errors over the valid future steps (ADE) and at the last one (FDE), in double.
      const Tensor pc = pred.detach().contiguous();
      const float *pp = pc.data_ptr<float>(), *tp = b.target.data(), *mp = b.mask.data();
      double ade = 0.0, fde = 0.0, valid = 0.0, last = 0.0;
      for (std::size_t r = 0; r < b.mask.size(); ++r) {
        if (mp[r] == 0.0f) continue;
        const double dx = static_cast<double>(pp[r * 3]) - tp[r * 3], dy = static_cast<double>(pp[r * 3 + 1]) - tp[r * 3 + 1];
        const double dist = std::sqrt(dx * dx + dy * dy);
        ade += mp[r] * dist;
        valid += mp[r];
        if (r % 30 == 29) {
          fde += mp[r] * dist;
          last += mp[r];
        }
      }
      s.ade = ade / std::max(valid, 1.0);
      s.fde = fde / std::max(last, 1.0);
      s.loss = loss.item<double>();
    }
    if (timing) timing->loss = ms_since(clock);
    return {loss, s};
  }

  // PyTorch's clip_grad_norm_ (coefficient max / (norm + 1e-6), applied when below 1) and Adam,
  // on the kernels (one formula per element on every kernel set).
  void update(double lr) {
    torch::NoGradGuard ng;
    const double norm = std::sqrt(sum_of_squares(flat_grad));
    const double coef = params.grad_clip_norm / (norm + 1e-6);
    float* g = flat_grad.data_ptr<float>();
    const int64_t n = flat_grad.numel();
    if (coef < 1.0) {
      const float c = static_cast<float>(coef);
      at::parallel_for(0, n, 1 << 16, [&](int64_t b, int64_t e) {
        for (int64_t i = b; i < e; ++i) g[i] *= c;
      });
    }
    ++steps;
    predictor::kernels::AdamStep a;
    a.beta1 = static_cast<float>(kBeta1);
    a.beta2 = static_cast<float>(kBeta2);
    a.one_minus_beta1 = static_cast<float>(1.0 - kBeta1);
    a.one_minus_beta2 = static_cast<float>(1.0 - kBeta2);
    a.step = static_cast<float>(lr / (1.0 - power(kBeta1, steps)));
    a.sqrt_bc2 = static_cast<float>(std::sqrt(1.0 - power(kBeta2, steps)));
    a.eps = static_cast<float>(kEps);
    float* p = flat_param.data_ptr<float>();
    float* m = adam_m.data_ptr<float>();
    float* v = adam_v.data_ptr<float>();
    at::parallel_for(0, n, 1 << 16, [&](int64_t b, int64_t e) {
      predictor::kernels::AdamStep part = a;
      part.n = static_cast<long>(e - b);
      part.param = p + b;
      part.grad = g + b;
      part.m = m + b;
      part.v = v + b;
      predictor::kernels::adam(part);
    });
  }
};

Trainer::Trainer(predictor::NeuralPredictor& model, OptimParams params, int threads) : impl_(std::make_unique<Impl>()) {
  impl_->model = &model;
  impl_->params = params;
  impl_->threads = std::max(1, threads);
  impl_->flatten();
}

Trainer::~Trainer() = default;
long Trainer::steps() const { return impl_->steps; }
int Trainer::threads() const { return impl_->threads; }

void Trainer::save_state(const std::filesystem::path& file) const {
  torch::serialize::OutputArchive archive;
  archive.write("format", torch::tensor(kTrainerFormat));
  archive.write("adam_m", impl_->adam_m);
  archive.write("adam_v", impl_->adam_v);
  archive.write("steps", torch::tensor(static_cast<int64_t>(impl_->steps)));
  archive.write("torch_rng", torch::globalContext().defaultGenerator(torch::kCPU).get_state());
  const std::filesystem::path tmp = file.string() + ".tmp";
  archive.save_to(tmp.string());
  std::filesystem::rename(tmp, file);
}

void Trainer::load_state(const std::filesystem::path& file) {
  torch::Tensor format, m, v, steps, rng;
  try {
    torch::serialize::InputArchive archive;
    archive.load_from(file.string());
    if (!archive.try_read("format", format) || format.item<int64_t>() != kTrainerFormat)
      throw std::runtime_error(file.string() + ": a trainer state from another interplay version (format " +
                               std::to_string(format.defined() ? format.item<int64_t>() : 1) + ", this build reads " +
                               std::to_string(kTrainerFormat) + "): start a new run");
    archive.read("adam_m", m);
    archive.read("adam_v", v);
    archive.read("steps", steps);
    archive.read("torch_rng", rng);
  } catch (const c10::Error& e) {
    throw std::runtime_error(file.string() + ": not a readable trainer state (corrupt or from another version): " +
                             std::string(e.what_without_backtrace()).substr(0, 200));
  }
  if (m.sizes() != impl_->adam_m.sizes() || v.sizes() != impl_->adam_v.sizes())
    throw std::runtime_error(file.string() + ": the optimizer state does not fit this model (" + std::to_string(m.numel()) +
                             " moments, the model has " + std::to_string(impl_->adam_m.numel()) + " parameters)");
  impl_->adam_m.copy_(m);
  impl_->adam_v.copy_(v);
  impl_->steps = steps.item<int64_t>();
  at::Generator gen = torch::globalContext().defaultGenerator(torch::kCPU);
  gen.set_state(rng);
}

StepStats Trainer::step(const TrainingBatch& b, StepTiming* timing) {
  Impl& m = *impl_;
  const predictor::IntraOpThreads threads(m.threads);
  auto clock = Clock::now();
  if (timing) *timing = {};
  m.flat_grad.zero_();
  auto [loss, s] = m.forward(b, true, timing, clock);
  loss.backward();
  if (timing) timing->encoder_backward = ms_since(clock);
  // Step decay: lr = lr0 * decay^(steps / every), as PyTorch's StepLR.
  const double lr = m.params.learning_rate * power(m.params.decay, m.steps / m.params.decay_every_steps);
  m.update(lr);
  if (timing) timing->optimizer = ms_since(clock);
  predictor::net_of(*m.model)->eval();
  s.step = m.steps;
  s.learning_rate = lr;
  return s;
}

StepStats Trainer::evaluate(const TrainingBatch& b) {
  const predictor::IntraOpThreads threads(impl_->threads);
  torch::NoGradGuard ng;
  auto clock = Clock::now();
  StepStats s = impl_->forward(b, false, nullptr, clock).second;
  s.step = impl_->steps;
  return s;
}

}  // namespace interplay::learn
