// Attention core and dropout as autograd functions (see fused_attention.hpp). Batch elements are
// independent and split among threads, each writing only its own rows, so results do not depend on
// the thread count; the dropout masks are hashes of element indices, as in the fused decoder.

#include "fused_attention.hpp"

#include <ATen/Parallel.h>

#include <cmath>
#include <limits>
#include <algorithm>
#include <vector>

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

template <class T>
struct Core {
  const Dims& n;
  Operands<T> x;     // inputs
  const bool* mask;  // (B, Lk), may be null
  kernels::Dropout drop;
  T scale;

  T* qrow(T* base, long b, long i, long h) const { return base + (b * n.Lq + i) * n.ldq + h * n.d; }
  T* kvrow(T* base, long b, long j, long h) const { return base + (b * n.Lk + j) * n.ldkv + h * n.d; }
  const T* qrow(long b, long i, long h) const { return qrow(x.q, b, i, h); }
  const T* krow(long b, long j, long h) const { return kvrow(x.k, b, j, h); }
  const T* vrow(long b, long j, long h) const { return kvrow(x.v, b, j, h); }
  std::uint32_t index(long b, long h, long i) const { return static_cast<std::uint32_t>(((b * n.heads + h) * n.Lq + i) * n.Lk); }
  T dropped(T p, std::uint32_t idx) const {
    if (drop.p <= 0.0f) return p;
    return drop.keep(idx) ? p / (T(1) - T(drop.p)) : T(0);
  }

  // Softmax weights of every head of batch element b into p (heads x Lq x Lk), outputs into out.
  void forward(long b, T* p, T* out) const {
    const long d = n.d;
    for (long h = 0; h < n.heads; ++h)
      for (long i = 0; i < n.Lq; ++i) {
        const T* qi = qrow(b, i, h);
        T* pi = p + (h * n.Lq + i) * n.Lk;
        T m = -std::numeric_limits<T>::infinity();
        for (long j = 0; j < n.Lk; ++j) {
          if (mask && mask[b * n.Lk + j]) {
            pi[j] = -std::numeric_limits<T>::infinity();
            continue;
          }
          const T* kj = krow(b, j, h);
          T s = 0;
          for (long c = 0; c < d; ++c) s += qi[c] * kj[c];
          pi[j] = s * scale;
          m = std::max(m, pi[j]);
        }
        T* oi = out + (b * n.Lq + i) * n.E + h * d;
        for (long c = 0; c < d; ++c) oi[c] = 0;
        if (m == -std::numeric_limits<T>::infinity()) {
          for (long j = 0; j < n.Lk; ++j) pi[j] = 0;
          continue;
        }
        T sum = 0;
        for (long j = 0; j < n.Lk; ++j) {
          pi[j] = std::exp(pi[j] - m);  // exp(-inf) = 0 for ignored keys
          sum += pi[j];
        }
        const T inv = T(1) / sum;
        const std::uint32_t idx = index(b, h, i);
        for (long j = 0; j < n.Lk; ++j) {
          pi[j] *= inv;
          const T w = dropped(pi[j], idx + static_cast<std::uint32_t>(j));
          if (w == T(0)) continue;
          const T* vj = vrow(b, j, h);
          for (long c = 0; c < d; ++c) oi[c] += w * vj[c];
        }
      }
  }

  // Gradients of batch element b's q, k, v rows into g (same layout as the inputs); every row of
  // b is written (zeroed first), so the gradient buffers need no clearing. Scratch of Lk.
  void backward(long b, const T* p, const T* dout, Operands<T> g, T* dp) const {
    const long d = n.d;
    for (long h = 0; h < n.heads; ++h) {
      for (long j = 0; j < n.Lk; ++j) {
        std::fill(kvrow(g.k, b, j, h), kvrow(g.k, b, j, h) + d, T(0));
        std::fill(kvrow(g.v, b, j, h), kvrow(g.v, b, j, h) + d, T(0));
      }
      for (long i = 0; i < n.Lq; ++i) {
        const T* pi = p + (h * n.Lq + i) * n.Lk;
        const T* gi = dout + (b * n.Lq + i) * n.E + h * d;
        const T* qi = qrow(b, i, h);
        const std::uint32_t idx = index(b, h, i);
        T rowdot = 0;
        for (long j = 0; j < n.Lk; ++j) {
          const T w = dropped(pi[j], idx + static_cast<std::uint32_t>(j));
          const T* vj = vrow(b, j, h);
          T* dvj = kvrow(g.v, b, j, h);
          T dot = 0;
          for (long c = 0; c < d; ++c) {
            dot += gi[c] * vj[c];
            dvj[c] += w * gi[c];
          }
          dp[j] = pi[j] == T(0) ? T(0) : dropped(dot, idx + static_cast<std::uint32_t>(j));  // through the dropout
          rowdot += dp[j] * pi[j];
        }
        T* dqi = qrow(g.q, b, i, h);
        std::fill(dqi, dqi + d, T(0));
        for (long j = 0; j < n.Lk; ++j) {
          const T ds = pi[j] * (dp[j] - rowdot) * scale;
          if (ds == T(0)) continue;
          const T* kj = krow(b, j, h);
          T* dkj = kvrow(g.k, b, j, h);
          for (long c = 0; c < d; ++c) {
            dqi[c] += ds * kj[c];
            dkj[c] += ds * qi[c];
          }
        }
      }
    }
  }
};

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
      const Core<scalar_t> core{n, operands(q_src.data_ptr<scalar_t>(), self ? nullptr : kv_src.data_ptr<scalar_t>(), self, n.E),
                                mask.numel() > 0 ? mask.data_ptr<bool>() : nullptr, drop,
                                static_cast<scalar_t>(1.0 / std::sqrt(static_cast<double>(n.d)))};
      scalar_t* pp = p.data_ptr<scalar_t>();
      scalar_t* op = out.data_ptr<scalar_t>();
      at::parallel_for(0, n.B, 1, [&](int64_t b0, int64_t b1) {
        for (long b = b0; b < b1; ++b) core.forward(b, pp + b * n.heads * n.Lq * n.Lk, op);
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
      const Core<scalar_t> core{n, operands(q_src.data_ptr<scalar_t>(), self ? nullptr : kv_src.data_ptr<scalar_t>(), self, n.E),
                                mask.numel() > 0 ? mask.data_ptr<bool>() : nullptr, drop,
                                static_cast<scalar_t>(1.0 / std::sqrt(static_cast<double>(n.d)))};
      const Operands<scalar_t> g = operands(dq_src.data_ptr<scalar_t>(), self ? nullptr : dkv_src.data_ptr<scalar_t>(), self, n.E);
      const scalar_t* pp = p.data_ptr<scalar_t>();
      at::parallel_for(0, n.B, 1, [&](int64_t b0, int64_t b1) {
        std::vector<scalar_t> scratch(static_cast<std::size_t>(n.Lk));
        for (long b = b0; b < b1; ++b) core.backward(b, pp + b * n.heads * n.Lq * n.Lk, dout.data_ptr<scalar_t>(), g, scratch.data());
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

}  // namespace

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
