// The RL baselines' attention feature extractor (RL_BASELINES.md §5). See rl_nets.hpp.

#include <cmath>
#include <stdexcept>

#include "fused_attention.hpp"
#include "fused_layers.hpp"
#include "interplay/learn/driving_env.hpp"
#include "rl_nets.hpp"

namespace interplay::learn::rl::detail {

namespace {

using torch::Tensor;
using torch::indexing::Slice;
using predictor::broadcast;
using predictor::fused_layer_norm;
using predictor::fused_linear;

Tensor linear(const torch::nn::Linear& l, const Tensor& x) { return fused_linear(x, l->weight, l->bias); }
Tensor layer_norm(const torch::nn::LayerNorm& l, const Tensor& x) { return fused_layer_norm(x, l->weight, l->bias, l->options.eps()); }

}  // namespace

AttentionBlockImpl::AttentionBlockImpl(int d_, int heads_, int ffn) : d(d_), heads(heads_) {
  if (d % heads != 0) throw std::invalid_argument("attention extractor: d_model " + std::to_string(d) + " does not divide into " +
                                                  std::to_string(heads) + " heads");
  q = register_module("q", torch::nn::Linear(d, d));
  k = register_module("k", torch::nn::Linear(d, d));
  v = register_module("v", torch::nn::Linear(d, d));
  o = register_module("o", torch::nn::Linear(d, d));
  ln1 = register_module("ln1", torch::nn::LayerNorm(torch::nn::LayerNormOptions({d})));
  ff1 = register_module("ff1", torch::nn::Linear(d, ffn));
  ff2 = register_module("ff2", torch::nn::Linear(ffn, d));
  ln2 = register_module("ln2", torch::nn::LayerNorm(torch::nn::LayerNormOptions({d})));
}

Tensor AttentionBlockImpl::forward(const Tensor& query, const Tensor& keys, const Tensor& valid) {
  const int64_t B = query.size(0);
  // Per head h: Q_h = W_q,h q + b_q,h; score(l) = Q_h . (W_k,h x_l + b_k,h) / sqrt(dh), whose
  // b_k term is the same for every key (it cancels in the softmax), so score = (W_k,h^T Q_h) . x_l;
  // the context is W_v (sum_l alpha_l x_l) + b_v (kernels::KeySpaceAttention). A row without any
  // real key gets a zero context, and the block's output there is zeroed below.
  const Tensor has_key = valid.any(1);  // (B)
  const Tensor ctx = predictor::key_space_attention(linear(q, query), keys, valid, k->weight, v->weight, v->bias, heads, 0.0, 0);
  Tensor x = layer_norm(ln1, linear(o, ctx));
  x = layer_norm(ln2, linear(ff2, torch::relu(linear(ff1, x))));
  return torch::where(has_key.view({B, 1, 1}), x, torch::zeros_like(x));
}

AttentionExtractorImpl::AttentionExtractorImpl(const ExtractorConfig& c) : d(c.d_model) {
  ego_mlp = register_module("ego_mlp", Mlp(DrivingObs::kStateDim, std::vector<int>{c.hidden}, d, false));
  neighbor_mlp = register_module("neighbor_mlp", Mlp(DrivingObs::kStateDim, std::vector<int>{c.hidden}, d, false));
  waypoint_mlp = register_module("waypoint_mlp", Mlp(DrivingObs::kWaypointDim, std::vector<int>{c.hidden}, d, false));
  ego_history = register_module("ego_history", AttentionBlock(d, c.heads, c.ffn));
  neighbor_history = register_module("neighbor_history", AttentionBlock(d, c.heads, c.ffn));
  interaction_1 = register_module("interaction_1", AttentionBlock(d, c.heads, c.ffn));
  interaction_2 = register_module("interaction_2", AttentionBlock(d, c.heads, c.ffn));
  lane = register_module("lane", AttentionBlock(d, c.heads, c.ffn));
  map = register_module("map", AttentionBlock(d, c.heads, c.ffn));
  pe_history = register_buffer("pe_history", predictor::positional_table(DrivingObs::kHistory, d));
  pe_waypoints = register_buffer("pe_waypoints", predictor::positional_table(DrivingObs::kWaypoints, d));
}

Tensor AttentionExtractorImpl::forward(const Tensor& obs) {
  using L = DrivingObs;
  if (obs.dim() != 2 || obs.size(1) != L::kSize)
    throw std::invalid_argument("attention extractor: expected observations of " + std::to_string(L::kSize) + " values");
  const int64_t B = obs.size(0), A = L::kAgents, T = L::kHistory, P = L::kPaths, W = L::kWaypoints;
  const Tensor state_valid = obs.narrow(1, L::kStateMaskOffset, A * T).view({B, A, T}) > 0.5f;
  const Tensor wp_valid = obs.narrow(1, L::kMapMaskOffset, P * W).view({B, P, W}) > 0.5f;
  Tensor states = obs.narrow(1, L::kStatesOffset, A * T * L::kStateDim).view({B, A, T, L::kStateDim});
  Tensor wps = obs.narrow(1, L::kMapOffset, P * W * L::kWaypointDim).view({B, P, W, L::kWaypointDim});
  states = torch::where(state_valid.unsqueeze(-1), states, torch::zeros_like(states));
  wps = torch::where(wp_valid.unsqueeze(-1), wps, torch::zeros_like(wps));
  // History encoders: embedded steps plus position; the current step's token attends over them.
  const Tensor ego_e = ego_mlp(states.select(1, 0)) + pe_history;                               // (B, T, d)
  const Tensor nb_e = neighbor_mlp(states.narrow(1, 1, A - 1).reshape({B * (A - 1), T, L::kStateDim})) + pe_history;
  const Tensor ego_tok = ego_history(ego_e.narrow(1, T - 1, 1), ego_e, state_valid.select(1, 0)).squeeze(1);  // (B, d)
  const Tensor nb_tok = neighbor_history(nb_e.narrow(1, T - 1, 1), nb_e, state_valid.narrow(1, 1, A - 1).reshape({B * (A - 1), T}))
                            .view({B, A - 1, d});
  // Agents present now (the ego always is).
  const Tensor agent_valid = state_valid.select(2, T - 1);                                     // (B, A)
  Tensor tokens = torch::cat({ego_tok.unsqueeze(1), nb_tok}, 1);
  tokens = torch::where(agent_valid.unsqueeze(-1), tokens, torch::zeros_like(tokens));
  const Tensor inter = interaction_1(tokens, tokens, agent_valid);
  const Tensor ego_inter = interaction_2(inter.narrow(1, 0, 1), inter, agent_valid).squeeze(1);  // (B, d)
  // Ego-map: lane-level attention with the interaction token as query, then map-level over lanes.
  const Tensor wp_e = (waypoint_mlp(wps) + pe_waypoints).view({B * P, W, d});
  const Tensor lane_q = broadcast(ego_inter, 1, P).reshape({B * P, 1, d});
  const Tensor lanes = lane(lane_q, wp_e, wp_valid.view({B * P, W})).view({B, P, d});
  const Tensor ego_map = map(ego_inter.unsqueeze(1), lanes, wp_valid.any(2)).squeeze(1);
  return torch::cat({ego_map, ego_tok, ego_inter}, 1);
}

ExtractorImpl::ExtractorImpl(const ExtractorConfig& c, int obs_dim) {
  if (c.kind == ExtractorConfig::Kind::kFlat) {
    out_dim = obs_dim;
    return;
  }
  if (obs_dim != DrivingObs::kSize)
    throw std::invalid_argument("attention extractor: the observation has " + std::to_string(obs_dim) + " values, not the driving layout's " +
                                std::to_string(DrivingObs::kSize));
  attention = register_module("attention", AttentionExtractor(c));
  out_dim = 3 * c.d_model;
}

Tensor ExtractorImpl::forward(const Tensor& obs) { return attention ? attention->forward(obs) : obs; }

void init_linear_default(torch::nn::Module& m, sim::Rng& rng) {
  torch::NoGradGuard no_grad;
  for (const auto& sub : m.modules(/*include_self=*/true))
    if (auto* lin = sub->as<torch::nn::Linear>()) {
      const double bound = 1.0 / std::sqrt(static_cast<double>(lin->weight.size(1)));
      lin->weight.copy_(uniform(rng, {lin->weight.size(0), lin->weight.size(1)}, bound));
      if (lin->bias.defined()) lin->bias.copy_(uniform(rng, {lin->bias.size(0)}, bound));
    }
}

}  // namespace interplay::learn::rl::detail
