#pragma once
// The LibTorch side of the RL baselines: MLPs with seeded initialisation, the Gaussian and
// tanh-squashed Gaussian log-probabilities, Polyak averaging. Private to learn/ (white-box tests
// include it). Every random draw comes from a sim::Rng stream, never from LibTorch's global
// generator, so a run is a function of its seed.

#include <torch/torch.h>

#include <vector>

#include "interplay/learn/rl.hpp"
#include "interplay/sim/rng.hpp"

namespace interplay::learn::rl::detail {

/// Standard normal tensor of `shape` from `rng` (row-major fill, float32).
torch::Tensor randn(sim::Rng& rng, std::vector<std::int64_t> shape);

/// U(-bound, bound) tensor of `shape` from `rng` (row-major fill, float32).
torch::Tensor uniform(sim::Rng& rng, std::vector<std::int64_t> shape, double bound);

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

/// Multi-head attention of `query` (B, Lq, d) over `keys` (B, L, d) with `valid` (B, L) (true: a
/// real key; a row without one gets zeros), then the predictor's block LN -> Linear -> ReLU ->
/// Linear -> LN (no residual, dropout 0). Computed in the key space: scores are (W_k^T q_h) . x
/// and the context W_v (sum_l alpha_l x_l) + b_v, which equals the usual projections exactly in
/// exact arithmetic and costs O(L d) per query and head instead of O(L d^2) per key.
struct AttentionBlockImpl : torch::nn::Module {
  AttentionBlockImpl(int d, int heads, int ffn);
  torch::Tensor forward(const torch::Tensor& query, const torch::Tensor& keys, const torch::Tensor& valid);
  int d, heads;
  torch::nn::Linear q{nullptr}, k{nullptr}, v{nullptr}, o{nullptr}, ff1{nullptr}, ff2{nullptr};
  torch::nn::LayerNorm ln1{nullptr}, ln2{nullptr};
};
TORCH_MODULE(AttentionBlock);

/// The feature extractor of RL_BASELINES.md §5 over the driving observation (DrivingObs layout):
/// ego and neighbour history encoders (MLP 5 -> hidden -> d, positional encoding, one attention
/// block, the current step's token), two agent-agent blocks over the six tokens (padded agents
/// masked), the ego's lane-level then map-level cross-attention over its three paths' waypoints
/// (MLP 4 -> hidden -> d, positional encoding). Output: [map, ego history, ego interaction], 3 d.
/// Padded states and waypoints are zeroed from the masks first, so their values never matter.
struct AttentionExtractorImpl : torch::nn::Module {
  explicit AttentionExtractorImpl(const ExtractorConfig& c);
  torch::Tensor forward(const torch::Tensor& obs);  ///< (B, DrivingObs::kSize) -> (B, 3 d)
  int d;
  Mlp ego_mlp{nullptr}, neighbor_mlp{nullptr}, waypoint_mlp{nullptr};
  AttentionBlock ego_history{nullptr}, neighbor_history{nullptr}, interaction_1{nullptr}, interaction_2{nullptr}, lane{nullptr}, map{nullptr};
  torch::Tensor pe_history, pe_waypoints;
};
TORCH_MODULE(AttentionExtractor);

/// The observation as is (flat) or through the attention extractor.
struct ExtractorImpl : torch::nn::Module {
  ExtractorImpl(const ExtractorConfig& c, int obs_dim);
  torch::Tensor forward(const torch::Tensor& obs);
  int out_dim = 0;
  AttentionExtractor attention{nullptr};
};
TORCH_MODULE(Extractor);

/// PyTorch's default Linear initialisation for every Linear inside `m` (LayerNorms keep 1 and 0),
/// drawn from `rng` in registration order.
void init_linear_default(torch::nn::Module& m, sim::Rng& rng);

/// target <- tau source + (1 - tau) target, parameter by parameter (same structure), no grad.
void polyak(torch::nn::Module& target, const torch::nn::Module& source, double tau);

/// All parameters of several modules, for one optimizer.
std::vector<torch::Tensor> parameters_of(std::initializer_list<const torch::nn::Module*> modules);

}  // namespace interplay::learn::rl::detail
