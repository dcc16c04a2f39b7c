#pragma once
// The paper's interaction-aware predictor (Huang et al. 2023, Section III-B) as LibTorch modules
// whose parameter names and shapes are those of the authors' PyTorch state_dict
// (../shared/reference/params.txt), so its weights map 1:1. Private to the torch side (predictor/
// and the learn/ sources of libinterplay_neural): it includes LibTorch.

#include <torch/torch.h>

#include <memory>

namespace interplay::predictor {

class PackCache;

/// Sizes of the model (the paper's; kept as values so checkpoints can carry them).
struct ModelConfig {
  bool use_interaction = true;
  int64_t dim = 128;
  int64_t heads = 8;
  int64_t ffn_dim = 512;
  int64_t hidden = 384;  ///< GRU hidden = 3 x dim
  int64_t history = 11;
  int64_t waypoints = 51;
  int64_t future = 30;
  double dropout = 0.1;
};

/// Sin/cos positional encoding table (buffer `pe`, shape (1, length, dim)) plus dropout.
struct PositionalEncodingImpl : torch::nn::Module {
  PositionalEncodingImpl(int64_t length, int64_t dim, double dropout);
  torch::Tensor forward(const torch::Tensor& x);
  torch::Tensor pe;
  torch::nn::Dropout drop{nullptr};
  bool fused = true;  ///< hashed dropout instead of LibTorch's (same distribution, other masks)
};
TORCH_MODULE(PositionalEncoding);

/// Attention then the feed-forward stack LN -> Linear -> ReLU -> Dropout -> Linear -> LN, with no
/// residual connection (the reference's SelfTransformer / CrossTransformer).
struct AttentionBlockImpl : torch::nn::Module {
  AttentionBlockImpl(const std::string& attention_name, const ModelConfig& c);
  /// Batch-first (B, L, E) tensors; `key_padding_mask` (B, S) true where a key is ignored.
  torch::Tensor forward(const torch::Tensor& query, const torch::Tensor& key, const torch::Tensor& key_padding_mask);
  torch::nn::MultiheadAttention attention{nullptr};
  torch::nn::Sequential ffn{nullptr};
  int64_t heads = 8;
  double dropout = 0.1;
  /// The projections as GEMMs and the per-head core as one hand-written autograd node, dropouts
  /// hashed (false: LibTorch's MultiheadAttention and Dropout modules, as the reference).
  bool fused = true;
  PackCache* cache = nullptr;  ///< the model's packed weights for planning (PredictorNetImpl's)
};
TORCH_MODULE(AttentionBlock);

/// Agent history encoder: MLP 5 -> 64 -> 128, positional encoding, one self-attention block; the
/// last step's feature.
struct AgentEncoderImpl : torch::nn::Module {
  explicit AgentEncoderImpl(const ModelConfig& c);
  torch::Tensor forward(const torch::Tensor& history);  ///< (B, 11, 5) -> (B, 128)
  torch::nn::Sequential position{nullptr};
  PositionalEncoding encode{nullptr};
  AttentionBlock history_block{nullptr};
  bool fused = true;  ///< the MLP through the packed GEMM kernels
  PackCache* cache = nullptr;
};
TORCH_MODULE(AgentEncoder);

/// Intermediate tensors of one forward pass (the reference's names).
struct Encoded {
  torch::Tensor encoded_ego;           ///< (B, 128)
  torch::Tensor encoded_neighbors;     ///< (B, 5, 128)
  torch::Tensor encoded_neighbor_map;  ///< (B, 5, 3, 51, 128)
  torch::Tensor agent_agent;           ///< (B, 6, 128)
  torch::Tensor agent_map;             ///< (B, 5, 128)
  torch::Tensor gate;                  ///< (B, 5, 1)
  torch::Tensor decoder_init_hidden;   ///< (B, 5, 384)
  torch::Tensor current_state;         ///< (B, 5, 5): neighbours' last history row
};

struct PredictorNetImpl : torch::nn::Module {
  explicit PredictorNetImpl(const ModelConfig& c);

  /// Everything that does not depend on the plan. With `skip_absent` (training) the neighbour and
  /// map encoders leave out agents absent at the current step and the lanes the lane attention
  /// ignores: present agents get the same function, absent agents zero encodings, and
  /// encoded_neighbor_map is not kept.
  Encoded encode(const torch::Tensor& ego_state, const torch::Tensor& neighbors_state, const torch::Tensor& ego_map,
                 const torch::Tensor& neighbors_map, bool skip_absent = false);
  /// The reference decoder: (B, 5, 30, 3) from an encoding and plans (B, 30, 5).
  torch::Tensor decode(const Encoded& e, const torch::Tensor& plan);
  /// The same function as one fused autograd node (hand-written forward and backward, all agents
  /// x batch at once); dropout in training mode draws its mask seed from torch's CPU generator.
  /// With `skip_absent` only present agents are decoded; absent ones get zeros.
  /// With `future_steps` (B, 5, int64; skip_absent only), agent n of element b is decoded for its
  /// first future_steps[b, n] steps only (later outputs 0): training passes the steps up to the
  /// last target, beyond which nothing is read.
  torch::Tensor decode_fused(const Encoded& e, const torch::Tensor& plan, bool skip_absent = false,
                             const torch::Tensor& future_steps = {});
  /// Full forward pass: (B, 5, 30, 3), through decode_fused unless `fused` is off.
  torch::Tensor forward(const torch::Tensor& ego_state, const torch::Tensor& neighbors_state, const torch::Tensor& ego_map,
                        const torch::Tensor& neighbors_map, const torch::Tensor& plan);

  ModelConfig config;
  /// Hand-written kernels for attention, dropout and the decoder (true, the default) or the
  /// reference's LibTorch modules throughout (false): the same function, other dropout masks.
  void set_fused(bool on);
  bool fused() const { return fused_; }
  /// Forgets the packed weights kept for planning (call whenever the weights may change).
  void clear_packed();
  std::shared_ptr<PackCache> pack_cache;
  // Holders that only give the reference's names to the modules below them.
  std::shared_ptr<torch::nn::Module> map_net, agent_map_holder, agent_agent_holder, decoder;
  AgentEncoder ego_net{nullptr}, neighbor_net{nullptr};
  torch::nn::Sequential map_waypoint{nullptr};
  PositionalEncoding map_position{nullptr};
  AttentionBlock lane_block{nullptr}, map_block{nullptr};
  AttentionBlock interaction_1{nullptr}, interaction_2{nullptr};
  torch::nn::Sequential gate{nullptr};
  torch::nn::GRUCell cell{nullptr};
  torch::nn::Linear plan_input{nullptr}, state_input{nullptr};
  torch::nn::Sequential decode_head{nullptr};

 private:
  bool fused_ = true;
};
TORCH_MODULE(PredictorNet);

/// PyTorch's default initialisation of every parameter (Linear and GRUCell: U(±1/sqrt(fan_in)) and
/// U(±1/sqrt(hidden)); MultiheadAttention: Xavier-uniform in_proj, zero in_proj and out_proj
/// biases; LayerNorm: 1 and 0), drawn from one stream of `seed` in module order. LibTorch's own
/// init draws through kernels compiled per CPU capability, whose floats differ between CPUs.
void initialize(PredictorNetImpl& net, std::uint64_t seed);

class NeuralPredictor;
/// The module inside a NeuralPredictor (benchmarks and training; private to the torch side).
PredictorNet& net_of(NeuralPredictor& predictor);

}  // namespace interplay::predictor
