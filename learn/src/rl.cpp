// PPO, SAC and TD3 (Stable-Baselines3 1.x semantics, ../shared/RL_BASELINES.md) over LibTorch.
// Observations and actions cross the interface as float vectors; the networks see actions of a Box
// in [-1, 1] (scaled to the Box at the boundary).

#include "interplay/learn/rl.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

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
    layers.push_back(register_module("l" + std::to_string(i), torch::nn::Linear(prev, sizes[i])));
    prev = sizes[i];
  }
}

torch::Tensor MlpImpl::forward(torch::Tensor x) {
  for (std::size_t i = 0; i < layers.size(); ++i) {
    x = layers[i]->forward(x);
    if (i + 1 < layers.size()) x = tanh_activation ? torch::tanh(x) : torch::relu(x);
  }
  return x;
}

namespace {
torch::Tensor uniform(sim::Rng& rng, std::vector<std::int64_t> shape, double bound) {
  std::int64_t n = 1;
  for (std::int64_t s : shape) n *= s;
  std::vector<float> v(static_cast<std::size_t>(n));
  for (float& x : v) x = static_cast<float>(rng.uniform(-bound, bound));
  return torch::from_blob(v.data(), shape, torch::kFloat32).clone();
}
}  // namespace

void init_default(Mlp& m, sim::Rng& rng) {
  torch::NoGradGuard no_grad;
  for (auto& l : m->layers) {
    const double bound = 1.0 / std::sqrt(static_cast<double>(l->weight.size(1)));
    l->weight.copy_(uniform(rng, {l->weight.size(0), l->weight.size(1)}, bound));
    l->bias.copy_(uniform(rng, {l->bias.size(0)}, bound));
  }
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
    torch::Tensor a = randn(rng, {tall ? rows : cols, tall ? cols : rows}).to(torch::kFloat64);
    auto [q, r] = torch::linalg::qr(a);
    q = q * torch::sign(torch::diagonal(r)).unsqueeze(0);
    if (!tall) q = q.t();
    l->weight.copy_((q * gain).to(torch::kFloat32));
    l->bias.zero_();
  }
}

torch::Tensor gaussian_log_prob(const torch::Tensor& x, const torch::Tensor& mean, const torch::Tensor& log_std) {
  const torch::Tensor z = (x - mean) * torch::exp(-log_std);
  return (-0.5 * z * z - log_std - 0.5 * std::log(2.0 * M_PI)).sum(-1);
}

torch::Tensor tanh_log_det(const torch::Tensor& u) {
  return (2.0 * (std::log(2.0) - u - torch::nn::functional::softplus(-2.0 * u))).sum(-1);
}

torch::Tensor squashed_log_prob(const torch::Tensor& u, const torch::Tensor& mean, const torch::Tensor& log_std) {
  return gaussian_log_prob(u, mean, log_std) - tanh_log_det(u);
}

void polyak(torch::nn::Module& target, const torch::nn::Module& source, double tau) {
  torch::NoGradGuard no_grad;
  const auto t = target.parameters();
  const auto s = source.parameters();
  if (t.size() != s.size()) throw std::logic_error("polyak: modules of different structure");
  for (std::size_t i = 0; i < t.size(); ++i) t[i].mul_(1.0 - tau).add_(s[i], tau);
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

 private:
  int od_, ad_;
  long cap_, pos_ = 0;
  std::vector<float> obs_, next_, act_, rew_, term_;
};

torch::optim::Adam adam(const std::vector<torch::Tensor>& params, double lr, double eps = 1e-8) {
  return torch::optim::Adam(params, torch::optim::AdamOptions(lr).eps(eps));
}

}  // namespace

// ---------------------------------------------------------------------------------------- SAC

namespace {

// SAC and TD3 share the off-policy driver: uniform random actions before learning_starts, then
// the policy; every transition into the replay buffer; gradient_steps updates every train_freq
// steps once past learning_starts (SB3's schedule).
class OffPolicy : public Agent {
 public:
  OffPolicy(const Space& obs, const Space& act, long buffer, long learning_starts, int train_freq, int gradient_steps,
            std::uint64_t seed, const char* algo)
      : act_space_(act), od_(obs.dim()), ad_(act.dim()), rng_(seed), replay_(od_, ad_, buffer), learning_starts_(learning_starts),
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

  Space act_space_;
  int od_, ad_;
  sim::Rng rng_;
  Replay replay_;
  long learning_starts_;
  int train_freq_, gradient_steps_;
  long steps_ = 0, updates_ = 0;
};

class Sac final : public OffPolicy {
 public:
  Sac(const Space& obs, const Space& act, const SacConfig& c, std::uint64_t seed)
      : OffPolicy(obs, act, c.buffer_size, c.learning_starts, c.train_freq, c.gradient_steps, seed, "SAC"), c_(c),
        actor_(od_, c.hidden, 2 * ad_, false), q1_(od_ + ad_, c.hidden, 1, false), q2_(od_ + ad_, c.hidden, 1, false),
        q1t_(od_ + ad_, c.hidden, 1, false), q2t_(od_ + ad_, c.hidden, 1, false),
        log_alpha_(torch::full({1}, std::log(c.init_entropy_coef), torch::kFloat32).requires_grad_(true)),
        actor_opt_(adam(actor_->parameters(), c.learning_rate)),
        critic_opt_(adam(detail::parameters_of({q1_.get(), q2_.get()}), c.learning_rate)),
        alpha_opt_(adam({log_alpha_}, c.learning_rate)) {
    detail::init_default(actor_, rng_);
    detail::init_default(q1_, rng_);
    detail::init_default(q2_, rng_);
    detail::polyak(*q1t_, *q1_, 1.0);
    detail::polyak(*q2t_, *q2_, 1.0);
    target_entropy_ = c.target_entropy != 0.0 ? c.target_entropy : -static_cast<double>(ad_);
  }

  std::string name() const override { return "sac"; }

 private:
  std::vector<float> policy(const torch::Tensor& obs, bool deterministic) override {
    const auto [mean, log_std] = head(obs);
    const torch::Tensor u = deterministic ? mean : mean + torch::exp(log_std) * detail::randn(rng_, {1, ad_});
    return to_vector(torch::tanh(u));
  }

  std::pair<torch::Tensor, torch::Tensor> head(const torch::Tensor& obs) {
    const torch::Tensor out = actor_->forward(obs);
    return {out.slice(1, 0, ad_), torch::clamp(out.slice(1, ad_, 2 * ad_), -20.0, 2.0)};
  }
  torch::Tensor q(Mlp& net, const torch::Tensor& obs, const torch::Tensor& a) { return net->forward(torch::cat({obs, a}, 1)); }

  Metrics update() override {
    const Replay::Batch b = replay_.sample(c_.batch_size, rng_);
    // The current policy's actions and log-probabilities (reparameterised).
    const auto [mean, log_std] = head(b.obs);
    const torch::Tensor u = mean + torch::exp(log_std) * detail::randn(rng_, {c_.batch_size, ad_});
    const torch::Tensor a_pi = torch::tanh(u);
    const torch::Tensor logp = detail::squashed_log_prob(u, mean, log_std).unsqueeze(1);
    // Temperature first, as SB3 does.
    const torch::Tensor alpha_loss = -(log_alpha_ * (logp + target_entropy_).detach()).mean();
    alpha_opt_.zero_grad();
    alpha_loss.backward();
    alpha_opt_.step();
    const torch::Tensor alpha = torch::exp(log_alpha_.detach());
    // Critics: soft Bellman target, masked by termination only.
    torch::Tensor target;
    {
      torch::NoGradGuard no_grad;
      const auto [m2, ls2] = head(b.next);
      const torch::Tensor u2 = m2 + torch::exp(ls2) * detail::randn(rng_, {c_.batch_size, ad_});
      const torch::Tensor a2 = torch::tanh(u2);
      const torch::Tensor logp2 = detail::squashed_log_prob(u2, m2, ls2).unsqueeze(1);
      const torch::Tensor q_next = torch::min(q(q1t_, b.next, a2), q(q2t_, b.next, a2)) - alpha * logp2;
      target = b.rew + (1.0 - b.term) * c_.gamma * q_next;
    }
    const torch::Tensor critic_loss =
        0.5 * (torch::mse_loss(q(q1_, b.obs, b.act), target) + torch::mse_loss(q(q2_, b.obs, b.act), target));
    critic_opt_.zero_grad();
    critic_loss.backward();
    critic_opt_.step();
    // Actor: maximise min Q - alpha log pi.
    const torch::Tensor actor_loss = (alpha * logp - torch::min(q(q1_, b.obs, a_pi), q(q2_, b.obs, a_pi))).mean();
    actor_opt_.zero_grad();
    actor_loss.backward();
    actor_opt_.step();
    detail::polyak(*q1t_, *q1_, c_.tau);
    detail::polyak(*q2t_, *q2_, c_.tau);
    return {{"actor_loss", actor_loss.item<double>()}, {"critic_loss", critic_loss.item<double>()},
            {"entropy_coef", alpha.item<double>()}, {"entropy_coef_loss", alpha_loss.item<double>()}};
  }

  SacConfig c_;
  Mlp actor_, q1_, q2_, q1t_, q2t_;
  torch::Tensor log_alpha_;
  torch::optim::Adam actor_opt_, critic_opt_, alpha_opt_;
  double target_entropy_ = -1.0;
};

// ---------------------------------------------------------------------------------------- TD3

class Td3 final : public OffPolicy {
 public:
  Td3(const Space& obs, const Space& act, const Td3Config& c, std::uint64_t seed)
      : OffPolicy(obs, act, c.buffer_size, c.learning_starts, c.train_freq, c.gradient_steps, seed, "TD3"), c_(c),
        actor_(od_, c.hidden, ad_, false), actor_t_(od_, c.hidden, ad_, false), q1_(od_ + ad_, c.hidden, 1, false),
        q2_(od_ + ad_, c.hidden, 1, false), q1t_(od_ + ad_, c.hidden, 1, false), q2t_(od_ + ad_, c.hidden, 1, false),
        actor_opt_(adam(actor_->parameters(), c.learning_rate)),
        critic_opt_(adam(detail::parameters_of({q1_.get(), q2_.get()}), c.learning_rate)) {
    detail::init_default(actor_, rng_);
    detail::init_default(q1_, rng_);
    detail::init_default(q2_, rng_);
    detail::polyak(*actor_t_, *actor_, 1.0);
    detail::polyak(*q1t_, *q1_, 1.0);
    detail::polyak(*q2t_, *q2_, 1.0);
  }

  std::string name() const override { return "td3"; }

 private:
  std::vector<float> policy(const torch::Tensor& obs, bool deterministic) override {
    std::vector<float> a = to_vector(torch::tanh(actor_->forward(obs)));
    if (!deterministic && c_.exploration_noise > 0.0)
      for (float& x : a) x = std::clamp(x + static_cast<float>(c_.exploration_noise * rng_.normal()), -1.0f, 1.0f);
    return a;
  }

  torch::Tensor q(Mlp& net, const torch::Tensor& obs, const torch::Tensor& a) { return net->forward(torch::cat({obs, a}, 1)); }

  Metrics update() override {
    const Replay::Batch b = replay_.sample(c_.batch_size, rng_);
    torch::Tensor target;
    {
      torch::NoGradGuard no_grad;
      // Target policy smoothing: clipped Gaussian noise on the target actor's action.
      const torch::Tensor noise =
          torch::clamp(detail::randn(rng_, {c_.batch_size, ad_}) * c_.target_policy_noise, -c_.target_noise_clip, c_.target_noise_clip);
      const torch::Tensor a2 = torch::clamp(torch::tanh(actor_t_->forward(b.next)) + noise, -1.0, 1.0);
      target = b.rew + (1.0 - b.term) * c_.gamma * torch::min(q(q1t_, b.next, a2), q(q2t_, b.next, a2));
    }
    const torch::Tensor critic_loss = torch::mse_loss(q(q1_, b.obs, b.act), target) + torch::mse_loss(q(q2_, b.obs, b.act), target);
    critic_opt_.zero_grad();
    critic_loss.backward();
    critic_opt_.step();
    Metrics m{{"critic_loss", critic_loss.item<double>()}};
    // Delayed: the actor (on Q1 only) and every target, each policy_delay critic updates.
    if ((updates_ + 1) % c_.policy_delay == 0) {
      const torch::Tensor actor_loss = -q(q1_, b.obs, torch::tanh(actor_->forward(b.obs))).mean();
      actor_opt_.zero_grad();
      actor_loss.backward();
      actor_opt_.step();
      detail::polyak(*q1t_, *q1_, c_.tau);
      detail::polyak(*q2t_, *q2_, c_.tau);
      detail::polyak(*actor_t_, *actor_, c_.tau);
      ++actor_updates_;
      m["actor_loss"] = actor_loss.item<double>();
    }
    m["actor_updates"] = static_cast<double>(actor_updates_);
    return m;
  }

  Td3Config c_;
  Mlp actor_, actor_t_, q1_, q2_, q1t_, q2t_;
  torch::optim::Adam actor_opt_, critic_opt_;
  long actor_updates_ = 0;
};

// ---------------------------------------------------------------------------------------- PPO

class Ppo final : public Agent {
 public:
  Ppo(const Space& obs, const Space& act, const PpoConfig& c, std::uint64_t seed)
      : c_(c), act_space_(act), od_(obs.dim()), discrete_(act.discrete), out_(act.discrete ? act.n : act.dim()), rng_(seed),
        pi_(od_, c.hidden, out_, true), vf_(od_, c.hidden, 1, true),
        log_std_(torch::full({out_}, c.log_std_init, torch::kFloat32).requires_grad_(!act.discrete)),
        opt_(adam(params(), c.learning_rate, 1e-5)) {
    if (act.discrete ? act.n < 2 : act.low.empty()) throw std::invalid_argument("PPO: empty action space");
    detail::init_orthogonal(pi_, 0.01, rng_);
    detail::init_orthogonal(vf_, 1.0, rng_);
  }

  std::string name() const override { return "ppo"; }
  long updates() const override { return updates_; }

  std::vector<float> act(const std::vector<float>& obs, bool deterministic) override {
    torch::NoGradGuard no_grad;
    const torch::Tensor o = row(obs);
    const torch::Tensor out = pi_->forward(o);
    std::vector<float> raw;
    if (discrete_) {
      const torch::Tensor logits = out[0];
      std::int64_t choice = 0;
      if (deterministic) {
        choice = logits.argmax().item<std::int64_t>();
      } else {  // inverse CDF with our stream
        const torch::Tensor p = torch::softmax(logits, 0);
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
      const torch::Tensor a = deterministic ? out : out + torch::exp(log_std_) * detail::randn(rng_, {1, out_});
      raw = to_vector(a);
    }
    if (!deterministic) {
      pending_raw_ = raw;
      pending_logp_ = log_prob(out, raw_tensor({raw})).item<double>();
      pending_value_ = vf_->forward(o).item<double>();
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
    obs_.clear();
    raw_.clear();
    logp_.clear();
    values_.clear();
    rewards_.clear();
    terminated_.clear();
    ended_.clear();
    next_obs_.clear();
    return m;
  }

 private:
  std::vector<torch::Tensor> params() {
    std::vector<torch::Tensor> p = detail::parameters_of({pi_.get(), vf_.get()});
    if (!discrete_) p.push_back(log_std_);
    return p;
  }

  torch::Tensor raw_tensor(const std::vector<std::vector<float>>& rows) const {
    const std::int64_t n = static_cast<std::int64_t>(rows.size()), d = static_cast<std::int64_t>(rows.front().size());
    std::vector<float> flat;
    flat.reserve(static_cast<std::size_t>(n * d));
    for (const auto& r : rows) flat.insert(flat.end(), r.begin(), r.end());
    return torch::from_blob(flat.data(), {n, d}, torch::kFloat32).clone();
  }

  torch::Tensor log_prob(const torch::Tensor& out, const torch::Tensor& raw) const {
    if (discrete_) return torch::log_softmax(out, 1).gather(1, raw.to(torch::kLong)).squeeze(1);
    return detail::gaussian_log_prob(raw, out, log_std_.expand_as(out));
  }
  torch::Tensor entropy(const torch::Tensor& out) const {
    if (discrete_) {
      const torch::Tensor lp = torch::log_softmax(out, 1);
      return -(torch::exp(lp) * lp).sum(1);
    }
    return (0.5 + 0.5 * std::log(2.0 * M_PI) + log_std_).sum().expand({out.size(0)});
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
        else if (!terminated_[k]) next_values[k] = vf_->forward(row(next_obs_[k])).item<double>();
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
        const torch::Tensor out = pi_->forward(obs.index_select(0, sel));
        const torch::Tensor logp = log_prob(out, raw.index_select(0, sel));
        const torch::Tensor values = vf_->forward(obs.index_select(0, sel)).squeeze(1);
        torch::Tensor adv = adv_all.index_select(0, sel);
        if (c_.normalize_advantage && len > 1) adv = (adv - adv.mean()) / (adv.std() + 1e-8);
        const torch::Tensor ratio = torch::exp(logp - old_logp.index_select(0, sel));
        const torch::Tensor pg_loss = -torch::min(adv * ratio, adv * torch::clamp(ratio, 1.0 - c_.clip_range, 1.0 + c_.clip_range)).mean();
        const torch::Tensor v_loss = torch::mse_loss(values, ret_all.index_select(0, sel));
        const torch::Tensor ent_loss = -entropy(out).mean();
        const torch::Tensor loss = pg_loss + c_.ent_coef * ent_loss + c_.vf_coef * v_loss;
        opt_.zero_grad();
        loss.backward();
        torch::nn::utils::clip_grad_norm_(params(), c_.max_grad_norm);
        opt_.step();
        torch::NoGradGuard no_grad;
        const torch::Tensor log_ratio = logp - old_logp.index_select(0, sel);
        const double kl = ((torch::exp(log_ratio) - 1.0) - log_ratio).mean().item<double>();
        const double clip_frac = (torch::abs(ratio - 1.0) > c_.clip_range).to(torch::kFloat32).mean().item<double>();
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

  PpoConfig c_;
  Space act_space_;
  int od_;
  bool discrete_;
  int out_;
  sim::Rng rng_;
  Mlp pi_, vf_;
  torch::Tensor log_std_;
  torch::optim::Adam opt_;
  std::vector<float> pending_raw_;
  double pending_logp_ = 0.0, pending_value_ = 0.0;
  std::vector<std::vector<float>> obs_, raw_, next_obs_;
  std::vector<double> logp_, values_, rewards_;
  std::vector<char> terminated_, ended_;
  Metrics first_;
  long updates_ = 0;
};

}  // namespace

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
