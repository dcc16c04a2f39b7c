#pragma once
// Multi-head attention's core (scores, key padding, softmax, dropout, weighted values), attention in
// the key space, and inverted dropout as autograd functions over the kernels: the model's attention
// runs over thousands of tiny (1..11 x 3..51) head matrices, where LibTorch's bmm falls back to a
// loop of per-matrix calls (predictor/ and learn/ sources only: includes LibTorch).

#include <torch/torch.h>

#include <cstdint>

namespace interplay::predictor {

/// softmax(q kᵀ / √d, keys with key_padding_mask true ignored) v per head, with dropout on the
/// weights (mask hashed from `seed`). Self-attention: `q_src` is the (B, L, 3E) projection [q k v]
/// and `kv_src` undefined; cross-attention: `q_src` (B, Lq, E) and `kv_src` the (B, Lk, 2E)
/// projection [k v]. key_padding_mask (B, Lk) bool. Returns (B, Lq, E). A query whose keys are all
/// ignored gets zeros (LibTorch would give NaN; the model's masks never do this).
torch::Tensor attention_core(const torch::Tensor& q_src, const torch::Tensor& kv_src, const torch::Tensor& key_padding_mask,
                             int64_t heads, double dropout, std::uint32_t seed);

/// x · keep / (1 − p) with the keep mask hashed from (seed, element index); identity for p = 0.
torch::Tensor hashed_dropout(const torch::Tensor& x, double p, std::uint32_t seed);

/// Multi-head attention of projected queries q (B, Lq, E) over raw keys (B, L, E) in the key
/// space (kernels::KeySpaceAttention): the key and value projections w_k, w_v (E, E) and b_v (E)
/// are applied through the queries and the weighted keys instead of to every key. `valid` (B, L)
/// bool, true for a real key; a batch element without one gets zeros. Returns the heads' context
/// (B, Lq, E) before the output projection; differentiable in q, keys, w_k, w_v and b_v (b_k
/// cancels in the softmax). float32.
torch::Tensor key_space_attention(const torch::Tensor& q, const torch::Tensor& keys, const torch::Tensor& valid,
                                  const torch::Tensor& w_k, const torch::Tensor& w_v, const torch::Tensor& b_v, int64_t heads,
                                  double dropout, std::uint32_t seed);

}  // namespace interplay::predictor
