// The RL baselines' correctness details (../shared/RL_BASELINES.md section 4), each on its own.
// LibTorch first: glog's CHECK macros must be replaced by doctest's, not the other way round.
#include <torch/torch.h>

#include <doctest/doctest.h>

#include <cmath>

#include "classic_control.hpp"
#include "interplay/learn/rl.hpp"
#include "rl_nets.hpp"

using namespace interplay;
using namespace interplay::learn::rl;

TEST_CASE("GAE by hand: a termination mid-rollout, a truncation at its end") {
  // 4 steps: the episode terminates after step 1; a new one runs steps 2-3 and is truncated at 3.
  const std::vector<double> r{1.0, 2.0, 0.5, 1.5}, v{0.3, 0.4, 0.2, 0.6}, v_next{0.4, 9.0, 0.6, 0.8};
  const std::vector<char> term{0, 1, 0, 0}, end{0, 1, 0, 1};
  const double g = 0.9, l = 0.8;
  const Gae out = compute_gae(r, v, v_next, term, end, g, l);
  // Step 3 (truncated): bootstraps from V(s_4) = 0.8, nothing beyond.
  const double d3 = 1.5 + g * 0.8 - 0.6;
  // Step 2: next value is V(s_3) = 0.6.
  const double d2 = 0.5 + g * 0.6 - 0.2;
  const double a2 = d2 + g * l * d3;
  // Step 1 (terminal): no bootstrap (the 9.0 is ignored), nothing beyond.
  const double d1 = 2.0 - 0.4;
  const double d0 = 1.0 + g * 0.4 - 0.3;
  const double a0 = d0 + g * l * d1;
  CHECK(out.advantages[3] == doctest::Approx(d3).epsilon(1e-12));
  CHECK(out.advantages[2] == doctest::Approx(a2).epsilon(1e-12));
  CHECK(out.advantages[1] == doctest::Approx(d1).epsilon(1e-12));
  CHECK(out.advantages[0] == doctest::Approx(a0).epsilon(1e-12));
  for (int k = 0; k < 4; ++k) CHECK(out.returns[static_cast<std::size_t>(k)] == doctest::Approx(out.advantages[static_cast<std::size_t>(k)] + v[static_cast<std::size_t>(k)]));
}

TEST_CASE("TD targets: a truncation bootstraps, a termination does not") {
  const Gae trunc = compute_gae({1.0}, {0.0}, {5.0}, {0}, {1}, 0.99, 0.0);
  const Gae term = compute_gae({1.0}, {0.0}, {5.0}, {1}, {1}, 0.99, 0.0);
  CHECK(trunc.returns[0] == doctest::Approx(1.0 + 0.99 * 5.0));
  CHECK(term.returns[0] == doctest::Approx(1.0));
  CHECK_THROWS_AS(compute_gae({1.0, 2.0}, {0.0}, {0.0}, {0}, {0}, 0.9, 0.9), std::invalid_argument);
}

TEST_CASE("Gaussian and tanh-squashed log-probabilities") {
  const torch::Tensor mean = torch::tensor({0.3f, -0.2f}).unsqueeze(0), log_std = torch::tensor({-0.5f, 0.4f}).unsqueeze(0);
  const torch::Tensor x = torch::tensor({0.1f, 0.7f}).unsqueeze(0);
  double expected = 0.0;
  for (int i = 0; i < 2; ++i) {
    const double m = mean[0][i].item<double>(), s = std::exp(log_std[0][i].item<double>()), xi = x[0][i].item<double>();
    expected += -0.5 * std::pow((xi - m) / s, 2) - std::log(s) - 0.5 * std::log(2.0 * M_PI);
  }
  CHECK(learn::rl::detail::gaussian_log_prob(x, mean, log_std).item<double>() == doctest::Approx(expected).epsilon(1e-6));
  // The stable log|d tanh/du| equals log(1 - tanh^2) (exact in double for |u| < 5; the usual
  // float form with + 1e-6 is off by up to 5e-3 there), and stays finite where that saturates.
  for (double u = -5.0; u <= 5.0; u += 0.25) {
    const torch::Tensor t = torch::full({1, 1}, u, torch::kFloat64);
    const double stable = learn::rl::detail::tanh_log_det(t).item<double>();
    const double exact = std::log(1.0 - std::pow(std::tanh(u), 2));
    CHECK(stable == doctest::Approx(exact).epsilon(1e-9).scale(1.0));
    CHECK(std::abs(stable - std::log(1.0 - std::pow(std::tanh(u), 2) + 1e-6)) < 6e-3);
  }
  const double far = learn::rl::detail::tanh_log_det(torch::full({1, 1}, 20.0, torch::kFloat64)).item<double>();
  CHECK(std::isfinite(far));
  CHECK(far == doctest::Approx(2.0 * (std::log(2.0) - 20.0)).epsilon(1e-9));
  // Monte-Carlo: the density of a = tanh(u) integrates to the observed frequency of a bin.
  sim::Rng rng(11);
  const double m = 0.4, ls = -0.3;
  int in_bin = 0;
  const int n = 200000;
  for (int k = 0; k < n; ++k) {
    const double a = std::tanh(m + std::exp(ls) * rng.normal());
    in_bin += a > 0.2 && a < 0.4;
  }
  double mass = 0.0;
  const int steps = 400;
  for (int k = 0; k < steps; ++k) {  // midpoint rule over a in (0.2, 0.4)
    const double a = 0.2 + (k + 0.5) * 0.2 / steps, u = std::atanh(a);
    const torch::Tensor tu = torch::full({1, 1}, u, torch::kFloat64);
    const double logp = learn::rl::detail::squashed_log_prob(tu, torch::full({1, 1}, m, torch::kFloat64), torch::full({1, 1}, ls, torch::kFloat64)).item<double>();
    mass += std::exp(logp) * 0.2 / steps;
  }
  CHECK(static_cast<double>(in_bin) / n == doctest::Approx(mass).epsilon(0.02));
}

TEST_CASE("Polyak averaging: tau = 0.005 is the formula, tau = 1 copies") {
  sim::Rng rng(3);
  learn::rl::detail::Mlp a(3, std::vector<int>{4}, 2, false), b(3, std::vector<int>{4}, 2, false);
  learn::rl::detail::init_default(a, rng);
  learn::rl::detail::init_default(b, rng);
  std::vector<torch::Tensor> before;
  for (const auto& p : b->parameters()) before.push_back(p.clone());
  learn::rl::detail::polyak(*b, *a, 0.005);
  for (std::size_t i = 0; i < before.size(); ++i)
    CHECK(torch::allclose(b->parameters()[i], 0.005 * a->parameters()[i] + 0.995 * before[i], 1e-6, 1e-7));
  learn::rl::detail::polyak(*b, *a, 1.0);
  for (std::size_t i = 0; i < before.size(); ++i) CHECK(torch::equal(b->parameters()[i], a->parameters()[i]));
}

TEST_CASE("orthogonal initialisation: orthonormal rows or columns times the gain") {
  sim::Rng rng(5);
  learn::rl::detail::Mlp m(3, std::vector<int>{8}, 2, true);
  learn::rl::detail::init_orthogonal(m, 0.01, rng);
  const torch::Tensor w0 = m->layers[0]->weight;  // 8 x 3: orthonormal columns x sqrt(2)
  CHECK(torch::allclose(w0.t().mm(w0), 2.0 * torch::eye(3), 1e-4, 1e-5));
  const torch::Tensor w1 = m->layers[1]->weight;  // 2 x 8: orthonormal rows x 0.01
  CHECK(torch::allclose(w1.mm(w1.t()), 1e-4 * torch::eye(2), 1e-3, 1e-8));
  CHECK(m->layers[0]->bias.abs().sum().item<double>() == 0.0);
}

TEST_CASE("PPO: the first minibatch of an update has ratio 1, KL 0, no clipping") {
  torch::set_num_threads(1);
  testenv::CartPole env;
  PpoConfig c;
  c.n_steps = 256;
  c.n_epochs = 2;
  auto ppo = make_ppo(env.observation_space(), env.action_space(), c, 7);
  const LearnLog log = train(env, *ppo, 256, 1);
  REQUIRE(ppo->updates() == 1);
  CHECK(log.last_update.at("first_ratio_max_dev") < 1e-5);
  CHECK(std::abs(log.last_update.at("first_approx_kl")) < 1e-7);
  CHECK(log.last_update.at("first_clip_fraction") == 0.0);
  // Continuous actions as well (Pendulum; the sample is clipped only at the env).
  testenv::Pendulum pend;
  auto ppo2 = make_ppo(pend.observation_space(), pend.action_space(), c, 7);
  const LearnLog log2 = train(pend, *ppo2, 256, 1);
  CHECK(log2.last_update.at("first_ratio_max_dev") < 1e-5);
}

TEST_CASE("TD3: the actor and the targets update every policy_delay critic updates") {
  torch::set_num_threads(1);
  testenv::Pendulum env;
  Td3Config c;
  c.hidden = {32, 32};
  c.batch_size = 32;
  c.learning_starts = 50;
  auto td3 = make_td3(env.observation_space(), env.action_space(), c, 3);
  const LearnLog log = train(env, *td3, 61, 1);
  // Updates after steps 51..61: 11 critic updates, actor updates at 2, 4, ..., 10.
  CHECK(td3->updates() == 11);
  CHECK(log.last_update.at("actor_updates") == 5.0);
  c.policy_delay = 1;
  auto every = make_td3(env.observation_space(), env.action_space(), c, 3);
  CHECK(train(env, *every, 61, 1).last_update.at("actor_updates") == 11.0);
}

TEST_CASE("SAC, TD3 and PPO: a seed gives a bit-identical run; deterministic actions are repeatable") {
  torch::set_num_threads(1);
  testenv::Pendulum env;
  SacConfig sc;
  sc.hidden = {32, 32};
  sc.batch_size = 32;
  sc.learning_starts = 50;
  Td3Config tc;
  tc.hidden = {32, 32};
  tc.batch_size = 32;
  tc.learning_starts = 50;
  PpoConfig pc;
  pc.n_steps = 128;
  for (int algo = 0; algo < 3; ++algo) {
    auto make = [&](std::uint64_t seed) {
      return algo == 0 ? make_sac(env.observation_space(), env.action_space(), sc, seed)
                       : algo == 1 ? make_td3(env.observation_space(), env.action_space(), tc, seed)
                                   : make_ppo(env.observation_space(), env.action_space(), pc, seed);
    };
    auto a = make(9), b = make(9), other = make(10);
    const LearnLog la = train(env, *a, 400, 2), lb = train(env, *b, 400, 2), lo = train(env, *other, 400, 2);
    CHECK(la.episode_returns == lb.episode_returns);
    CHECK(la.last_update == lb.last_update);
    CHECK(la.episode_returns != lo.episode_returns);
    const std::vector<float> obs{0.3f, 0.9f, -1.0f};
    CHECK(a->act(obs, true) == a->act(obs, true));
    CHECK(a->act(obs, true) == b->act(obs, true));
    const std::vector<float> act = a->act(obs, false);
    CHECK(act.size() == 1);
    CHECK(act[0] >= -2.0f);
    CHECK(act[0] <= 2.0f);
  }
}

TEST_CASE("SAC and TD3 refuse a discrete action space") {
  testenv::CartPole env;
  CHECK_THROWS_AS(make_sac(env.observation_space(), env.action_space(), {}, 1), std::invalid_argument);
  CHECK_THROWS_AS(make_td3(env.observation_space(), env.action_space(), {}, 1), std::invalid_argument);
}
