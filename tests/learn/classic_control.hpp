#pragma once
// Gym's Pendulum-v1 and CartPole-v1 (dynamics, rewards, resets, time limits as in gym 0.26), for
// checking that the RL algorithms learn what they are known to learn.

#include <algorithm>
#include <array>
#include <cmath>

#include "interplay/learn/rl.hpp"
#include "interplay/sim/rng.hpp"

namespace interplay::testenv {

using learn::rl::Space;
using learn::rl::StepResult;

class Pendulum final : public learn::rl::Env {
 public:
  Space observation_space() const override { return {false, 0, {-1, -1, -8}, {1, 1, 8}}; }
  Space action_space() const override { return {false, 0, {-2.0f}, {2.0f}}; }
  std::vector<float> reset(std::uint64_t seed) override {
    sim::Rng rng(seed);
    th_ = rng.uniform(-M_PI, M_PI);
    thdot_ = rng.uniform(-1.0, 1.0);
    t_ = 0;
    return obs();
  }
  StepResult step(const std::vector<float>& action) override {
    const double u = std::clamp(static_cast<double>(action.at(0)), -2.0, 2.0);
    const double g = 10.0, m = 1.0, l = 1.0, dt = 0.05;
    const double norm = std::fmod(th_ + M_PI, 2.0 * M_PI);
    const double angle = (norm < 0 ? norm + 2.0 * M_PI : norm) - M_PI;
    const double cost = angle * angle + 0.1 * thdot_ * thdot_ + 0.001 * u * u;
    double newthdot = thdot_ + (3.0 * g / (2.0 * l) * std::sin(th_) + 3.0 / (m * l * l) * u) * dt;
    newthdot = std::clamp(newthdot, -8.0, 8.0);
    th_ += newthdot * dt;
    thdot_ = newthdot;
    ++t_;
    return {obs(), -cost, false, t_ >= 200};
  }

 private:
  std::vector<float> obs() const { return {static_cast<float>(std::cos(th_)), static_cast<float>(std::sin(th_)), static_cast<float>(thdot_)}; }
  double th_ = 0.0, thdot_ = 0.0;
  int t_ = 0;
};

class CartPole final : public learn::rl::Env {
 public:
  Space observation_space() const override { return {false, 0, {-4.8f, -1e9f, -0.42f, -1e9f}, {4.8f, 1e9f, 0.42f, 1e9f}}; }
  Space action_space() const override { return {true, 2, {}, {}}; }
  std::vector<float> reset(std::uint64_t seed) override {
    sim::Rng rng(seed);
    for (double& v : s_) v = rng.uniform(-0.05, 0.05);
    t_ = 0;
    return obs();
  }
  StepResult step(const std::vector<float>& action) override {
    const double g = 9.8, mc = 1.0, mp = 0.1, total = mc + mp, half_len = 0.5, pml = mp * half_len, tau = 0.02;
    const double force = action.at(0) > 0.5f ? 10.0 : -10.0;
    auto& [x, xdot, th, thdot] = s_;
    const double c = std::cos(th), s = std::sin(th);
    const double temp = (force + pml * thdot * thdot * s) / total;
    const double thacc = (g * s - c * temp) / (half_len * (4.0 / 3.0 - mp * c * c / total));
    const double xacc = temp - pml * thacc * c / total;
    x += tau * xdot;
    xdot += tau * xacc;
    th += tau * thdot;
    thdot += tau * thacc;
    ++t_;
    const bool fell = x < -2.4 || x > 2.4 || th < -12.0 * 2.0 * M_PI / 360.0 || th > 12.0 * 2.0 * M_PI / 360.0;
    return {obs(), 1.0, fell, !fell && t_ >= 500};
  }

 private:
  std::vector<float> obs() const {
    return {static_cast<float>(s_[0]), static_cast<float>(s_[1]), static_cast<float>(s_[2]), static_cast<float>(s_[3])};
  }
  std::array<double, 4> s_{};
  int t_ = 0;
};

}  // namespace interplay::testenv
