// PPO, SAC and TD3 (Stable-Baselines3 1.x semantics, ../shared/RL_BASELINES.md) over LibTorch's
// autograd, with every product, sum and transcendental on the predictor's kernels (fused_layers.hpp):
// a run is the same bits on every CPU and thread count. Observations and actions cross the
// interface as float vectors; the networks see actions of a Box in [-1, 1] (scaled to the Box at
// the boundary).

#include "interplay/learn/rl.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "fused_layers.hpp"
#include "kernels.hpp"
#include "rl_nets.hpp"

namespace interplay::learn::rl {

using detail::Mlp;

// ---------------------------------------------------------------------------------------- nets

namespace detail {

torch::Tensor randn(sim::Rng& rng, std::vector<std::int64_t> shape) {
  std::int64_t n = 1;
  for (std::int64_t s : shape) n *= s;
  std::vector<float> v(static_cast<std::size_t>(n));
  for (float& x : v) x = static_cast<float>(rng.normal());
  return torch::from_blob(v.data(), shape, torch::kFloat32).clone();
}

MlpImpl::MlpImpl(int in, const std::vector<int>& hidden, int out, bool tanh_act) : tanh_activation(tanh_act) {
  int prev = in;
  std::vector<int> sizes = hidden;
  sizes.push_back(out);
  for (std::size_t i = 0; i < sizes.size(); ++i) {
    std::string name = "l";  // appended, not "l" + s: GCC 12 warns falsely (-Wrestrict) on that
    name += std::to_string(i);
    layers.push_back(register_module(name, torch::nn::Linear(prev, sizes[i])));
    prev = sizes[i];
  }
}

torch::Tensor MlpImpl::forward(torch::Tensor x) {
  for (std::size_t i = 0; i < layers.size(); ++i) {
    x = predictor::fused_linear(x, layers[i]->weight, layers[i]->bias);
    if (i + 1 < layers.size()) x = tanh_activation ? predictor::det_tanh(x) : torch::relu(x);
  }
  return x;
}

torch::Tensor uniform(sim::Rng& rng, std::vector<std::int64_t> shape, double bound) {
  std::int64_t n = 1;
  for (std::int64_t s : shape) n *= s;
  std::vector<float> v(static_cast<std::size_t>(n));
  for (float& x : v) x = static_cast<float>(rng.uniform(-bound, bound));
  return torch::from_blob(v.data(), shape, torch::kFloat32).clone();
}

void init_default(Mlp& m, sim::Rng& rng) {
  torch::NoGradGuard no_grad;
  for (auto& l : m->layers) {
    const double bound = 1.0 / std::sqrt(static_cast<double>(l->weight.size(1)));
    l->weight.copy_(uniform(rng, {l->weight.size(0), l->weight.size(1)}, bound));
    l->bias.copy_(uniform(rng, {l->bias.size(0)}, bound));
  }
}

std::vector<double> orthonormal_columns(std::vector<double> a, std::int64_t m, std::int64_t n) {
  // Householder QR of the m x n (m >= n) row-major matrix a, in plain double arithmetic (no LAPACK,
  // whose results follow the BLAS kernels of the CPU): returns Q's n columns (m x n, row-major)
  // with each column's sign fixed by R's diagonal, as torch.nn.init.orthogonal_ does.
  std::vector<std::vector<double>> vs;
  std::vector<double> diag;
  for (std::int64_t j = 0; j < n; ++j) {
    double norm2 = 0.0;
    for (std::int64_t i = j; i < m; ++i) norm2 += a[static_cast<std::size_t>(i * n + j)] * a[static_cast<std::size_t>(i * n + j)];
    const double norm = std::sqrt(norm2);
    const double x0 = a[static_cast<std::size_t>(j * n + j)];
    const double alpha = x0 > 0.0 ? -norm : norm;
    std::vector<double> v(static_cast<std::size_t>(m - j));
    for (std::int64_t i = j; i < m; ++i) v[static_cast<std::size_t>(i - j)] = a[static_cast<std::size_t>(i * n + j)];
    v[0] -= alpha;
    double vnorm2 = 0.0;
    for (double x : v) vnorm2 += x * x;
    if (vnorm2 > 0.0) {
      const double inv = 1.0 / std::sqrt(vnorm2);
      for (double& x : v) x *= inv;
      for (std::int64_t c = j; c < n; ++c) {
        double dot = 0.0;
        for (std::int64_t i = j; i < m; ++i) dot += v[static_cast<std::size_t>(i - j)] * a[static_cast<std::size_t>(i * n + c)];
        for (std::int64_t i = j; i < m; ++i) a[static_cast<std::size_t>(i * n + c)] -= 2.0 * dot * v[static_cast<std::size_t>(i - j)];
      }
    }
    diag.push_back(vnorm2 > 0.0 ? alpha : x0);
    vs.push_back(std::move(v));
  }
  // Q = H_0 ... H_{n-1} applied to the first n columns of the identity.
  std::vector<double> q(static_cast<std::size_t>(m * n), 0.0);
  for (std::int64_t j = 0; j < n; ++j) q[static_cast<std::size_t>(j * n + j)] = 1.0;
  for (std::int64_t j = n - 1; j >= 0; --j) {
    const std::vector<double>& v = vs[static_cast<std::size_t>(j)];
    for (std::int64_t c = 0; c < n; ++c) {
      double dot = 0.0;
      for (std::int64_t i = j; i < m; ++i) dot += v[static_cast<std::size_t>(i - j)] * q[static_cast<std::size_t>(i * n + c)];
      for (std::int64_t i = j; i < m; ++i) q[static_cast<std::size_t>(i * n + c)] -= 2.0 * dot * v[static_cast<std::size_t>(i - j)];
    }
  }
  for (std::int64_t c = 0; c < n; ++c)
    if (diag[static_cast<std::size_t>(c)] < 0.0)
      for (std::int64_t i = 0; i < m; ++i) q[static_cast<std::size_t>(i * n + c)] = -q[static_cast<std::size_t>(i * n + c)];
  return q;
}

void init_orthogonal(Mlp& m, double last_gain, sim::Rng& rng) {
  torch::NoGradGuard no_grad;
  for (std::size_t i = 0; i < m->layers.size(); ++i) {
    auto& l = m->layers[i];
    const double gain = i + 1 < m->layers.size() ? std::sqrt(2.0) : last_gain;
    const std::int64_t rows = l->weight.size(0), cols = l->weight.size(1);
    // As torch.nn.init.orthogonal_: QR of a Gaussian (rows >= cols, else its transpose), signs
    // fixed by R's diagonal.
    const bool tall = rows >= cols;
    const std::int64_t qm = tall ? rows : cols, qn = tall ? cols : rows;
    std::vector<double> a(static_cast<std::size_t>(qm * qn));
    for (double& x : a) x = static_cast<double>(static_cast<float>(rng.normal()));  // the float draws torch's init sees
    const std::vector<double> q = orthonormal_columns(std::move(a), qm, qn);
    float* w = l->weight.data_ptr<float>();
    for (std::int64_t r = 0; r < rows; ++r)
      for (std::int64_t c = 0; c < cols; ++c)
        w[r * cols + c] = static_cast<float>((tall ? q[static_cast<std::size_t>(r * qn + c)] : q[static_cast<std::size_t>(c * qn + r)]) * gain);
    l->bias.zero_();
  }
}

torch::Tensor gaussian_log_prob(const torch::Tensor& x, const torch::Tensor& mean, const torch::Tensor& log_std) {
  constexpr double kHalfLog2Pi = 0.91893853320467274178;  // log(2 pi) / 2
  const torch::Tensor z = (x - mean) * predictor::det_exp(-log_std);
  return predictor::det_sum_last(-0.5 * z * z - log_std - kHalfLog2Pi);
}

torch::Tensor tanh_log_det(const torch::Tensor& u) {
  constexpr double kLog2 = 0.69314718055994530942;
  return predictor::det_sum_last(2.0 * (kLog2 - u - predictor::det_softplus(-2.0 * u)));
}

torch::Tensor squashed_log_prob(const torch::Tensor& u, const torch::Tensor& mean, const torch::Tensor& log_std) {
  return gaussian_log_prob(u, mean, log_std) - tanh_log_det(u);
}

void polyak(torch::nn::Module& target, const torch::nn::Module& source, double tau) {
  torch::NoGradGuard no_grad;
  const auto t = target.parameters();
  const auto s = source.parameters();
  if (t.size() != s.size()) throw std::logic_error("polyak: modules of different structure");
  const float keep = static_cast<float>(1.0 - tau), take = static_cast<float>(tau);
  for (std::size_t i = 0; i < t.size(); ++i) {
    const torch::Tensor sc = s[i].contiguous();
    float* tp = t[i].data_ptr<float>();
    const float* sp = sc.data_ptr<float>();
    for (std::int64_t j = 0; j < t[i].numel(); ++j) tp[j] = tp[j] * keep + sp[j] * take;
  }
}

std::vector<torch::Tensor> parameters_of(std::initializer_list<const torch::nn::Module*> modules) {
  std::vector<torch::Tensor> out;
  for (const torch::nn::Module* m : modules)
    for (const torch::Tensor& p : m->parameters()) out.push_back(p);
  return out;
}

}  // namespace detail

// ---------------------------------------------------------------------------------------- GAE

Gae compute_gae(const std::vector<double>& rewards, const std::vector<double>& values, const std::vector<double>& next_values,
                const std::vector<char>& terminated, const std::vector<char>& episode_end, double gamma, double lambda) {
  const std::size_t n = rewards.size();
  if (values.size() != n || next_values.size() != n || terminated.size() != n || episode_end.size() != n)
    throw std::invalid_argument("compute_gae: inputs of different lengths");
  Gae g;
  g.advantages.assign(n, 0.0);
  g.returns.assign(n, 0.0);
  double next_adv = 0.0;
  for (std::size_t k = n; k-- > 0;) {
    const double delta = rewards[k] + gamma * (terminated[k] ? 0.0 : next_values[k]) - values[k];
    next_adv = delta + gamma * lambda * (episode_end[k] ? 0.0 : next_adv);
    g.advantages[k] = next_adv;
    g.returns[k] = next_adv + values[k];
  }
  return g;
}

// ---------------------------------------------------------------------------------------- shared

namespace {

torch::Tensor row(const std::vector<float>& v) {
  return torch::from_blob(const_cast<float*>(v.data()), {1, static_cast<std::int64_t>(v.size())}, torch::kFloat32).clone();
}

std::vector<float> to_vector(const torch::Tensor& t) {
  const torch::Tensor c = t.contiguous().to(torch::kFloat32);
  return std::vector<float>(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
}

void check_box(const Space& act, const char* algo) {
  if (act.discrete || act.low.empty() || act.low.size() != act.high.size())
    throw std::invalid_argument(std::string(algo) + " needs a continuous (Box) action space");
}

// [-1, 1] <-> the Box.
std::vector<float> to_box(const Space& s, const std::vector<float>& a) {
  std::vector<float> out(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    const float u = std::clamp(a[i], -1.0f, 1.0f);
    out[i] = s.low[i] + 0.5f * (u + 1.0f) * (s.high[i] - s.low[i]);
  }
  return out;
}
std::vector<float> from_box(const Space& s, const std::vector<float>& a) {
  std::vector<float> out(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) out[i] = 2.0f * (a[i] - s.low[i]) / (s.high[i] - s.low[i]) - 1.0f;
  return out;
}

torch::Tensor floats(const std::vector<float>& v) {
  return torch::from_blob(const_cast<float*>(v.data()), {static_cast<std::int64_t>(v.size())}, torch::kFloat32).clone();
}
std::vector<float> floats_of(const torch::Tensor& t) { return to_vector(t.to(torch::kFloat32)); }
torch::Tensor int64s(const std::vector<std::int64_t>& v) {
  return torch::from_blob(const_cast<std::int64_t*>(v.data()), {static_cast<std::int64_t>(v.size())}, torch::kInt64).clone();
}
std::vector<std::int64_t> int64s_of(const torch::Tensor& t) {
  const torch::Tensor c = t.contiguous().to(torch::kInt64);
  return std::vector<std::int64_t>(c.data_ptr<std::int64_t>(), c.data_ptr<std::int64_t>() + c.numel());
}

using torch::serialize::InputArchive;
using torch::serialize::OutputArchive;

// A fresh tensor per key: InputArchive::read into a defined tensor set_()s its storage, keeping
// the old dtype (an int64 read into a float tensor comes back as reinterpreted bits).
torch::Tensor read_tensor(InputArchive& ar, const std::string& key) {
  torch::Tensor t;
  ar.read(key, t);
  return t;
}

// mean((a - b)^2), on the kernels' ordered mean.
torch::Tensor mse(const torch::Tensor& a, const torch::Tensor& b) {
  const torch::Tensor d = a - b;
  return predictor::det_mean(d * d);
}

// Uniform replay memory (obs, action in [-1, 1], reward, next obs, terminated).
class Replay {
 public:
  Replay(int obs_dim, int act_dim, long capacity) : od_(obs_dim), ad_(act_dim), cap_(capacity) {}
  void add(const std::vector<float>& o, const std::vector<float>& a, double r, const std::vector<float>& o2, bool terminated) {
    if (static_cast<long>(rew_.size()) < cap_) {
      obs_.insert(obs_.end(), o.begin(), o.end());
      next_.insert(next_.end(), o2.begin(), o2.end());
      act_.insert(act_.end(), a.begin(), a.end());
      rew_.push_back(static_cast<float>(r));
      term_.push_back(terminated ? 1.0f : 0.0f);
    } else {  // ring
      const std::size_t i = static_cast<std::size_t>(pos_);
      std::copy(o.begin(), o.end(), obs_.begin() + static_cast<long>(i) * od_);
      std::copy(o2.begin(), o2.end(), next_.begin() + static_cast<long>(i) * od_);
      std::copy(a.begin(), a.end(), act_.begin() + static_cast<long>(i) * ad_);
      rew_[i] = static_cast<float>(r);
      term_[i] = terminated ? 1.0f : 0.0f;
    }
    pos_ = (pos_ + 1) % cap_;
  }
  long size() const { return static_cast<long>(rew_.size()); }
  struct Batch {
    torch::Tensor obs, act, rew, next, term;
  };
  Batch sample(int n, sim::Rng& rng) const {
    std::vector<float> o(static_cast<std::size_t>(n * od_)), o2(o.size()), a(static_cast<std::size_t>(n * ad_)), r(static_cast<std::size_t>(n)),
        d(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) {
      const std::size_t i = static_cast<std::size_t>(rng.below(static_cast<std::uint64_t>(size())));
      std::copy_n(obs_.begin() + static_cast<long>(i) * od_, od_, o.begin() + k * od_);
      std::copy_n(next_.begin() + static_cast<long>(i) * od_, od_, o2.begin() + k * od_);
      std::copy_n(act_.begin() + static_cast<long>(i) * ad_, ad_, a.begin() + k * ad_);
      r[static_cast<std::size_t>(k)] = rew_[i];
      d[static_cast<std::size_t>(k)] = term_[i];
    }
    const auto t = [](std::vector<float>& v, std::vector<std::int64_t> shape) { return torch::from_blob(v.data(), shape, torch::kFloat32).clone(); };
    return {t(o, {n, od_}), t(a, {n, ad_}), t(r, {n, 1}), t(o2, {n, od_}), t(d, {n, 1})};
  }
  void save(OutputArchive& ar) const {
    ar.write("replay_obs", floats(obs_));
    ar.write("replay_next", floats(next_));
    ar.write("replay_act", floats(act_));
    ar.write("replay_rew", floats(rew_));
    ar.write("replay_term", floats(term_));
    ar.write("replay_pos", int64s({pos_}));
  }
  void load(InputArchive& ar) {
    rew_ = floats_of(read_tensor(ar, "replay_rew"));
    term_ = floats_of(read_tensor(ar, "replay_term"));
    obs_ = floats_of(read_tensor(ar, "replay_obs"));
    next_ = floats_of(read_tensor(ar, "replay_next"));
    act_ = floats_of(read_tensor(ar, "replay_act"));
    pos_ = static_cast<long>(int64s_of(read_tensor(ar, "replay_pos")).at(0));
    const std::size_t n = rew_.size();
    if (static_cast<long>(n) > cap_ || term_.size() != n || obs_.size() != n * static_cast<std::size_t>(od_) ||
        next_.size() != obs_.size() || act_.size() != n * static_cast<std::size_t>(ad_) || pos_ < 0 || pos_ >= std::max(cap_, 1L))
      throw std::runtime_error("the replay buffer does not fit this agent's spaces and capacity");
  }

 private:
  int od_, ad_;
  long cap_, pos_ = 0;
  std::vector<float> obs_, next_, act_, rew_, term_;
};

// PyTorch's Adam (β = 0.9 / 0.999) over a list of parameters, on the kernels' Adam: the same bits on
// every CPU (torch::optim::Adam's vectorised passes round differently at their tails and per CPU).
// A parameter without a gradient is skipped, as PyTorch skips it.
class Adam {
 public:
  Adam(std::vector<torch::Tensor> params, double lr, double eps = 1e-8) : params_(std::move(params)), lr_(lr), eps_(eps) {
    for (const auto& p : params_) {
      m_.push_back(torch::zeros_like(p));
      v_.push_back(torch::zeros_like(p));
    }
  }
  void zero_grad() {
    for (auto& p : params_)
      if (p.grad().defined()) p.mutable_grad() = torch::Tensor();
  }
  void step() {
    torch::NoGradGuard no_grad;
    ++steps_;
    predictor::kernels::AdamStep a;
    a.beta1 = 0.9f;
    a.beta2 = 0.999f;
    a.one_minus_beta1 = static_cast<float>(1.0 - 0.9);
    a.one_minus_beta2 = static_cast<float>(1.0 - 0.999);
    a.step = static_cast<float>(lr_ / (1.0 - power(0.9, steps_)));
    a.sqrt_bc2 = static_cast<float>(std::sqrt(1.0 - power(0.999, steps_)));
    a.eps = static_cast<float>(eps_);
    for (std::size_t i = 0; i < params_.size(); ++i) {
      torch::Tensor& p = params_[i];
      if (!p.grad().defined()) continue;
      const torch::Tensor g = p.grad().contiguous();
      a.n = static_cast<long>(p.numel());
      a.param = p.data_ptr<float>();
      a.grad = g.data_ptr<float>();
      a.m = m_[i].data_ptr<float>();
      a.v = v_[i].data_ptr<float>();
      predictor::kernels::adam(a);
    }
  }
  void save(OutputArchive& ar, const std::string& key) const {
    OutputArchive o;
    o.write("steps", int64s({steps_}));
    for (std::size_t i = 0; i < m_.size(); ++i) {
      o.write("m" + std::to_string(i), m_[i]);
      o.write("v" + std::to_string(i), v_[i]);
    }
    ar.write(key, o);
  }
  void load(InputArchive& ar, const std::string& key) {
    InputArchive o;
    ar.read(key, o);
    torch::Tensor steps;
    if (!o.try_read("steps", steps))
      throw std::runtime_error("the optimizer state is from an earlier interplay version (torch::optim::Adam's): start a new run");
    steps_ = static_cast<long>(int64s_of(steps).at(0));
    for (std::size_t i = 0; i < m_.size(); ++i) {
      const torch::Tensor m = read_tensor(o, "m" + std::to_string(i)), v = read_tensor(o, "v" + std::to_string(i));
      if (m.sizes() != m_[i].sizes() || v.sizes() != v_[i].sizes() || m.scalar_type() != torch::kFloat32 || v.scalar_type() != torch::kFloat32)
        throw std::runtime_error("the optimizer state does not fit this agent's networks");
      m_[i].copy_(m);
      v_[i].copy_(v);
    }
  }
  const std::vector<torch::Tensor>& params() const { return params_; }

 private:
  // base^n by squaring (libm's pow has CPU-specific variants).
  static double power(double base, long n) {
    double r = 1.0, b = base;
    for (long e = n; e > 0; e >>= 1) {
      if (e & 1) r *= b;
      b *= b;
    }
    return r;
  }
  std::vector<torch::Tensor> params_, m_, v_;
  double lr_, eps_;
  long steps_ = 0;
};

// PyTorch's clip_grad_norm_: scales every gradient by max / (norm + 1e-6) where that is below 1;
// the norm summed in double, parameter by parameter in order.
void clip_grad_norm(const std::vector<torch::Tensor>& params, double max_norm) {
  double total = 0.0;
  for (const auto& p : params) {
    if (!p.grad().defined()) continue;
    const torch::Tensor g = p.grad().contiguous();
    const float* gp = g.data_ptr<float>();
    for (std::int64_t i = 0; i < g.numel(); ++i) total += static_cast<double>(gp[i]) * gp[i];
  }
  const double coef = max_norm / (std::sqrt(total) + 1e-6);
  if (coef >= 1.0) return;
  const float c = static_cast<float>(coef);
  for (const auto& p : params) {
    if (!p.grad().defined()) continue;
    torch::Tensor g = p.mutable_grad();
    float* gp = g.data_ptr<float>();
    for (std::int64_t i = 0; i < g.numel(); ++i) gp[i] *= c;
  }
}

constexpr const char* kAgentFormat = "interplay-rl-agent-1";

// What every agent keeps in its archive: the networks (under one root module), its random stream
// and counters; subclasses add optimisers and what they collected.
class Saved : public Agent {
 public:
  explicit Saved(std::uint64_t seed) : rng_(seed), root_(std::make_shared<torch::nn::Module>("agent")) {}

  void save(const std::string& file, bool memory, const std::string& meta) override {
    OutputArchive ar;
    ar.write("format", c10::IValue(std::string(kAgentFormat)));
    ar.write("algo", c10::IValue(name()));
    ar.write("meta", c10::IValue(meta));
    OutputArchive nets;
    root_->save(nets);
    ar.write("nets", nets);
    const std::uint64_t* st = rng_.state();
    ar.write("rng", int64s({static_cast<std::int64_t>(st[0]), static_cast<std::int64_t>(st[1]), static_cast<std::int64_t>(st[2]),
                            static_cast<std::int64_t>(st[3])}));
    ar.write("counters", int64s(counters()));
    ar.write("memory", int64s({memory ? 1 : 0}));
    save_extra(ar, memory);
    const std::string tmp = file + ".tmp";
    ar.save_to(tmp);
    if (std::rename(tmp.c_str(), file.c_str()) != 0) throw std::runtime_error(file + ": cannot write the agent");
  }

  void load(const std::string& file) override {
    if (!std::ifstream(file)) throw std::runtime_error(file + ": cannot open the agent (no such file)");
    try {
      InputArchive ar;
      ar.load_from(file);
      c10::IValue format, algo;
      ar.read("format", format);
      if (!format.isString() || format.toStringRef() != kAgentFormat) throw std::runtime_error("not an interplay RL agent archive");
      ar.read("algo", algo);
      if (!algo.isString() || algo.toStringRef() != name())
        throw std::runtime_error("an agent of " + (algo.isString() ? algo.toStringRef() : std::string("?")) + ", not " + name());
      // LibTorch's Module::load takes tensors of any shape: compare against ours.
      std::vector<std::vector<std::int64_t>> shapes;
      for (const auto& p : root_->named_parameters()) shapes.push_back(p.value().sizes().vec());
      InputArchive nets;
      ar.read("nets", nets);
      root_->load(nets);
      std::size_t i = 0;
      for (const auto& p : root_->named_parameters())
        if (i >= shapes.size() || p.value().sizes().vec() != shapes[i++])
          throw std::runtime_error("network " + p.key() + " has another shape (another configuration?)");
      const auto st = int64s_of(read_tensor(ar, "rng"));
      if (st.size() != 4) throw std::runtime_error("bad random state");
      const std::uint64_t s4[4] = {static_cast<std::uint64_t>(st[0]), static_cast<std::uint64_t>(st[1]), static_cast<std::uint64_t>(st[2]),
                                   static_cast<std::uint64_t>(st[3])};
      rng_.set_state(s4);
      set_counters(int64s_of(read_tensor(ar, "counters")));
      load_extra(ar, int64s_of(read_tensor(ar, "memory")).at(0) != 0);
    } catch (const c10::Error& e) {
      throw std::runtime_error(file + ": not a readable agent archive: " + std::string(e.what_without_backtrace()));
    } catch (const std::runtime_error& e) {
      const std::string what = e.what();
      if (what.rfind(file, 0) == 0) throw;
      throw std::runtime_error(file + ": " + what);
    }
  }

 protected:
  template <class M>
  M reg(const std::string& key, M m) {
    return root_->register_module(key, m);
  }
  virtual std::vector<std::int64_t> counters() const = 0;
  virtual void set_counters(const std::vector<std::int64_t>& c) = 0;
  virtual void save_extra(OutputArchive& ar, bool memory) = 0;
  virtual void load_extra(InputArchive& ar, bool memory) = 0;

  static void save_opt(OutputArchive& ar, const std::string& key, const Adam& opt) { opt.save(ar, key); }
  static void load_opt(InputArchive& ar, const std::string& key, Adam& opt) { opt.load(ar, key); }

  sim::Rng rng_;
  std::shared_ptr<torch::nn::Module> root_;
};

}  // namespace

// ---------------------------------------------------------------------------------------- SAC

namespace {

// SAC and TD3 share the off-policy driver: uniform random actions before learning_starts, then
// the policy; every transition into the replay buffer; gradient_steps updates every train_freq
// steps once past learning_starts (SB3's schedule).
class OffPolicy : public Saved {
 public:
  OffPolicy(const Space& obs, const Space& act, long buffer, long learning_starts, int train_freq, int gradient_steps,
            std::uint64_t seed, const char* algo)
      : Saved(seed), act_space_(act), od_(obs.dim()), ad_(act.dim()), replay_(od_, ad_, buffer), learning_starts_(learning_starts),
        train_freq_(train_freq), gradient_steps_(gradient_steps) {
    check_box(act, algo);
  }
  long updates() const override { return updates_; }

  std::vector<float> act(const std::vector<float>& obs, bool deterministic) override {
    if (!deterministic && steps_ < learning_starts_) {
      std::vector<float> a(static_cast<std::size_t>(ad_));
      for (float& x : a) x = static_cast<float>(rng_.uniform(-1.0, 1.0));
      return to_box(act_space_, a);
    }
    torch::NoGradGuard no_grad;
    return to_box(act_space_, policy(row(obs), deterministic));
  }

  Metrics observe(const std::vector<float>& obs, const std::vector<float>& action, const StepResult& r) override {
    replay_.add(obs, from_box(act_space_, action), r.reward, r.obs, r.terminated);
    ++steps_;
    Metrics m;
    if (steps_ > learning_starts_ && steps_ % train_freq_ == 0)
      for (int k = 0; k < gradient_steps_; ++k) {
        m = update();
        ++updates_;
      }
    return m;
  }

 protected:
  /// The policy's action in [-1, 1] for one observation row (no grad).
  virtual std::vector<float> policy(const torch::Tensor& obs, bool deterministic) = 0;
  virtual Metrics update() = 0;

  std::vector<std::int64_t> counters() const override { return {steps_, updates_}; }
  void set_counters(const std::vector<std::int64_t>& c) override {
    if (c.size() < 2) throw std::runtime_error("bad counters");
    steps_ = static_cast<long>(c[0]);
    updates_ = static_cast<long>(c[1]);
  }
  void save_memory(OutputArchive& ar, bool memory) const {
    if (memory) replay_.save(ar);
  }
  void load_memory(InputArchive& ar, bool memory) {
    if (memory) replay_.load(ar);
  }
  /// The actor, the twin critics, then their extractors, in this order from the agent's stream
  /// (the order fixes a seed's initial weights).
  void init_actor_critic(Mlp& actor, detail::ExtractorImpl& actor_ext, struct Critics& critic);

  Space act_space_;
  int od_, ad_;
  Replay replay_;
  long learning_starts_;
  int train_freq_, gradient_steps_;
  long steps_ = 0, updates_ = 0;
};

// A critic pair over one extractor: Q1(feat(s), a), Q2(feat(s), a), registered under `key`.
struct Critics {
  detail::Extractor ext{nullptr};
  Mlp q1{nullptr}, q2{nullptr};

  Critics() = default;
  Critics(torch::nn::Module& root, const std::string& key, const ExtractorConfig& c, int obs_dim, int act_dim, const std::vector<int>& hidden) {
    ext = root.register_module(key + "_extractor", detail::Extractor(c, obs_dim));
    q1 = root.register_module(key + "_q1", Mlp(ext->out_dim + act_dim, hidden, 1, false));
    q2 = root.register_module(key + "_q2", Mlp(ext->out_dim + act_dim, hidden, 1, false));
  }
  std::vector<torch::Tensor> parameters() const { return detail::parameters_of({ext.get(), q1.get(), q2.get()}); }
  /// this <- tau source + (1 - tau) this.
  void follow(const Critics& source, double tau) {
    detail::polyak(*ext, *source.ext, tau);
    detail::polyak(*q1, *source.q1, tau);
    detail::polyak(*q2, *source.q2, tau);
  }
  static torch::Tensor q(Mlp& net, const torch::Tensor& feat, const torch::Tensor& a) { return net->forward(torch::cat({feat, a}, 1)); }
};

void OffPolicy::init_actor_critic(Mlp& actor, detail::ExtractorImpl& actor_ext, Critics& critic) {
  detail::init_default(actor, rng_);
  detail::init_default(critic.q1, rng_);
  detail::init_default(critic.q2, rng_);
  detail::init_linear_default(actor_ext, rng_);
  detail::init_linear_default(*critic.ext, rng_);
}

class Sac final : public OffPolicy {
 public:
  Sac(const Space& obs, const Space& act, const SacConfig& c, std::uint64_t seed)
      : OffPolicy(obs, act, c.buffer_size, c.learning_starts, c.train_freq, c.gradient_steps, seed, "SAC"), c_(c) {
    actor_ext_ = reg("actor_extractor", detail::Extractor(c.extractor, od_));
    actor_ = reg("actor", Mlp(actor_ext_->out_dim, c.hidden, 2 * ad_, false));
    critic_ = make_critics("critic");
    target_ = make_critics("critic_target");
    log_alpha_ = root_->register_parameter("log_alpha", torch::full({1}, std::log(c.init_entropy_coef), torch::kFloat32));
    init_actor_critic(actor_, *actor_ext_, critic_);
    copy_targets(1.0);
    actor_opt_ = std::make_unique<Adam>(detail::parameters_of({actor_ext_.get(), actor_.get()}), c.learning_rate);
    critic_opt_ = std::make_unique<Adam>(critic_.parameters(), c.learning_rate);
    alpha_opt_ = std::make_unique<Adam>(std::vector<torch::Tensor>{log_alpha_}, c.learning_rate);
    target_entropy_ = c.target_entropy != 0.0 ? c.target_entropy : -static_cast<double>(ad_);
  }

  std::string name() const override { return "sac"; }

 private:
  Critics make_critics(const std::string& key) { return Critics(*root_, key, c_.extractor, od_, ad_, c_.hidden); }
  void copy_targets(double tau) { target_.follow(critic_, tau); }

  std::vector<float> policy(const torch::Tensor& obs, bool deterministic) override {
    const auto [mean, log_std] = head(obs);
    const torch::Tensor u = deterministic ? mean : mean + predictor::det_exp(log_std) * detail::randn(rng_, {1, ad_});
    return to_vector(predictor::det_tanh(u));
  }

  std::pair<torch::Tensor, torch::Tensor> head(const torch::Tensor& obs) {
    const torch::Tensor out = actor_->forward(actor_ext_->forward(obs));
    return {out.slice(1, 0, ad_), torch::clamp(out.slice(1, ad_, 2 * ad_), -20.0, 2.0)};
  }
  static torch::Tensor q(Mlp& net, const torch::Tensor& feat, const torch::Tensor& a) { return Critics::q(net, feat, a); }

  Metrics update() override {
    const Replay::Batch b = replay_.sample(c_.batch_size, rng_);
    // The current policy's actions and log-probabilities (reparameterised).
    const auto [mean, log_std] = head(b.obs);
    const torch::Tensor u = mean + predictor::det_exp(log_std) * detail::randn(rng_, {c_.batch_size, ad_});
    const torch::Tensor a_pi = predictor::det_tanh(u);
    const torch::Tensor logp = detail::squashed_log_prob(u, mean, log_std).unsqueeze(1);
    // Temperature first, as SB3 does: mean(-log α (log π + H)) = -log α mean(log π + H), the
    // form whose gradient is no broadcast sum.
    const torch::Tensor alpha_loss = -(log_alpha_.squeeze(0) * predictor::det_mean((logp + target_entropy_).detach()));
    alpha_opt_->zero_grad();
    alpha_loss.backward();
    alpha_opt_->step();
    const torch::Tensor alpha = predictor::det_exp(log_alpha_.detach());
    // Critics: soft Bellman target, masked by termination only.
    torch::Tensor target;
    {
      torch::NoGradGuard no_grad;
      const auto [m2, ls2] = head(b.next);
      const torch::Tensor u2 = m2 + predictor::det_exp(ls2) * detail::randn(rng_, {c_.batch_size, ad_});
      const torch::Tensor a2 = predictor::det_tanh(u2);
      const torch::Tensor logp2 = detail::squashed_log_prob(u2, m2, ls2).unsqueeze(1);
      const torch::Tensor f2 = target_.ext->forward(b.next);
      const torch::Tensor q_next = torch::min(q(target_.q1, f2, a2), q(target_.q2, f2, a2)) - alpha * logp2;
      target = b.rew + (1.0 - b.term) * c_.gamma * q_next;
    }
    const torch::Tensor f = critic_.ext->forward(b.obs);
    const torch::Tensor critic_loss = 0.5 * (mse(q(critic_.q1, f, b.act), target) + mse(q(critic_.q2, f, b.act), target));
    critic_opt_->zero_grad();
    critic_loss.backward();
    critic_opt_->step();
    // Actor: maximise min Q - alpha log pi. The critic's features carry no gradient to the actor
    // (its extractor is the critic's), so they are computed without one.
    torch::Tensor f_pi;
    {
      torch::NoGradGuard no_grad;
      f_pi = critic_.ext->forward(b.obs);
    }
    const torch::Tensor actor_loss = predictor::det_mean(alpha * logp - torch::min(q(critic_.q1, f_pi, a_pi), q(critic_.q2, f_pi, a_pi)));
    actor_opt_->zero_grad();
    actor_loss.backward();
    actor_opt_->step();
    copy_targets(c_.tau);
    return {{"actor_loss", actor_loss.item<double>()}, {"critic_loss", critic_loss.item<double>()},
            {"entropy_coef", alpha.item<double>()}, {"entropy_coef_loss", alpha_loss.item<double>()}};
  }

  void save_extra(OutputArchive& ar, bool memory) override {
    if (!memory) return;
    save_opt(ar, "actor_opt", *actor_opt_);
    save_opt(ar, "critic_opt", *critic_opt_);
    save_opt(ar, "alpha_opt", *alpha_opt_);
    save_memory(ar, memory);
  }
  void load_extra(InputArchive& ar, bool memory) override {
    if (!memory) return;
    load_opt(ar, "actor_opt", *actor_opt_);
    load_opt(ar, "critic_opt", *critic_opt_);
    load_opt(ar, "alpha_opt", *alpha_opt_);
    load_memory(ar, memory);
  }

  SacConfig c_;
  detail::Extractor actor_ext_{nullptr};
  Mlp actor_{nullptr};
  Critics critic_, target_;
  torch::Tensor log_alpha_;
  std::unique_ptr<Adam> actor_opt_, critic_opt_, alpha_opt_;
  double target_entropy_ = -1.0;
};

// ---------------------------------------------------------------------------------------- TD3

class Td3 final : public OffPolicy {
 public:
  Td3(const Space& obs, const Space& act, const Td3Config& c, std::uint64_t seed)
      : OffPolicy(obs, act, c.buffer_size, c.learning_starts, c.train_freq, c.gradient_steps, seed, "TD3"), c_(c) {
    actor_ext_ = reg("actor_extractor", detail::Extractor(c.extractor, od_));
    actor_ = reg("actor", Mlp(actor_ext_->out_dim, c.hidden, ad_, false));
    actor_ext_t_ = reg("actor_target_extractor", detail::Extractor(c.extractor, od_));
    actor_t_ = reg("actor_target", Mlp(actor_ext_->out_dim, c.hidden, ad_, false));
    critic_ = make_critics("critic");
    target_ = make_critics("critic_target");
    init_actor_critic(actor_, *actor_ext_, critic_);
    copy_targets(1.0);
    actor_opt_ = std::make_unique<Adam>(detail::parameters_of({actor_ext_.get(), actor_.get()}), c.learning_rate);
    critic_opt_ = std::make_unique<Adam>(critic_.parameters(), c.learning_rate);
  }

  std::string name() const override { return "td3"; }

 private:
  Critics make_critics(const std::string& key) { return Critics(*root_, key, c_.extractor, od_, ad_, c_.hidden); }
  void copy_targets(double tau) {
    target_.follow(critic_, tau);
    detail::polyak(*actor_ext_t_, *actor_ext_, tau);
    detail::polyak(*actor_t_, *actor_, tau);
  }

  torch::Tensor pi(const torch::Tensor& obs) { return predictor::det_tanh(actor_->forward(actor_ext_->forward(obs))); }

  std::vector<float> policy(const torch::Tensor& obs, bool deterministic) override {
    std::vector<float> a = to_vector(pi(obs));
    if (!deterministic && c_.exploration_noise > 0.0)
      for (float& x : a) x = std::clamp(x + static_cast<float>(c_.exploration_noise * rng_.normal()), -1.0f, 1.0f);
    return a;
  }

  static torch::Tensor q(Mlp& net, const torch::Tensor& feat, const torch::Tensor& a) { return Critics::q(net, feat, a); }

  Metrics update() override {
    const Replay::Batch b = replay_.sample(c_.batch_size, rng_);
    torch::Tensor target;
    {
      torch::NoGradGuard no_grad;
      // Target policy smoothing: clipped Gaussian noise on the target actor's action.
      const torch::Tensor noise =
          torch::clamp(detail::randn(rng_, {c_.batch_size, ad_}) * c_.target_policy_noise, -c_.target_noise_clip, c_.target_noise_clip);
      const torch::Tensor a2 = torch::clamp(predictor::det_tanh(actor_t_->forward(actor_ext_t_->forward(b.next))) + noise, -1.0, 1.0);
      const torch::Tensor f2 = target_.ext->forward(b.next);
      target = b.rew + (1.0 - b.term) * c_.gamma * torch::min(q(target_.q1, f2, a2), q(target_.q2, f2, a2));
    }
    const torch::Tensor f = critic_.ext->forward(b.obs);
    const torch::Tensor critic_loss = mse(q(critic_.q1, f, b.act), target) + mse(q(critic_.q2, f, b.act), target);
    critic_opt_->zero_grad();
    critic_loss.backward();
    critic_opt_->step();
    Metrics m{{"critic_loss", critic_loss.item<double>()}};
    // Delayed: the actor (on Q1 only) and every target, each policy_delay critic updates.
    if ((updates_ + 1) % c_.policy_delay == 0) {
      torch::Tensor f_pi;
      {
        torch::NoGradGuard no_grad;
        f_pi = critic_.ext->forward(b.obs);
      }
      const torch::Tensor actor_loss = -predictor::det_mean(q(critic_.q1, f_pi, pi(b.obs)));
      actor_opt_->zero_grad();
      actor_loss.backward();
      actor_opt_->step();
      copy_targets(c_.tau);
      ++actor_updates_;
      m["actor_loss"] = actor_loss.item<double>();
    }
    m["actor_updates"] = static_cast<double>(actor_updates_);
    return m;
  }

  std::vector<std::int64_t> counters() const override { return {steps_, updates_, actor_updates_}; }
  void set_counters(const std::vector<std::int64_t>& c) override {
    OffPolicy::set_counters(c);
    if (c.size() < 3) throw std::runtime_error("bad counters");
    actor_updates_ = static_cast<long>(c[2]);
  }
  void save_extra(OutputArchive& ar, bool memory) override {
    if (!memory) return;
    save_opt(ar, "actor_opt", *actor_opt_);
    save_opt(ar, "critic_opt", *critic_opt_);
    save_memory(ar, memory);
  }
  void load_extra(InputArchive& ar, bool memory) override {
    if (!memory) return;
    load_opt(ar, "actor_opt", *actor_opt_);
    load_opt(ar, "critic_opt", *critic_opt_);
    load_memory(ar, memory);
  }

  Td3Config c_;
  detail::Extractor actor_ext_{nullptr}, actor_ext_t_{nullptr};
  Mlp actor_{nullptr}, actor_t_{nullptr};
  Critics critic_, target_;
  std::unique_ptr<Adam> actor_opt_, critic_opt_;
  long actor_updates_ = 0;
};

// ---------------------------------------------------------------------------------------- PPO

class Ppo final : public Saved {
 public:
  Ppo(const Space& obs, const Space& act, const PpoConfig& c, std::uint64_t seed)
      : Saved(seed), c_(c), act_space_(act), od_(obs.dim()), discrete_(act.discrete), out_(act.discrete ? act.n : act.dim()) {
    if (act.discrete ? act.n < 2 : act.low.empty()) throw std::invalid_argument("PPO: empty action space");
    ext_ = reg("extractor", detail::Extractor(c.extractor, od_));
    pi_ = reg("pi", Mlp(ext_->out_dim, c.hidden, out_, true));
    vf_ = reg("vf", Mlp(ext_->out_dim, c.hidden, 1, true));
    log_std_ = root_->register_parameter("log_std", torch::full({out_}, c.log_std_init, torch::kFloat32), !act.discrete);
    detail::init_orthogonal(pi_, 0.01, rng_);
    detail::init_orthogonal(vf_, 1.0, rng_);
    detail::init_linear_default(*ext_, rng_);
    opt_ = std::make_unique<Adam>(params(), c.learning_rate, 1e-5);
  }

  std::string name() const override { return "ppo"; }
  long updates() const override { return updates_; }

  std::vector<float> act(const std::vector<float>& obs, bool deterministic) override {
    torch::NoGradGuard no_grad;
    const torch::Tensor o = row(obs);
    const torch::Tensor feat = ext_->forward(o);
    const torch::Tensor out = pi_->forward(feat);
    std::vector<float> raw;
    if (discrete_) {
      const torch::Tensor logits = out[0];
      std::int64_t choice = 0;
      if (deterministic) {
        choice = logits.argmax().item<std::int64_t>();
      } else {  // inverse CDF with our stream
        const torch::Tensor p = predictor::det_exp(predictor::det_log_softmax(logits));
        double u = rng_.uniform(), acc = 0.0;
        choice = out_ - 1;
        for (int k = 0; k < out_; ++k) {
          acc += p[k].item<double>();
          if (u < acc) {
            choice = k;
            break;
          }
        }
      }
      raw = {static_cast<float>(choice)};
    } else {
      const torch::Tensor a = deterministic ? out : out + predictor::det_exp(log_std_) * detail::randn(rng_, {1, out_});
      raw = to_vector(a);
    }
    if (!deterministic) {
      pending_raw_ = raw;
      pending_logp_ = log_prob(out, raw_tensor({raw})).item<double>();
      pending_value_ = vf_->forward(feat).item<double>();
    }
    if (discrete_) return raw;
    // Clipped only at the env boundary; the log-probability is the raw sample's.
    std::vector<float> clipped(raw.size());
    for (std::size_t i = 0; i < raw.size(); ++i) clipped[i] = std::clamp(raw[i], act_space_.low[i], act_space_.high[i]);
    return clipped;
  }

  Metrics observe(const std::vector<float>& obs, const std::vector<float>&, const StepResult& r) override {
    obs_.push_back(obs);
    raw_.push_back(pending_raw_);
    logp_.push_back(pending_logp_);
    values_.push_back(pending_value_);
    rewards_.push_back(r.reward);
    terminated_.push_back(r.terminated ? 1 : 0);
    ended_.push_back(r.terminated || r.truncated ? 1 : 0);
    next_obs_.push_back(r.obs);
    if (static_cast<int>(rewards_.size()) < c_.n_steps) return {};
    Metrics m = update();
    clear_rollout();
    return m;
  }

 private:
  void clear_rollout() {
    obs_.clear();
    raw_.clear();
    logp_.clear();
    values_.clear();
    rewards_.clear();
    terminated_.clear();
    ended_.clear();
    next_obs_.clear();
  }

  std::vector<torch::Tensor> params() {
    std::vector<torch::Tensor> p = detail::parameters_of({ext_.get(), pi_.get(), vf_.get()});
    if (!discrete_) p.push_back(log_std_);
    return p;
  }

  static torch::Tensor raw_tensor(const std::vector<std::vector<float>>& rows) {
    const std::int64_t n = static_cast<std::int64_t>(rows.size()), d = static_cast<std::int64_t>(rows.front().size());
    std::vector<float> flat;
    flat.reserve(static_cast<std::size_t>(n * d));
    for (const auto& r : rows) flat.insert(flat.end(), r.begin(), r.end());
    return torch::from_blob(flat.data(), {n, d}, torch::kFloat32).clone();
  }

  torch::Tensor log_prob(const torch::Tensor& out, const torch::Tensor& raw) const {
    if (discrete_) return predictor::det_log_softmax(out).gather(1, raw.to(torch::kLong)).squeeze(1);
    return detail::gaussian_log_prob(raw, out, predictor::broadcast(log_std_, 0, out.size(0)));
  }
  /// The policy's mean entropy over the minibatch.
  torch::Tensor mean_entropy(const torch::Tensor& out) const {
    if (discrete_) {
      const torch::Tensor lp = predictor::det_log_softmax(out);
      return predictor::det_mean(-predictor::det_sum_last(predictor::det_exp(lp) * lp));
    }
    // A Gaussian's entropy does not depend on the state: the mean is the value itself.
    constexpr double kHalfLog2PiE = 1.41893853320467274178;  // (1 + log(2 pi)) / 2
    return predictor::det_sum_last(log_std_ + kHalfLog2PiE);
  }

  torch::Tensor value_of(const std::vector<float>& obs) { return vf_->forward(ext_->forward(row(obs))); }

  // (a - mean) / (std + 1e-8) with torch.std's unbiased estimate, in double in order.
  static torch::Tensor normalized(const torch::Tensor& a) {
    const torch::Tensor c = a.contiguous();
    const float* p = c.data_ptr<float>();
    const std::int64_t n = c.numel();
    double mean = 0.0;
    for (std::int64_t i = 0; i < n; ++i) mean += p[i];
    mean /= static_cast<double>(n);
    double var = 0.0;
    for (std::int64_t i = 0; i < n; ++i) var += (p[i] - mean) * (p[i] - mean);
    const double sd = std::sqrt(var / static_cast<double>(n - 1));
    torch::Tensor out = torch::empty_like(c);
    float* o = out.data_ptr<float>();
    for (std::int64_t i = 0; i < n; ++i) o[i] = static_cast<float>((p[i] - mean) / (sd + 1e-8));
    return out;
  }

  Metrics update() {
    const int n = static_cast<int>(rewards_.size());
    // V(s_{t+1}): the next step's stored value within an episode, else evaluated (the terminal
    // observation of a truncated episode, the state after the rollout's last step).
    std::vector<double> next_values(static_cast<std::size_t>(n), 0.0);
    {
      torch::NoGradGuard no_grad;
      for (int t = 0; t < n; ++t) {
        const std::size_t k = static_cast<std::size_t>(t);
        if (!ended_[k] && t + 1 < n) next_values[k] = values_[k + 1];
        else if (!terminated_[k]) next_values[k] = value_of(next_obs_[k]).item<double>();
      }
    }
    const Gae g = compute_gae(rewards_, values_, next_values, terminated_, ended_, c_.gamma, c_.gae_lambda);
    const torch::Tensor obs = raw_tensor(obs_), raw = raw_tensor(raw_);
    const torch::Tensor old_logp = torch::tensor(std::vector<float>(logp_.begin(), logp_.end()));
    const torch::Tensor adv_all = torch::tensor(std::vector<float>(g.advantages.begin(), g.advantages.end()));
    const torch::Tensor ret_all = torch::tensor(std::vector<float>(g.returns.begin(), g.returns.end()));
    Metrics m;
    double clip_sum = 0.0, kl_sum = 0.0;
    int batches = 0;
    for (int epoch = 0; epoch < c_.n_epochs; ++epoch) {
      // Shuffle (Fisher-Yates on our stream).
      std::vector<std::int64_t> idx(static_cast<std::size_t>(n));
      std::iota(idx.begin(), idx.end(), 0);
      for (int i = n - 1; i > 0; --i) std::swap(idx[static_cast<std::size_t>(i)], idx[rng_.below(static_cast<std::uint64_t>(i + 1))]);
      for (int start = 0; start < n; start += c_.batch_size) {
        const int len = std::min(c_.batch_size, n - start);
        const torch::Tensor sel = torch::tensor(std::vector<std::int64_t>(idx.begin() + start, idx.begin() + start + len));
        const torch::Tensor feat = ext_->forward(obs.index_select(0, sel));
        const torch::Tensor out = pi_->forward(feat);
        const torch::Tensor logp = log_prob(out, raw.index_select(0, sel));
        const torch::Tensor values = vf_->forward(feat).squeeze(1);
        torch::Tensor adv = adv_all.index_select(0, sel);
        if (c_.normalize_advantage && len > 1) adv = normalized(adv);
        const torch::Tensor ratio = predictor::det_exp(logp - old_logp.index_select(0, sel));
        const torch::Tensor pg_loss =
            -predictor::det_mean(torch::min(adv * ratio, adv * torch::clamp(ratio, 1.0 - c_.clip_range, 1.0 + c_.clip_range)));
        const torch::Tensor v_loss = mse(values, ret_all.index_select(0, sel));
        const torch::Tensor ent_loss = -mean_entropy(out);
        const torch::Tensor loss = pg_loss + c_.ent_coef * ent_loss + c_.vf_coef * v_loss;
        opt_->zero_grad();
        loss.backward();
        clip_grad_norm(params(), c_.max_grad_norm);
        opt_->step();
        torch::NoGradGuard no_grad;
        const torch::Tensor log_ratio = logp - old_logp.index_select(0, sel);
        const double kl = predictor::det_mean((predictor::det_exp(log_ratio) - 1.0) - log_ratio).item<double>();
        const double clip_frac = predictor::det_mean((torch::abs(ratio - 1.0) > c_.clip_range).to(torch::kFloat32)).item<double>();
        if (batches == 0)
          first_ = {{"ratio_max_dev", (ratio - 1.0).abs().max().item<double>()}, {"approx_kl", kl}, {"clip_fraction", clip_frac}};
        clip_sum += clip_frac;
        kl_sum += kl;
        ++batches;
        m = {{"policy_loss", pg_loss.item<double>()}, {"value_loss", v_loss.item<double>()}, {"entropy_loss", ent_loss.item<double>()}};
      }
    }
    m["clip_fraction"] = clip_sum / std::max(batches, 1);
    m["approx_kl"] = kl_sum / std::max(batches, 1);
    // The first minibatch of the first epoch sees the rollout's own policy: ratio 1, KL 0 (a
    // check on stored log-probabilities, dropout and observation handling).
    for (const auto& [k, v] : first_) m["first_" + k] = v;
    ++updates_;
    return m;
  }

  std::vector<std::int64_t> counters() const override { return {updates_}; }
  void set_counters(const std::vector<std::int64_t>& c) override {
    if (c.empty()) throw std::runtime_error("bad counters");
    updates_ = static_cast<long>(c[0]);
  }
  // The rollout in progress (a checkpoint between updates keeps it).
  static torch::Tensor rows_tensor(const std::vector<std::vector<float>>& rows, std::int64_t width) {
    if (rows.empty()) return torch::zeros({0, width});
    return raw_tensor(rows);
  }
  static std::vector<std::vector<float>> rows_of(const torch::Tensor& t) {
    std::vector<std::vector<float>> out;
    for (std::int64_t i = 0; i < t.size(0); ++i) out.push_back(to_vector(t[i]));
    return out;
  }
  void save_extra(OutputArchive& ar, bool memory) override {
    if (!memory) return;
    save_opt(ar, "opt", *opt_);
    const std::int64_t ad = discrete_ ? 1 : out_;
    ar.write("rollout_obs", rows_tensor(obs_, od_));
    ar.write("rollout_next", rows_tensor(next_obs_, od_));
    ar.write("rollout_raw", rows_tensor(raw_, ad));
    ar.write("rollout_scalars", torch::tensor(std::vector<double>(logp_.begin(), logp_.end()), torch::kFloat64));
    ar.write("rollout_values", torch::tensor(std::vector<double>(values_.begin(), values_.end()), torch::kFloat64));
    ar.write("rollout_rewards", torch::tensor(std::vector<double>(rewards_.begin(), rewards_.end()), torch::kFloat64));
    std::vector<std::int64_t> flags;
    for (std::size_t i = 0; i < terminated_.size(); ++i) flags.push_back(terminated_[i] + 2 * ended_[i]);
    ar.write("rollout_flags", int64s(flags));
  }
  void load_extra(InputArchive& ar, bool memory) override {
    clear_rollout();
    if (!memory) return;
    load_opt(ar, "opt", *opt_);
    obs_ = rows_of(read_tensor(ar, "rollout_obs"));
    next_obs_ = rows_of(read_tensor(ar, "rollout_next"));
    raw_ = rows_of(read_tensor(ar, "rollout_raw"));
    const auto doubles = [&](const char* key) {
      const torch::Tensor c = read_tensor(ar, key).contiguous().to(torch::kFloat64);
      return std::vector<double>(c.data_ptr<double>(), c.data_ptr<double>() + c.numel());
    };
    logp_ = doubles("rollout_scalars");
    values_ = doubles("rollout_values");
    rewards_ = doubles("rollout_rewards");
    for (std::int64_t f : int64s_of(read_tensor(ar, "rollout_flags"))) {
      terminated_.push_back(static_cast<char>(f & 1));
      ended_.push_back(static_cast<char>((f >> 1) & 1));
    }
    const std::size_t n = rewards_.size();
    if (obs_.size() != n || next_obs_.size() != n || raw_.size() != n || logp_.size() != n || values_.size() != n || terminated_.size() != n)
      throw std::runtime_error("the saved rollout is inconsistent");
    for (const auto& o : obs_)
      if (static_cast<int>(o.size()) != od_) throw std::runtime_error("the saved rollout has observations of another size");
  }

  PpoConfig c_;
  Space act_space_;
  int od_;
  bool discrete_;
  int out_;
  detail::Extractor ext_{nullptr};
  Mlp pi_{nullptr}, vf_{nullptr};
  torch::Tensor log_std_;
  std::unique_ptr<Adam> opt_;
  std::vector<float> pending_raw_;
  double pending_logp_ = 0.0, pending_value_ = 0.0;
  std::vector<std::vector<float>> obs_, raw_, next_obs_;
  std::vector<double> logp_, values_, rewards_;
  std::vector<char> terminated_, ended_;
  Metrics first_;
  long updates_ = 0;
};

}  // namespace

std::pair<std::string, std::string> read_agent_meta(const std::string& file) {
  if (!std::ifstream(file)) throw std::runtime_error(file + ": cannot open the policy (no such file)");
  try {
    InputArchive ar;
    ar.load_from(file);
    c10::IValue format, algo, meta;
    ar.read("format", format);
    if (!format.isString() || format.toStringRef() != kAgentFormat) throw std::runtime_error(file + ": not an interplay RL agent archive");
    ar.read("algo", algo);
    ar.read("meta", meta);
    if (!algo.isString() || !meta.isString()) throw std::runtime_error(file + ": the agent archive lacks its algorithm or description");
    return {algo.toStringRef(), meta.toStringRef()};
  } catch (const c10::Error& e) {
    throw std::runtime_error(file + ": not a readable agent archive: " + std::string(e.what_without_backtrace()));
  }
}

std::unique_ptr<Agent> make_sac(const Space& obs, const Space& act, const SacConfig& c, std::uint64_t seed) {
  return std::make_unique<Sac>(obs, act, c, seed);
}
std::unique_ptr<Agent> make_td3(const Space& obs, const Space& act, const Td3Config& c, std::uint64_t seed) {
  return std::make_unique<Td3>(obs, act, c, seed);
}
std::unique_ptr<Agent> make_ppo(const Space& obs, const Space& act, const PpoConfig& c, std::uint64_t seed) {
  return std::make_unique<Ppo>(obs, act, c, seed);
}

// ---------------------------------------------------------------------------------------- loops

LearnLog train(Env& env, Agent& agent, long steps, std::uint64_t seed) {
  LearnLog log;
  std::uint64_t episode = 0;
  std::vector<float> obs = env.reset(seed);
  double ret = 0.0;
  long len = 0;
  for (long t = 0; t < steps; ++t) {
    const std::vector<float> a = agent.act(obs, false);
    const StepResult r = env.step(a);
    Metrics m = agent.observe(obs, a, r);
    if (!m.empty()) log.last_update = std::move(m);
    ret += r.reward;
    ++len;
    if (r.terminated || r.truncated) {
      log.episode_returns.push_back(ret);
      log.episode_lengths.push_back(len);
      log.episode_end_steps.push_back(t + 1);
      ret = 0.0;
      len = 0;
      obs = env.reset(seed + ++episode);
    } else {
      obs = r.obs;
    }
  }
  return log;
}

double evaluate(Env& env, Agent& agent, int episodes, std::uint64_t seed) {
  double total = 0.0;
  for (int k = 0; k < episodes; ++k) {
    std::vector<float> obs = env.reset(seed + static_cast<std::uint64_t>(k));
    for (;;) {
      const StepResult r = env.step(agent.act(obs, true));
      total += r.reward;
      if (r.terminated || r.truncated) break;
      obs = r.obs;
    }
  }
  return total / std::max(episodes, 1);
}

}  // namespace interplay::learn::rl
