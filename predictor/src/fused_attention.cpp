// Attention core and dropout as autograd functions (see fused_attention.hpp). Batch elements are
// independent and split among threads, each writing only its own rows, so results do not depend on
// the thread count; the dropout masks are hashes of element indices, as in the fused decoder.

#include "fused_attention.hpp"

#include <ATen/Parallel.h>

#include <cmath>
#include <limits>
#include <algorithm>
#include <vector>

#include "fused_layers.hpp"
#include "kernels.hpp"

namespace interplay::predictor {

namespace {

using torch::Tensor;
using torch::autograd::AutogradContext;
using torch::autograd::variable_list;

struct Dims {
  long B, Lq, Lk, E, heads, d;
  long ldq, ldkv;  // row strides of the q source and of the k/v source
};

// Where q, k and v (or their gradients) live: base pointers into one or two sources.
template <class T>
struct Operands {
  T *q, *k, *v;
};

// The kernel's view of batch element b (gradients set by the backward pass).
template <class T>
kernels::AttentionItem<T> item(const Dims& n, const Operands<T>& x, const bool* mask, kernels::Dropout drop, long b, T* p) {
  kernels::AttentionItem<T> a;
  a.Lq = n.Lq;
  a.Lk = n.Lk;
  a.heads = n.heads;
  a.d = n.d;
  a.q = x.q + b * n.Lq * n.ldq;
  a.k = x.k + b * n.Lk * n.ldkv;
  a.v = x.v + b * n.Lk * n.ldkv;
  a.ldq = n.ldq;
  a.ldkv = n.ldkv;
  a.mask = mask ? mask + b * n.Lk : nullptr;
  a.scale = static_cast<T>(1.0 / std::sqrt(static_cast<double>(n.d)));
  a.drop = drop;
  a.index0 = static_cast<std::uint32_t>(b * n.heads * n.Lq * n.Lk);
  a.p = p + b * n.heads * n.Lq * n.Lk;
  return a;
}

// Self-attention reads q, k, v from one (B, L, 3E) projection; cross-attention q from (B, Lq, E)
// and k, v from a (B, Lk, 2E) projection. Gradients come back in the same layouts, so no slice of
// a projection ever needs a zero-filled full-size gradient.
Dims dims_of(const Tensor& q_src, const Tensor& kv_src, bool self, int64_t heads) {
  const long E = self ? q_src.size(2) / 3 : q_src.size(2);
  const Tensor& kv = self ? q_src : kv_src;
  Dims n{q_src.size(0), q_src.size(1), kv.size(1), E, heads, E / heads, q_src.size(2), kv.size(2)};
  TORCH_CHECK(n.d * heads == n.E && kv.size(2) == (self ? 3 : 2) * E && kv.size(0) == n.B, "attention_core: shapes");
  return n;
}

template <class T>
Operands<T> operands(T* q_src, T* kv_src, bool self, long E) {
  if (self) return {q_src, q_src + E, q_src + 2 * E};
  return {q_src, kv_src, kv_src + E};
}

class AttentionCore : public torch::autograd::Function<AttentionCore> {
 public:
  static Tensor forward(AutogradContext* ctx, Tensor q_src, Tensor kv_src, Tensor mask, int64_t heads, double dropout,
                        int64_t seed) {
    const bool self = kv_src.numel() == 0;
    q_src = q_src.contiguous();
    if (!self) kv_src = kv_src.contiguous();
    mask = mask.numel() > 0 ? mask.to(torch::kBool).contiguous() : mask;
    const Dims n = dims_of(q_src, kv_src, self, heads);
    Tensor p = torch::empty({n.B, n.heads, n.Lq, n.Lk}, q_src.options());
    Tensor out = torch::empty({n.B, n.Lq, n.E}, q_src.options());
    const kernels::Dropout drop{static_cast<float>(dropout), static_cast<std::uint32_t>(seed)};
    AT_DISPATCH_FLOATING_TYPES(q_src.scalar_type(), "attention_core", [&] {
      const auto x = operands(q_src.data_ptr<scalar_t>(), self ? nullptr : kv_src.data_ptr<scalar_t>(), self, n.E);
      const bool* mp = mask.numel() > 0 ? mask.data_ptr<bool>() : nullptr;
      scalar_t* op = out.data_ptr<scalar_t>();
      at::parallel_for(0, n.B, 1, [&](int64_t b0, int64_t b1) {
        for (long b = b0; b < b1; ++b) {
          auto a = item(n, x, mp, drop, b, p.data_ptr<scalar_t>());
          a.out = op + b * n.Lq * n.E;
          kernels::attention_forward(a);
        }
      });
    });
    ctx->save_for_backward({q_src, kv_src});
    ctx->saved_data["p"] = p;
    ctx->saved_data["mask"] = mask;
    ctx->saved_data["heads"] = heads;
    ctx->saved_data["dropout"] = dropout;
    ctx->saved_data["seed"] = seed;
    return out;
  }

  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    const auto saved = ctx->get_saved_variables();
    const Tensor &q_src = saved[0], &kv_src = saved[1];
    const bool self = kv_src.numel() == 0;
    const Tensor p = ctx->saved_data["p"].toTensor();
    const Tensor mask = ctx->saved_data["mask"].toTensor();
    const Dims n = dims_of(q_src, kv_src, self, ctx->saved_data["heads"].toInt());
    const kernels::Dropout drop{static_cast<float>(ctx->saved_data["dropout"].toDouble()),
                                static_cast<std::uint32_t>(ctx->saved_data["seed"].toInt())};
    const Tensor dout = grads[0].contiguous();
    Tensor dq_src = torch::empty_like(q_src), dkv_src = self ? Tensor() : torch::empty_like(kv_src);
    AT_DISPATCH_FLOATING_TYPES(q_src.scalar_type(), "attention_core_backward", [&] {
      const auto x = operands(q_src.data_ptr<scalar_t>(), self ? nullptr : kv_src.data_ptr<scalar_t>(), self, n.E);
      const auto g = operands(dq_src.data_ptr<scalar_t>(), self ? nullptr : dkv_src.data_ptr<scalar_t>(), self, n.E);
      const bool* mp = mask.numel() > 0 ? mask.data_ptr<bool>() : nullptr;
      at::parallel_for(0, n.B, 1, [&](int64_t b0, int64_t b1) {
        std::vector<scalar_t> scratch(static_cast<std::size_t>(n.Lk));
        for (long b = b0; b < b1; ++b) {
          auto a = item(n, x, mp, drop, b, p.data_ptr<scalar_t>());
          a.dout = dout.data_ptr<scalar_t>() + b * n.Lq * n.E;
          a.dq = g.q + b * n.Lq * n.ldq;
          a.dk = g.k + b * n.Lk * n.ldkv;
          a.dv = g.v + b * n.Lk * n.ldkv;
          a.scratch = scratch.data();
          kernels::attention_backward(a);
        }
      });
    });
    return {dq_src, dkv_src, Tensor(), Tensor(), Tensor(), Tensor()};
  }
};

class HashedDropout : public torch::autograd::Function<HashedDropout> {
 public:
  static Tensor apply_mask(const Tensor& x, double p, std::uint32_t seed) {
    const Tensor in = x.contiguous();
    Tensor out = torch::empty_like(in);
    const kernels::Dropout drop{static_cast<float>(p), seed};
    AT_DISPATCH_FLOATING_TYPES(in.scalar_type(), "hashed_dropout", [&] {
      const scalar_t* src = in.data_ptr<scalar_t>();
      scalar_t* dst = out.data_ptr<scalar_t>();
      at::parallel_for(0, in.numel(), 1 << 14, [&](int64_t b, int64_t e) {
        kernels::dropout<scalar_t>(e - b, src + b, dst + b, drop, static_cast<std::uint32_t>(b));
      });
    });
    return out;
  }
  static Tensor forward(AutogradContext* ctx, Tensor x, double p, int64_t seed) {
    ctx->saved_data["p"] = p;
    ctx->saved_data["seed"] = seed;
    return apply_mask(x, p, static_cast<std::uint32_t>(seed));
  }
  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    return {apply_mask(grads[0], ctx->saved_data["p"].toDouble(), static_cast<std::uint32_t>(ctx->saved_data["seed"].toInt())),
            Tensor(), Tensor()};
  }
};

// The key-space attention (kernels::KeySpaceAttention). Batch elements are split among threads;
// the weight gradients are per-head products over all rows (ordered chains), heads among threads.
class KeySpace : public torch::autograd::Function<KeySpace> {
 public:
  static kernels::KeySpaceAttention args(const Tensor& q, const Tensor& keys, const Tensor& valid, const Tensor& wk,
                                         const Tensor& wv, const Tensor& bv, int64_t heads, double dropout, int64_t seed) {
    kernels::KeySpaceAttention a;
    a.batch = q.size(0);
    a.Lq = q.size(1);
    a.L = keys.size(1);
    a.d = q.size(2);
    a.heads = heads;
    a.q = q.data_ptr<float>();
    a.keys = keys.data_ptr<float>();
    a.valid = valid.data_ptr<bool>();
    a.wk = wk.data_ptr<float>();
    a.wv = wv.data_ptr<float>();
    a.bv = bv.data_ptr<float>();
    a.scale = static_cast<float>(1.0 / std::sqrt(static_cast<double>(a.d / heads)));
    a.drop = kernels::Dropout{static_cast<float>(dropout), static_cast<std::uint32_t>(seed)};
    return a;
  }

  static Tensor forward(AutogradContext* ctx, Tensor q, Tensor keys, Tensor valid, Tensor wk, Tensor wv, Tensor bv, int64_t heads,
                        double dropout, int64_t seed) {
    q = q.contiguous();
    keys = keys.contiguous();
    valid = valid.to(torch::kBool).contiguous();
    wk = wk.contiguous();
    wv = wv.contiguous();
    bv = bv.contiguous();
    const long B = q.size(0), Lq = q.size(1), E = q.size(2), L = keys.size(1);
    TORCH_CHECK(E % heads == 0 && keys.size(0) == B && keys.size(2) == E && valid.size(0) == B && valid.size(1) == L,
                "key_space_attention: shapes");
    const auto o = q.options();
    Tensor alpha = torch::empty({B, Lq, heads, L}, o), qk = torch::empty({B, Lq, heads, E}, o), mixed = torch::empty_like(qk),
           out = torch::empty({B, Lq, E}, o);
    kernels::KeySpaceAttention a = args(q, keys, valid, wk, wv, bv, heads, dropout, seed);
    a.alpha = alpha.data_ptr<float>();
    a.qk = qk.data_ptr<float>();
    a.mixed = mixed.data_ptr<float>();
    a.ctx = out.data_ptr<float>();
    at::parallel_for(0, B, 8, [&](int64_t b0, int64_t b1) {
      kernels::KeySpaceAttention part = a;
      part.b0 = b0;
      part.b1 = b1;
      kernels::key_attention_forward(part);
    });
    ctx->save_for_backward({q, keys, valid, wk, wv, bv, alpha, qk, mixed});
    ctx->saved_data["heads"] = heads;
    ctx->saved_data["dropout"] = dropout;
    ctx->saved_data["seed"] = seed;
    return out;
  }

  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    const auto s = ctx->get_saved_variables();
    const Tensor &q = s[0], &keys = s[1], &valid = s[2], &wk = s[3], &wv = s[4], &bv = s[5], &alpha = s[6], &qk = s[7], &mixed = s[8];
    const int64_t heads = ctx->saved_data["heads"].toInt();
    const Tensor dctx = grads[0].contiguous();
    const long B = q.size(0), Lq = q.size(1), E = q.size(2), L = keys.size(1), rows = B * Lq, dh = E / heads;
    Tensor dq = torch::empty_like(q), dkeys = torch::empty_like(keys), dmixed = torch::empty_like(mixed), dqk = torch::empty_like(qk),
           scratch = torch::empty_like(alpha);
    kernels::KeySpaceAttention a =
        args(q, keys, valid, wk, wv, bv, heads, ctx->saved_data["dropout"].toDouble(), ctx->saved_data["seed"].toInt());
    a.alpha = alpha.data_ptr<float>();
    a.qk = qk.data_ptr<float>();
    a.mixed = mixed.data_ptr<float>();
    a.dctx = dctx.data_ptr<float>();
    a.dq = dq.data_ptr<float>();
    a.dkeys = dkeys.data_ptr<float>();
    a.dmixed = dmixed.data_ptr<float>();
    a.dqk = dqk.data_ptr<float>();
    a.scratch = scratch.data_ptr<float>();
    at::parallel_for(0, B, 8, [&](int64_t b0, int64_t b1) {
      kernels::KeySpaceAttention part = a;
      part.b0 = b0;
      part.b1 = b1;
      kernels::key_attention_backward(part);
    });
    // dW_k,h = Q_hᵀ dqk_h and dW_v,h = dctx_hᵀ mixed_h over all rows.
    Tensor dwk = torch::empty({E, E}, q.options()), dwv = torch::empty({E, E}, q.options());
    at::parallel_for(0, 2 * heads, 1, [&](int64_t j0, int64_t j1) {
      for (int64_t j = j0; j < j1; ++j) {
        const long h = j % heads;
        const bool is_k = j < heads;
        const float* right = (is_k ? dqk : mixed).data_ptr<float>() + h * E;
        const auto packed = kernels::pack<float>(right, heads * E, rows, E, false);
        const float* left = (is_k ? q : dctx).data_ptr<float>() + h * dh;
        kernels::gemm_tn<float>(dh, left, E, packed, (is_k ? dwk : dwv).data_ptr<float>() + h * dh * E, E);
      }
    });
    return {dq, dkeys, Tensor(), dwk, dwv, column_sums(dctx), Tensor(), Tensor(), Tensor()};
  }
};

}  // namespace

Tensor key_space_attention(const Tensor& q, const Tensor& keys, const Tensor& valid, const Tensor& w_k, const Tensor& w_v,
                           const Tensor& b_v, int64_t heads, double dropout, std::uint32_t seed) {
  return KeySpace::apply(q, keys, valid, w_k, w_v, b_v, heads, dropout, static_cast<int64_t>(seed));
}

Tensor attention_core(const Tensor& q_src, const Tensor& kv_src, const Tensor& key_padding_mask, int64_t heads,
                      double dropout, std::uint32_t seed) {
  const auto empty = [&](torch::Dtype t) { return torch::empty({0}, q_src.options().dtype(t)); };
  return AttentionCore::apply(q_src, kv_src.defined() ? kv_src : empty(q_src.scalar_type()),
                              key_padding_mask.defined() ? key_padding_mask : empty(torch::kBool), heads, dropout,
                              static_cast<int64_t>(seed));
}

Tensor hashed_dropout(const Tensor& x, double p, std::uint32_t seed) {
  if (p <= 0.0) return x;
  return HashedDropout::apply(x, p, static_cast<int64_t>(seed));
}

}  // namespace interplay::predictor
