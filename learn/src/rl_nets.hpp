#pragma once
// The LibTorch side of the RL baselines: MLPs with seeded initialisation, the Gaussian and
// tanh-squashed Gaussian log-probabilities, Polyak averaging. Private to learn/ (white-box tests
// include it). Every random draw comes from a sim::Rng stream, never from LibTorch's global
// generator, so a run is a function of its seed.

#include <torch/torch.h>

#include <vector>

#include "interplay/sim/rng.hpp"

namespace interplay::learn::rl::detail {

/// Standard normal tensor of `shape` from `rng` (row-major fill, float32).
torch::Tensor randn(sim::Rng& rng, std::vector<std::int64_t> shape);

/// Fully connected layers in -> hidden... -> out, ReLU or tanh between them (none after the last).
struct MlpImpl : torch::nn::Module {
  MlpImpl(int in, const std::vector<int>& hidden, int out, bool tanh_activation);
  torch::Tensor forward(torch::Tensor x);
  std::vector<torch::nn::Linear> layers;
  bool tanh_activation = false;
};
TORCH_MODULE(Mlp);

/// PyTorch's default Linear initialisation (weights and biases U(-1/sqrt(fan_in), 1/sqrt(fan_in))),
/// drawn from `rng`.
void init_default(Mlp& m, sim::Rng& rng);
/// SB3's PPO initialisation: orthogonal weights with gain sqrt(2) on hidden layers and
/// `last_gain` on the output layer, zero biases (QR of a Gaussian matrix drawn from `rng`).
void init_orthogonal(Mlp& m, double last_gain, sim::Rng& rng);

/// Sum over the last dimension of log N(x; mean, exp(log_std)).
torch::Tensor gaussian_log_prob(const torch::Tensor& x, const torch::Tensor& mean, const torch::Tensor& log_std);
/// Sum over the last dimension of log(1 - tanh(u)^2), in the stable form 2 (log 2 - u - softplus(-2u)).
torch::Tensor tanh_log_det(const torch::Tensor& u);
/// log pi(a) of a = tanh(u), u ~ N(mean, exp(log_std)): from the pre-tanh sample u, never from
/// atanh of a clipped action.
torch::Tensor squashed_log_prob(const torch::Tensor& u, const torch::Tensor& mean, const torch::Tensor& log_std);

/// target <- tau source + (1 - tau) target, parameter by parameter (same structure), no grad.
void polyak(torch::nn::Module& target, const torch::nn::Module& source, double tau);

/// All parameters of several modules, for one optimizer.
std::vector<torch::Tensor> parameters_of(std::initializer_list<const torch::nn::Module*> modules);

}  // namespace interplay::learn::rl::detail
