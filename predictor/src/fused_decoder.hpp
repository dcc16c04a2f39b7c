#pragma once
// The whole 30-step GRU decoder of every agent of a batch as one autograd function with a
// hand-written forward and backward (predictor/ sources only: includes LibTorch).

#include <torch/torch.h>

#include "torch_model.hpp"

#include <cstdint>
#include <memory>

namespace interplay::predictor {

/// The decoder's parameters, as the reference names them (decoder.cell, decoder.state_input,
/// decoder.plan_input, decoder.decode.1 / .3). `w_state`..`b_plan` are undefined without interaction.
struct DecoderParams {
  torch::Tensor w_ih, b_ih, w_hh, b_hh;
  torch::Tensor w_state, b_state, w_plan, b_plan;
  torch::Tensor w1, b1, w2, b2;
};

/// The decoder parameters of a model (views of its tensors).
DecoderParams decoder_params(PredictorNetImpl& net);

/// The reference decoder's predictions, (M, T, 3), differentiable with respect to h0, gate and
/// every parameter. h0 (M, H) initial hidden states, gate (M, 1) the interaction gates (undefined
/// without interaction), s0 (M, 3) the current states, plan (B, T, 3) the ego's planned states;
/// row m belongs to batch element batch[m] (int64, M). Dropout (probability `dropout`, before the
/// head's first layer) uses a mask hashed from `seed`. With `steps` (int64, M), row m runs only its
/// first steps[m] steps and its later outputs are 0: where nothing reads them (training's masked
/// future steps) that is the same function with less work, their gradients being exact zeros.
/// float32 or float64.
torch::Tensor fused_decode(const torch::Tensor& h0, const torch::Tensor& gate, const torch::Tensor& s0,
                           const torch::Tensor& plan, const torch::Tensor& batch, const DecoderParams& params,
                           double dropout, std::uint32_t seed, const torch::Tensor& steps = {});

/// Row m = b * agents + i of a dense (B, agents) layout belongs to batch element b.
torch::Tensor dense_batch_index(int64_t batch, int64_t agents);

/// The same decoder for planning (float32, no autograd, no dropout): the input layer folded and
/// W_hh, W1 packed once at construction (build it again when the weights change); per call only
/// the plan term and the recurrence over scratch buffers.
class DecoderInference {
 public:
  explicit DecoderInference(const DecoderParams& params);
  /// As fused_decode: (M, T, 3) for h0 (M, H), gate (M, 1), s0 (M, 3), plan (B, T, 3), batch (M).
  /// With `h0_period` p > 0, row r's h0 equals row r mod p's (the candidates of a planning cycle
  /// repeat the agents' states): the first step's hidden product is computed once per period row.
  torch::Tensor decode(const torch::Tensor& h0, const torch::Tensor& gate, const torch::Tensor& s0, const torch::Tensor& plan,
                       const torch::Tensor& batch, long h0_period = 0) const;

 private:
  struct State;
  std::shared_ptr<const State> state_;
};

}  // namespace interplay::predictor
