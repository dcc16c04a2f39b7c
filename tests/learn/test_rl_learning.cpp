// Each algorithm learns a classic-control task it is known to learn (issue 12, part 3): a driving
// curve alone cannot tell a bug from a hard task. Several minutes on 2 cores: the `slow` label.
// Hyperparameters: SB3 defaults, except where rl-baselines3-zoo tunes them for the task (written
// at each test).
// LibTorch first: glog's CHECK macros must be replaced by doctest's, not the other way round.
#include <torch/torch.h>

#include <doctest/doctest.h>

#include <cstdio>

#include "classic_control.hpp"
#include "interplay/learn/rl.hpp"

using namespace interplay;
using namespace interplay::learn::rl;

TEST_CASE("SAC reaches a mean return >= -250 on Pendulum within 20 000 steps") {
  torch::set_num_threads(1);
  testenv::Pendulum env;
  SacConfig c;
  c.learning_rate = 1e-3;  // rl-baselines3-zoo, sac.yml Pendulum-v1
  auto sac = make_sac(env.observation_space(), env.action_space(), c, 1);
  train(env, *sac, 20000, 1000);
  const double score = evaluate(env, *sac, 10, 500000);
  std::printf("SAC Pendulum after 20000 steps: mean return %.1f over 10 episodes\n", score);
  CHECK(score >= -250.0);
}

TEST_CASE("TD3 reaches a mean return >= -250 on Pendulum within 20 000 steps") {
  torch::set_num_threads(1);
  testenv::Pendulum env;
  Td3Config c;  // rl-baselines3-zoo td3.yml Pendulum-v1: lr 1e-3, noise N(0, 0.1), [400, 300] (= defaults here)
  auto td3 = make_td3(env.observation_space(), env.action_space(), c, 1);
  train(env, *td3, 20000, 1000);
  const double score = evaluate(env, *td3, 10, 500000);
  std::printf("TD3 Pendulum after 20000 steps: mean return %.1f over 10 episodes\n", score);
  CHECK(score >= -250.0);
}

TEST_CASE("PPO reaches a mean return >= 400 on CartPole within 100 000 steps") {
  torch::set_num_threads(1);
  testenv::CartPole env;
  PpoConfig c;  // SB3 defaults (n_steps 2048, batch 64, 10 epochs, lr 3e-4)
  auto ppo = make_ppo(env.observation_space(), env.action_space(), c, 1);
  train(env, *ppo, 100000, 1000);
  const double score = evaluate(env, *ppo, 10, 500000);
  std::printf("PPO CartPole after 100000 steps: mean return %.1f over 10 episodes\n", score);
  CHECK(score >= 400.0);
}

TEST_CASE("PPO improves on Pendulum") {
  torch::set_num_threads(1);
  testenv::Pendulum env;
  // rl-baselines3-zoo ppo.yml Pendulum-v1, without its state-dependent exploration and with one
  // environment instead of four: gamma 0.9, lr 1e-3, n_steps 1024 (SB3's defaults do not improve
  // within 100 000 steps: -992 before, -1005 after).
  PpoConfig c;
  c.gamma = 0.9;
  c.learning_rate = 1e-3;
  c.n_steps = 1024;
  auto ppo = make_ppo(env.observation_space(), env.action_space(), c, 1);
  const double before = evaluate(env, *ppo, 10, 500000);
  train(env, *ppo, 100000, 1000);
  const double after = evaluate(env, *ppo, 10, 500000);
  std::printf("PPO Pendulum: mean return %.1f before, %.1f after 100000 steps\n", before, after);
  CHECK(after > before + 200.0);
}
