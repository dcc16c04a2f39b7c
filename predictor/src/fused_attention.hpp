#pragma once
// Multi-head attention's core (scores, key padding, softmax, dropout, weighted values) and inverted
// dropout as autograd functions with hand-written loops: the model's attention runs over thousands
// of tiny (1..11 x 3..51) head matrices, where LibTorch's bmm falls back to a loop of per-matrix
// calls (predictor/ sources only: includes LibTorch).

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

}  // namespace interplay::predictor
