#pragma once
// The kernels, written once against the virtual 16-lane vector V of simd_{avx512,avx2,scalar}.hpp
// and compiled once per kernel set (kernels_{avx512,avx2,scalar}.cpp each include their simd
// header, then this file). Everything here has internal linkage and uses no std template or inline
// library function, so no kernel set can ever link another set's copy of any of it.
//
// The one numerics: every output element is computed by the same IEEE operations in the same
// order whatever the kernel set, the vector width or the block of rows a thread is handed.
// - Sums along a row (a dot product, a softmax denominator, a LayerNorm mean) accumulate lane
//   j mod 16 in order over chunks of 16 elements (zeros past the end), then reduce the 16 lanes by
//   one fixed tree (hsum: lane i + lane i + 8, then + 4, + 2, + 1).
// - Sums across rows (GEMM outputs, weight and bias gradients, column sums) are one FMA chain per
//   output in row order, started from zero (or the bias, or the output when accumulating).
// - exp, expm1, tanh, sigmoid, log and softplus are one range reduction and one polynomial each,
//   in FMA, on every set.
// Vector width only chooses which outputs run side by side; threads split outputs, never a sum.
//
// The including file defines, before including this one: V and its operations (simd_*.hpp), and
// the GEMM entry points isa_pack, isa_gemm, isa_gemm_tn and the constant kPanel.

#include "kernel_types.hpp"

namespace {

using interplay::predictor::kernels::AdamStep;
using interplay::predictor::kernels::AttentionItem;
using interplay::predictor::kernels::Dropout;
using interplay::predictor::kernels::GruBackward;
using interplay::predictor::kernels::GruForward;
using interplay::predictor::kernels::HeadBackward;
using interplay::predictor::kernels::HeadForward;
using interplay::predictor::kernels::KernelTable;
using interplay::predictor::kernels::KeySpaceAttention;
using interplay::predictor::kernels::LayerNormRows;
using interplay::predictor::kernels::Unary;

inline long min_l(long a, long b) { return a < b ? a : b; }
inline long chunks16(long n) { return (n + 15) / 16; }
constexpr float kNegInf = -__builtin_inff();

// ------------------------------------------------------------------ element-wise math

// x = n ln2 + r with n = round(x / ln2), |r| <= ln2 / 2 (Cody-Waite, two constants); returns
// exp(r) - 1 by Cephes' expf polynomial (exact near 0) and sets n. Input clamped to
// [-87.3, 88.3], so n is in [-126, 127] and 2^n a normal float.
inline V exp_reduced(V x, V& n) {
  x = min(max(x, set1(-87.3f)), set1(88.3f));
  // Round to nearest (even) by the 1.5 * 2^23 trick: exact for |x / ln2| < 2^22.
  const V magic = set1(12582912.0f);
  n = sub(add(mul(x, set1(1.44269504088896341f)), magic), magic);
  V r = fnma(n, set1(0.693359375f), x);
  r = fnma(n, set1(-2.12194440e-4f), r);
  V q = set1(1.9875691500e-4f);
  q = fma(q, r, set1(1.3981999507e-3f));
  q = fma(q, r, set1(8.3334519073e-3f));
  q = fma(q, r, set1(4.1665795894e-2f));
  q = fma(q, r, set1(1.6666665459e-1f));
  q = fma(q, r, set1(5.0000001201e-1f));
  return fma(mul(r, r), q, r);
}

inline V exp_v(V x) {
  V n;
  const V t = exp_reduced(x, n);
  return mul(add(t, set1(1.0f)), pow2i(n));
}

inline V expm1_v(V x) {
  V n;
  const V t = exp_reduced(x, n);
  const V p = pow2i(n);
  return fma(t, p, sub(p, set1(1.0f)));
}

inline V sigmoid_v(V x) { return div(set1(1.0f), add(set1(1.0f), exp_v(sub(zero(), x)))); }

inline V tanh_v(V x) {
  const V e = expm1_v(add(x, x));
  return div(e, add(e, set1(2.0f)));
}

// Cephes' logf: x = m 2^e with m in [sqrt(1/2), sqrt(2)), a degree-9 polynomial in m - 1.
// log(0) = -inf, log(x < 0) = NaN, log(inf) = inf; subnormal inputs are not supported (they are
// read as their normal neighbours' exponent range and give a wrong but deterministic value).
inline V log_v(V x) {
  V e;
  V m = frexp(x, e);
  const Mk small = lt(m, set1(0.707106781186547524f));
  e = select(small, sub(e, set1(1.0f)), e);
  m = select(small, sub(add(m, m), set1(1.0f)), sub(m, set1(1.0f)));
  const V z = mul(m, m);
  V y = set1(7.0376836292e-2f);
  y = fma(y, m, set1(-1.1514610310e-1f));
  y = fma(y, m, set1(1.1676998740e-1f));
  y = fma(y, m, set1(-1.2420140846e-1f));
  y = fma(y, m, set1(1.4249322787e-1f));
  y = fma(y, m, set1(-1.6668057665e-1f));
  y = fma(y, m, set1(2.0000714765e-1f));
  y = fma(y, m, set1(-2.4999993993e-1f));
  y = fma(y, m, set1(3.3333331174e-1f));
  y = mul(mul(y, m), z);
  y = fma(e, set1(-2.12194440e-4f), y);
  y = fnma(z, set1(0.5f), y);
  V out = fma(e, set1(0.693359375f), add(m, y));
  const V inf = set1(__builtin_inff());
  out = select(eq(x, inf), inf, out);
  out = select(eq(x, zero()), set1(kNegInf), out);
  out = select(gt(x, zero()), out, select(eq(x, zero()), out, set1(__builtin_nanf(""))));
  return out;
}

// log(1 + y) for y >= 0 (Goldberg's correction: log(u) y / (u - 1) with u = 1 + y).
inline V log1p_pos(V y) {
  const V u = add(set1(1.0f), y);
  const V d = sub(u, set1(1.0f));
  const V corrected = mul(log_v(u), div(y, select(eq(d, zero()), set1(1.0f), d)));
  return select(eq(d, zero()), y, corrected);
}

// softplus(x) = max(x, 0) + log(1 + exp(-|x|)).
inline V softplus_v(V x) {
  const V ax = max(x, sub(zero(), x));
  return add(max(x, zero()), log1p_pos(exp_v(sub(zero(), ax))));
}

inline V apply_unary(Unary op, V x) {
  switch (op) {
    case Unary::kExp: return exp_v(x);
    case Unary::kExpm1: return expm1_v(x);
    case Unary::kTanh: return tanh_v(x);
    case Unary::kSigmoid: return sigmoid_v(x);
    case Unary::kLog: return log_v(x);
    case Unary::kSoftplus: return softplus_v(x);
  }
  return x;
}

void k_unary(Unary op, long n, const float* x, float* y) {
  long i = 0;
  for (; i + 16 <= n; i += 16) store(y + i, apply_unary(op, load(x + i)));
  if (i < n) storen(y + i, apply_unary(op, loadn(x + i, n - i)), n - i);
}

inline std::uint32_t threshold_of(float p) { return static_cast<std::uint32_t>(static_cast<double>(p) * 4294967296.0); }
inline float keep_scale(float p) { return p > 0.0f ? 1.0f / (1.0f - p) : 1.0f; }

// The dropout hash of one element (kernels::dropout_hash).
inline std::uint32_t hash32(std::uint32_t index, std::uint32_t seed) {
  std::uint32_t x = (index * 0x9E3779B1u) ^ seed;
  x ^= x >> 16;
  x *= 0x85EBCA6Bu;
  x ^= x >> 13;
  x *= 0xC2B2AE35u;
  x ^= x >> 16;
  return x;
}

struct Drop {
  float p, scale;
  std::uint32_t seed, thr;
  float apply(float x, std::uint32_t index) const {
    if (p <= 0.0f) return x;
    return hash32(index, seed) >= thr ? x * scale : 0.0f;
  }
  // Lanes index .. index + 15: x * scale where kept, else 0 (x itself with p = 0).
  V apply(V x, std::uint32_t index) const {
    if (p <= 0.0f) return x;
    return select(keep_mask(index, seed, thr), mul(x, set1(scale)), zero());
  }
};

inline Drop drop_of(const Dropout& d) { return {d.p, keep_scale(d.p), d.seed, threshold_of(d.p)}; }

void k_dropout(long n, const float* x, float* y, Dropout drop, std::uint32_t index0) {
  const Drop d = drop_of(drop);
  for (long i = 0; i < n; i += 16) {
    const long w = min_l(16, n - i);
    storen(y + i, d.apply(loadn(x + i, w), index0 + static_cast<std::uint32_t>(i)), w);
  }
}

// ------------------------------------------------------------------ row sums

// Σ_j a[j] b[j] over n elements: lane chains, then the tree.
inline float dot(const float* a, const float* b, long n) {
  V acc = zero();
  long j = 0;
  for (; j + 16 <= n; j += 16) acc = fma(load(a + j), load(b + j), acc);
  if (j < n) acc = fma(loadn(a + j, n - j), loadn(b + j, n - j), acc);
  return hsum(acc);
}

// out[j * nz + c] = Σ_kk a[kk * lda + j] z[kk * ldz + c] for j < m: one FMA chain per output over
// the k rows in order. Columns 32 at a time, all nz outputs of a column in registers.
template <int NZ>
void reduce_block(long k, const float* a, long lda, long width, const float* z, long ldz, float* out) {
  V acc0[NZ], acc1[NZ];
  for (int c = 0; c < NZ; ++c) acc0[c] = acc1[c] = zero();
  const long w0 = min_l(16, width), w1 = width - w0;
  for (long kk = 0; kk < k; ++kk) {
    const float* row = a + kk * lda;
    const V x0 = w0 == 16 ? load(row) : loadn(row, w0);
    const V x1 = w1 == 16 ? load(row + 16) : loadn(row + 16, w1);
    for (int c = 0; c < NZ; ++c) {
      const V zc = set1(z[kk * ldz + c]);
      acc0[c] = fma(x0, zc, acc0[c]);
      acc1[c] = fma(x1, zc, acc1[c]);
    }
  }
  float t[NZ][32];
  for (int c = 0; c < NZ; ++c) {
    store(t[c], acc0[c]);
    store(t[c] + 16, acc1[c]);
  }
  for (long j = 0; j < width; ++j)
    for (int c = 0; c < NZ; ++c) out[j * NZ + c] = t[c][j];
}

void k_reduce_rows(long k, const float* a, long lda, long m, const float* z, long ldz, long nz, float* out) {
  for (long j0 = 0; j0 < m; j0 += 32) {
    const long w = min_l(32, m - j0);
    if (nz == 8) reduce_block<8>(k, a + j0, lda, w, z, ldz, out + j0 * 8);
    else if (nz == 4) reduce_block<4>(k, a + j0, lda, w, z, ldz, out + j0 * 4);
    else if (nz == 1) reduce_block<1>(k, a + j0, lda, w, z, ldz, out + j0);
    else {
      // Any other width, one output column of z at a time (the same chains).
      float t[32];
      for (long c = 0; c < nz; ++c) {
        reduce_block<1>(k, a + j0, lda, w, z + c, ldz, t);
        for (long j = 0; j < w; ++j) out[(j0 + j) * nz + c] = t[j];
      }
    }
  }
}

// out[j] = Σ_kk a[kk * lda + j] b[kk * ldb + j] for j < m (one chain per column, rows in order).
void k_column_dots(long k, const float* a, long lda, const float* b, long ldb, long m, float* out) {
  for (long j0 = 0; j0 < m; j0 += 16) {
    const long w = min_l(16, m - j0);
    V acc = zero();
    for (long kk = 0; kk < k; ++kk) acc = fma(loadn(a + kk * lda + j0, w), loadn(b + kk * ldb + j0, w), acc);
    storen(out + j0, acc, w);
  }
}

// ------------------------------------------------------------------ LayerNorm

void k_layer_norm_forward(const LayerNormRows& a) {
  const long E = a.width;
  const float inv_e = 1.0f / static_cast<float>(E);
  for (long i = 0; i < a.rows; ++i) {
    const float* x = a.x + i * E;
    V s = zero();
    for (long j = 0; j < E; j += 16) s = add(s, loadn(x + j, E - j));
    const float mean = hsum(s) * inv_e;
    V q = zero();
    for (long j = 0; j < E; j += 16) {
      const long w = E - j;
      const V d = select(lanes(w), sub(loadn(x + j, w), set1(mean)), zero());
      q = fma(d, d, q);
    }
    const float var = hsum(q) * inv_e;
    const float r = 1.0f / __builtin_sqrtf(var + a.eps);
    if (a.rstd) a.rstd[i] = r;
    for (long j = 0; j < E; j += 16) {
      const long w = min_l(16, E - j);
      const V xh = mul(sub(loadn(x + j, w), set1(mean)), set1(r));
      if (a.xhat) storen(a.xhat + i * E + j, xh, w);
      storen(a.y + i * E + j, fma(xh, loadn(a.gamma + j, w), loadn(a.beta + j, w)), w);
    }
  }
}

// dx = rstd (dxhat − mean(dxhat) − xhat mean(dxhat xhat)), dxhat = dy γ.
void k_layer_norm_backward(const LayerNormRows& a) {
  const long E = a.width;
  const float inv_e = 1.0f / static_cast<float>(E);
  for (long i = 0; i < a.rows; ++i) {
    const float* dy = a.dy + i * E;
    const float* xh = a.xhat + i * E;
    V s1 = zero(), s2 = zero();
    for (long j = 0; j < E; j += 16) {
      const long w = min_l(16, E - j);
      const V g = mul(loadn(dy + j, w), loadn(a.gamma + j, w));
      s1 = add(s1, g);
      s2 = fma(g, loadn(xh + j, w), s2);
    }
    const float m1 = hsum(s1) * inv_e, m2 = hsum(s2) * inv_e;
    const V r = set1(a.rstd[i]);
    for (long j = 0; j < E; j += 16) {
      const long w = min_l(16, E - j);
      const V g = mul(loadn(dy + j, w), loadn(a.gamma + j, w));
      const V t = fnma(loadn(xh + j, w), set1(m2), sub(g, set1(m1)));
      storen(a.dx + i * E + j, mul(t, r), w);
    }
  }
}

// ------------------------------------------------------------------ Adam

void k_adam(const AdamStep& a) {
  const V b1 = set1(a.beta1), b2 = set1(a.beta2), c1 = set1(a.one_minus_beta1), c2 = set1(a.one_minus_beta2);
  const V step = set1(a.step), sb = set1(a.sqrt_bc2), eps = set1(a.eps);
  for (long i = 0; i < a.n; i += 16) {
    const long w = min_l(16, a.n - i);
    const V g = loadn(a.grad + i, w);
    const V m = fma(c1, g, mul(b1, loadn(a.m + i, w)));
    const V v = fma(mul(c2, g), g, mul(b2, loadn(a.v + i, w)));
    const V denom = add(div(sqrt(v), sb), eps);
    storen(a.m + i, m, w);
    storen(a.v + i, v, w);
    storen(a.param + i, fnma(step, div(m, denom), loadn(a.param + i, w)), w);
  }
}

// ------------------------------------------------------------------ attention

// Scores, softmax, dropout and weighted values of one batch element; d any width (chunks of 16).
void k_attention_forward(const AttentionItem<float>& a) {
  const long d = a.d, E = a.heads * d;
  const Drop drop = drop_of(a.drop);
  for (long h = 0; h < a.heads; ++h)
    for (long i = 0; i < a.Lq; ++i) {
      const float* qi = a.q + i * a.ldq + h * d;
      float* pi = a.p + (h * a.Lq + i) * a.Lk;
      float m = kNegInf;
      for (long j = 0; j < a.Lk; ++j) {
        if (a.mask && a.mask[j]) {
          pi[j] = kNegInf;
          continue;
        }
        pi[j] = dot(qi, a.k + j * a.ldkv + h * d, d) * a.scale;
        m = pi[j] > m ? pi[j] : m;
      }
      float* oi = a.out + i * E + h * d;
      if (m == kNegInf) {
        for (long j = 0; j < a.Lk; ++j) pi[j] = 0.0f;
        for (long c = 0; c < d; ++c) oi[c] = 0.0f;
        continue;
      }
      V sum = zero();
      for (long j = 0; j < a.Lk; j += 16) {
        const long w = min_l(16, a.Lk - j);
        const V x = select(lanes(w), loadn(pi + j, w), set1(kNegInf));
        const V e = select(neq(x, set1(kNegInf)), exp_v(sub(x, set1(m))), zero());  // ignored keys weigh exactly 0
        storen(pi + j, e, w);
        sum = add(sum, e);
      }
      const float inv = 1.0f / hsum(sum);
      const std::uint32_t idx = a.index0 + static_cast<std::uint32_t>((h * a.Lq + i) * a.Lk);
      for (long j = 0; j < a.Lk; ++j) pi[j] *= inv;
      for (long c = 0; c < d; c += 16) {
        const long w = min_l(16, d - c);
        V acc = zero();
        for (long j = 0; j < a.Lk; ++j) {
          const float wt = drop.apply(pi[j], idx + static_cast<std::uint32_t>(j));
          if (wt != 0.0f) acc = fma(set1(wt), loadn(a.v + j * a.ldkv + h * d + c, w), acc);
        }
        storen(oi + c, acc, w);
      }
    }
}

void k_attention_backward(const AttentionItem<float>& a) {
  const long d = a.d, E = a.heads * d;
  const Drop drop = drop_of(a.drop);
  for (long h = 0; h < a.heads; ++h) {
    for (long j = 0; j < a.Lk; ++j)
      for (long c = 0; c < d; ++c) a.dk[j * a.ldkv + h * d + c] = a.dv[j * a.ldkv + h * d + c] = 0.0f;
    for (long i = 0; i < a.Lq; ++i) {
      const float* pi = a.p + (h * a.Lq + i) * a.Lk;
      const float* gi = a.dout + i * E + h * d;
      const float* qi = a.q + i * a.ldq + h * d;
      const std::uint32_t idx = a.index0 + static_cast<std::uint32_t>((h * a.Lq + i) * a.Lk);
      float rowdot = 0.0f;
      for (long j = 0; j < a.Lk; ++j) {
        const float wt = drop.apply(pi[j], idx + static_cast<std::uint32_t>(j));
        float* dvj = a.dv + j * a.ldkv + h * d;
        for (long c = 0; c < d; c += 16) {
          const long w = min_l(16, d - c);
          storen(dvj + c, fma(set1(wt), loadn(gi + c, w), loadn(dvj + c, w)), w);
        }
        const float g = dot(gi, a.v + j * a.ldkv + h * d, d);
        a.scratch[j] = pi[j] == 0.0f ? 0.0f : drop.apply(g, idx + static_cast<std::uint32_t>(j));  // through the dropout
        rowdot = fmaf1(a.scratch[j], pi[j], rowdot);
      }
      float* dqi = a.dq + i * a.ldq + h * d;
      for (long c = 0; c < d; c += 16) {
        const long w = min_l(16, d - c);
        V acc = zero();
        for (long j = 0; j < a.Lk; ++j) {
          const float ds = pi[j] * (a.scratch[j] - rowdot) * a.scale;
          if (ds == 0.0f) continue;
          acc = fma(set1(ds), loadn(a.k + j * a.ldkv + h * d + c, w), acc);
          float* dkj = a.dk + j * a.ldkv + h * d + c;
          storen(dkj, fma(set1(ds), loadn(qi + c, w), loadn(dkj, w)), w);
        }
        storen(dqi + c, acc, w);
      }
    }
  }
}

// ------------------------------------------------------------------ the GRU decoder

void k_gru_forward(const GruForward<float>& g) {
  const long H = g.hidden;
  const Drop drop = drop_of(g.drop);
  for (long i = 0; i < g.rows; ++i) {
    const float* st = g.state + i * g.state_ld;
    const V s0 = set1(st[0]), s1 = set1(st[1]), s2 = set1(st[2]);
    const float* pt = g.plan.data ? g.plan.data + g.plan.batch[i] * g.plan.ld : nullptr;
    const V gv = set1(pt ? g.gate[i] : 0.0f);
    const float* gh = g.gh + i * 3 * H;
    const float* ws = g.w_state;
    const long o = i * H;
    for (long j = 0; j < H; j += 16) {
      V gi[3];
      for (int q = 0; q < 3; ++q) {
        const long col = q * H + j;
        V x = fma(s2, load(ws + 6 * H + col), load(g.c_state + col));
        x = fma(s1, load(ws + 3 * H + col), x);
        x = fma(s0, load(ws + col), x);
        if (pt) x = fma(gv, load(pt + col), x);
        gi[q] = x;
      }
      const V r = sigmoid_v(add(gi[0], load(gh + j)));
      const V z = sigmoid_v(add(gi[1], load(gh + H + j)));
      const V ghn = load(gh + 2 * H + j);
      const V n = tanh_v(fma(r, ghn, gi[2]));
      const V h = fma(z, sub(load(g.h_prev + o + j), n), n);
      store(g.r + o + j, r);
      store(g.z + o + j, z);
      store(g.n + o + j, n);
      store(g.ghn + o + j, ghn);
      store(g.h + o + j, h);
      store(g.u + o + j, drop.apply(h, g.drop_index0 + static_cast<std::uint32_t>(o + j)));
    }
  }
}

void k_head_forward(const HeadForward<float>& hf) {
  for (long i = 0; i < hf.rows; ++i) {
    float* a = hf.a + i * hf.width;
    V acc0 = zero(), acc1 = zero(), acc2 = zero();
    for (long j = 0; j < hf.width; j += 16) {
      const V x = load(a + j);
      const V e = select(gt(x, zero()), x, expm1_v(x));
      store(a + j, e);
      acc0 = fma(e, load(hf.w2 + j), acc0);
      acc1 = fma(e, load(hf.w2 + hf.width + j), acc1);
      acc2 = fma(e, load(hf.w2 + 2 * hf.width + j), acc2);
    }
    const float* sp = hf.s_prev + i * hf.s_prev_ld;
    float* sn = hf.s_next + i * hf.s_next_ld;
    sn[0] = hsum(acc0) + hf.b2[0] + sp[0];
    sn[1] = hsum(acc1) + hf.b2[1] + sp[1];
    sn[2] = hsum(acc2) + hf.b2[2] + sp[2];
  }
}

void k_head_backward(const HeadBackward<float>& hb) {
  for (long i = 0; i < hb.rows; ++i) {
    const float* ds = hb.ds + i * 3;
    const V d0 = set1(ds[0]), d1 = set1(ds[1]), d2 = set1(ds[2]);
    for (long j = 0; j < hb.width; j += 16) {
      const V e = load(hb.e + i * hb.width + j);
      V de = mul(d0, load(hb.w2 + j));
      de = fma(d1, load(hb.w2 + hb.width + j), de);
      de = fma(d2, load(hb.w2 + 2 * hb.width + j), de);
      // elu'(a) = 1 for a > 0, else e^a = e + 1.
      const V slope = select(gt(e, zero()), set1(1.0f), add(e, set1(1.0f)));
      store(hb.da + i * hb.width + j, mul(de, slope));
    }
  }
}

void k_gru_backward(const GruBackward<float>& g) {
  const long H = g.hidden;
  const Drop drop = drop_of(g.drop);
  const V one = set1(1.0f);
  const float* ws = g.w_state;
  for (long i = 0; i < g.rows; ++i) {
    const long o = i * H;
    const float* pt = g.plan.data ? g.plan.data + g.plan.batch[i] * g.plan.ld : nullptr;
    float* dgh = g.dgh + i * 3 * H;
    V as0 = zero(), as1 = zero(), as2 = zero(), ag = zero();
    for (long j = 0; j < H; j += 16) {
      const V du = drop.apply(load(g.du + o + j), g.drop_index0 + static_cast<std::uint32_t>(o + j));
      const V dh = add(load(g.dh_next + o + j), du);
      const V r = load(g.r + o + j), z = load(g.z + o + j), n = load(g.n + o + j);
      const V dn = mul(dh, sub(one, z));
      const V dz = mul(dh, sub(load(g.h_prev + o + j), n));
      const V dpn = mul(dn, fnma(n, n, one));
      const V dr = mul(dpn, load(g.ghn + o + j));
      const V dpr = mul(mul(dr, r), sub(one, r));
      const V dpz = mul(mul(dz, z), sub(one, z));
      store(dgh + j, dpr);
      store(dgh + H + j, dpz);
      store(dgh + 2 * H + j, mul(dpn, r));
      store(g.dgi_n + o + j, dpn);
      store(g.dh_prev + o + j, mul(dh, z));
      as0 = fma(dpr, load(ws + j), as0);
      as0 = fma(dpz, load(ws + H + j), as0);
      as0 = fma(dpn, load(ws + 2 * H + j), as0);
      as1 = fma(dpr, load(ws + 3 * H + j), as1);
      as1 = fma(dpz, load(ws + 4 * H + j), as1);
      as1 = fma(dpn, load(ws + 5 * H + j), as1);
      as2 = fma(dpr, load(ws + 6 * H + j), as2);
      as2 = fma(dpz, load(ws + 7 * H + j), as2);
      as2 = fma(dpn, load(ws + 8 * H + j), as2);
      if (pt) {
        ag = fma(dpr, load(pt + j), ag);
        ag = fma(dpz, load(pt + H + j), ag);
        ag = fma(dpn, load(pt + 2 * H + j), ag);
      }
    }
    float* ds = g.ds + i * 3;
    ds[0] += hsum(as0);
    ds[1] += hsum(as1);
    ds[2] += hsum(as2);
    if (pt) g.dgate[i] += hsum(ag);
  }
}

// ------------------------------------------------------------------ key-space attention (RL)

// out[c] = Σ_r coef[r] rows[r·d + c] for c < d: one chain over the `count` rows per output.
inline void combine_rows(const float* coef, const float* rows, long count, long d, float* out) {
  for (long c = 0; c < d; c += 16) {
    const long w = min_l(16, d - c);
    V acc = zero();
    for (long r = 0; r < count; ++r) acc = fma(set1(coef[r]), loadn(rows + r * d + c, w), acc);
    storen(out + c, acc, w);
  }
}

void k_key_attention_forward(const KeySpaceAttention& a) {
  const long d = a.d, H = a.heads, dh = d / H, L = a.L;
  const Drop drop = drop_of(a.drop);
  for (long b = a.b0; b < a.b1; ++b) {
    const bool* valid = a.valid + b * L;
    const float* keys = a.keys + b * L * d;
    bool any = false;
    for (long l = 0; l < L; ++l) any = any || valid[l];
    for (long i = 0; i < a.Lq; ++i) {
      const long row = b * a.Lq + i;
      const float* q = a.q + row * d;
      float* ctx = a.ctx + row * d;
      for (long h = 0; h < H; ++h) {
        float* qk = a.qk + (row * H + h) * d;
        float* mixed = a.mixed + (row * H + h) * d;
        float* alpha = a.alpha + (row * H + h) * L;
        if (!any) {
          for (long c = 0; c < d; ++c) qk[c] = mixed[c] = 0.0f;
          for (long l = 0; l < L; ++l) alpha[l] = 0.0f;
          for (long r = 0; r < dh; ++r) ctx[h * dh + r] = 0.0f;
          continue;
        }
        combine_rows(q + h * dh, a.wk + h * dh * d, dh, d, qk);  // qk = W_k,hᵀ Q_h
        float m = kNegInf;
        for (long l = 0; l < L; ++l) {
          alpha[l] = valid[l] ? dot(qk, keys + l * d, d) * a.scale : kNegInf;
          m = alpha[l] > m ? alpha[l] : m;
        }
        V sum = zero();
        for (long l = 0; l < L; l += 16) {
          const long w = min_l(16, L - l);
          const V x = select(lanes(w), loadn(alpha + l, w), set1(kNegInf));
          const V e = select(neq(x, set1(kNegInf)), exp_v(sub(x, set1(m))), zero());
          storen(alpha + l, e, w);
          sum = add(sum, e);
        }
        const float inv = 1.0f / hsum(sum);
        for (long l = 0; l < L; ++l) alpha[l] *= inv;
        const std::uint32_t idx = a.index0 + static_cast<std::uint32_t>((row * H + h) * L);
        for (long c = 0; c < d; c += 16) {
          const long w = min_l(16, d - c);
          V acc = zero();
          for (long l = 0; l < L; ++l) {
            const float wt = drop.apply(alpha[l], idx + static_cast<std::uint32_t>(l));
            if (wt != 0.0f) acc = fma(set1(wt), loadn(keys + l * d + c, w), acc);
          }
          storen(mixed + c, acc, w);
        }
        for (long r = 0; r < dh; ++r) ctx[h * dh + r] = dot(a.wv + (h * dh + r) * d, mixed, d) + a.bv[h * dh + r];
      }
    }
  }
}

void k_key_attention_backward(const KeySpaceAttention& a) {
  const long d = a.d, H = a.heads, dh = d / H, L = a.L;
  const Drop drop = drop_of(a.drop);
  for (long b = a.b0; b < a.b1; ++b) {
    const float* keys = a.keys + b * L * d;
    float* dkeys = a.dkeys + b * L * d;
    for (long e = 0; e < L * d; ++e) dkeys[e] = 0.0f;
    for (long i = 0; i < a.Lq; ++i) {
      const long row = b * a.Lq + i;
      const float* dctx = a.dctx + row * d;
      float* dq = a.dq + row * d;
      for (long h = 0; h < H; ++h) {
        const float* qk = a.qk + (row * H + h) * d;
        const float* alpha = a.alpha + (row * H + h) * L;
        float* dmixed = a.dmixed + (row * H + h) * d;
        float* dqk = a.dqk + (row * H + h) * d;
        bool any = false;
        for (long l = 0; l < L; ++l) any = any || alpha[l] != 0.0f;
        if (!any) {
          for (long c = 0; c < d; ++c) dmixed[c] = dqk[c] = 0.0f;
          for (long r = 0; r < dh; ++r) dq[h * dh + r] = 0.0f;
          continue;
        }
        combine_rows(dctx + h * dh, a.wv + h * dh * d, dh, d, dmixed);  // dmixed = W_v,hᵀ dctx_h
        // Through the dropout and the softmax: dalpha_l = drop'(dmixed · x_l),
        // ds_l = alpha_l (dalpha_l − Σ alpha dalpha) scale.
        const std::uint32_t idx = a.index0 + static_cast<std::uint32_t>((row * H + h) * L);
        float rowdot = 0.0f;
        for (long l = 0; l < L; ++l) {
          const float da = alpha[l] == 0.0f ? 0.0f : drop.apply(dot(dmixed, keys + l * d, d), idx + static_cast<std::uint32_t>(l));
          a.scratch[(row * H + h) * L + l] = da;
          rowdot = fmaf1(da, alpha[l], rowdot);
        }
        const float* dalpha = a.scratch + (row * H + h) * L;
        for (long c = 0; c < d; c += 16) {
          const long w = min_l(16, d - c);
          V acc = zero();
          for (long l = 0; l < L; ++l) {
            if (alpha[l] == 0.0f) continue;
            const float ds = alpha[l] * (dalpha[l] - rowdot) * a.scale;
            const float wt = drop.apply(alpha[l], idx + static_cast<std::uint32_t>(l));
            acc = fma(set1(ds), loadn(keys + l * d + c, w), acc);
            float* dk = dkeys + l * d + c;
            V g = fma(set1(wt), loadn(dmixed + c, w), loadn(dk, w));
            g = fma(set1(ds), loadn(qk + c, w), g);
            storen(dk, g, w);
          }
          storen(dqk + c, acc, w);
        }
        // dQ_h = W_k,h dqk.
        for (long r = 0; r < dh; ++r) dq[h * dh + r] = dot(a.wk + (h * dh + r) * d, dqk, d);
      }
    }
  }
}

// ------------------------------------------------------------------ the table

constexpr KernelTable make_table() {
  return KernelTable{kIsaName,           kPanel,           isa_pack,           isa_gemm,       isa_gemm_tn,
                     k_reduce_rows,      k_column_dots,    k_dropout,          k_attention_forward,
                     k_attention_backward, k_gru_forward,  k_gru_backward,     k_head_forward, k_head_backward,
                     k_layer_norm_forward, k_layer_norm_backward, k_unary,     k_adam,
                     k_key_attention_forward, k_key_attention_backward};
}

}  // namespace
