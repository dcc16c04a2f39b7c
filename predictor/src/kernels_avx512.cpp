// AVX-512 float kernels of the fused decoder. This is the only file compiled with AVX-512 enabled;
// it runs only where the CPU reports it (kernels.cpp decides). It uses intrinsics and C functions
// only — no inline function or template shared with other files — so the linker can never pick an
// AVX-512 copy of common code for a CPU without it.
//
// GEMM: a 6 x 64 register tile (24 zmm accumulators, 4 loads of B and 6 broadcasts of A per k),
// B packed once into 64-column panels, k blocked by 128 so a panel's slice stays in L1 while all
// row tiles pass over it. Measured ~150 GFLOP/s on one core for the decoder's 160 x 384 x 1152
// product, against ~100 for OpenBLAS and ~135 for Eigen on the same machine.
//
// exp: Cephes' expf reduction and polynomial (about 1 ulp) with scalef; tanh and ELU go through
// an expm1 that is exact near 0.

#include "kernels_avx512.hpp"

#include <immintrin.h>

#include <cstdint>
#include <cstdlib>

namespace interplay::predictor::kernels::avx512 {

namespace {

constexpr long kNR = 64;   // columns of a packed panel and of the register tile
constexpr long kMR = 6;    // rows of the register tile
constexpr long kKC = 128;  // k block: a panel slice of 128 x 64 floats is 32 KiB

inline long min_l(long a, long b) { return a < b ? a : b; }
inline long panels(long n) { return (n + kNR - 1) / kNR; }

// Store masks for the four 16-float vectors of a panel whose first column is `col0`.
inline void column_masks(long n, long col0, __mmask16 mk[4]) {
  for (int v = 0; v < 4; ++v) {
    const long rem = n - (col0 + 16 * v);
    mk[v] = rem >= 16 ? static_cast<__mmask16>(0xFFFF) : rem <= 0 ? static_cast<__mmask16>(0) : static_cast<__mmask16>((1u << rem) - 1u);
  }
}

// C tile (MR x 64) = A (MR x kc) · B slice (kc x 64) [+ C or bias]. A is read at a[i*lda + k]
// (row-major) or, for TA, at a[k*lda + i] (a packed or transposed operand). Named accumulators:
// an array of vectors is spilled to the stack by GCC 12.
template <int MR, bool TA>
inline __attribute__((always_inline)) void tile(long kc, const float* a, long lda, const float* bp, float* c, long ldc,
                                               const __mmask16* mk, bool load_c, const float* bias) {
#define IPL_ROW(i) __m512 c##i##0, c##i##1, c##i##2, c##i##3;
  IPL_ROW(0) IPL_ROW(1) IPL_ROW(2) IPL_ROW(3) IPL_ROW(4) IPL_ROW(5)
#undef IPL_ROW
#define IPL_INIT(i)                                                                                                   \
  if (MR > i && load_c) {                                                                                             \
    c##i##0 = _mm512_maskz_loadu_ps(mk[0], c + i * ldc);                                                              \
    c##i##1 = _mm512_maskz_loadu_ps(mk[1], c + i * ldc + 16);                                                         \
    c##i##2 = _mm512_maskz_loadu_ps(mk[2], c + i * ldc + 32);                                                         \
    c##i##3 = _mm512_maskz_loadu_ps(mk[3], c + i * ldc + 48);                                                         \
  } else if (MR > i && bias) {                                                                                        \
    c##i##0 = _mm512_maskz_loadu_ps(mk[0], bias);                                                                     \
    c##i##1 = _mm512_maskz_loadu_ps(mk[1], bias + 16);                                                                \
    c##i##2 = _mm512_maskz_loadu_ps(mk[2], bias + 32);                                                                \
    c##i##3 = _mm512_maskz_loadu_ps(mk[3], bias + 48);                                                                \
  } else {                                                                                                            \
    c##i##0 = c##i##1 = c##i##2 = c##i##3 = _mm512_setzero_ps();                                                      \
  }
  IPL_INIT(0) IPL_INIT(1) IPL_INIT(2) IPL_INIT(3) IPL_INIT(4) IPL_INIT(5)
#undef IPL_INIT
  for (long k = 0; k < kc; ++k) {
    const float* b = bp + k * kNR;
    const __m512 b0 = _mm512_load_ps(b), b1 = _mm512_load_ps(b + 16), b2 = _mm512_load_ps(b + 32), b3 = _mm512_load_ps(b + 48);
#define IPL_FMA(i)                                                                                                    \
  if (MR > i) {                                                                                                       \
    const __m512 ai = _mm512_set1_ps(TA ? a[k * lda + i] : a[i * lda + k]);                                           \
    c##i##0 = _mm512_fmadd_ps(ai, b0, c##i##0);                                                                       \
    c##i##1 = _mm512_fmadd_ps(ai, b1, c##i##1);                                                                       \
    c##i##2 = _mm512_fmadd_ps(ai, b2, c##i##2);                                                                       \
    c##i##3 = _mm512_fmadd_ps(ai, b3, c##i##3);                                                                       \
  }
    IPL_FMA(0) IPL_FMA(1) IPL_FMA(2) IPL_FMA(3) IPL_FMA(4) IPL_FMA(5)
#undef IPL_FMA
  }
#define IPL_STORE(i)                                                                                                  \
  if (MR > i) {                                                                                                       \
    _mm512_mask_storeu_ps(c + i * ldc, mk[0], c##i##0);                                                               \
    _mm512_mask_storeu_ps(c + i * ldc + 16, mk[1], c##i##1);                                                          \
    _mm512_mask_storeu_ps(c + i * ldc + 32, mk[2], c##i##2);                                                          \
    _mm512_mask_storeu_ps(c + i * ldc + 48, mk[3], c##i##3);                                                          \
  }
  IPL_STORE(0) IPL_STORE(1) IPL_STORE(2) IPL_STORE(3) IPL_STORE(4) IPL_STORE(5)
#undef IPL_STORE
}

template <bool TA>
void tile_rows(long mr, long kc, const float* a, long lda, const float* bp, float* c, long ldc, const __mmask16* mk,
               bool load_c, const float* bias) {
  switch (mr) {
    case 6: tile<6, TA>(kc, a, lda, bp, c, ldc, mk, load_c, bias); break;
    case 5: tile<5, TA>(kc, a, lda, bp, c, ldc, mk, load_c, bias); break;
    case 4: tile<4, TA>(kc, a, lda, bp, c, ldc, mk, load_c, bias); break;
    case 3: tile<3, TA>(kc, a, lda, bp, c, ldc, mk, load_c, bias); break;
    case 2: tile<2, TA>(kc, a, lda, bp, c, ldc, mk, load_c, bias); break;
    default: tile<1, TA>(kc, a, lda, bp, c, ldc, mk, load_c, bias); break;
  }
}

// ------------------------------------------------------------------ element-wise math

inline __m512 set1(float x) { return _mm512_set1_ps(x); }

// exp(x) = 2^n exp(r), |r| <= ln2 / 2; returns exp(r) - 1 (exact near 0) and n.
inline __m512 exp_reduced(__m512 x, __m512& n) {
  x = _mm512_min_ps(_mm512_max_ps(x, set1(-87.3f)), set1(88.3f));
  n = _mm512_roundscale_ps(_mm512_mul_ps(x, set1(1.44269504088896341f)), _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
  __m512 r = _mm512_fnmadd_ps(n, set1(0.693359375f), x);
  r = _mm512_fnmadd_ps(n, set1(-2.12194440e-4f), r);
  __m512 q = set1(1.9875691500e-4f);
  q = _mm512_fmadd_ps(q, r, set1(1.3981999507e-3f));
  q = _mm512_fmadd_ps(q, r, set1(8.3334519073e-3f));
  q = _mm512_fmadd_ps(q, r, set1(4.1665795894e-2f));
  q = _mm512_fmadd_ps(q, r, set1(1.6666665459e-1f));
  q = _mm512_fmadd_ps(q, r, set1(5.0000001201e-1f));
  return _mm512_fmadd_ps(_mm512_mul_ps(r, r), q, r);
}

inline __m512 exp_v(__m512 x) {
  __m512 n;
  const __m512 t = exp_reduced(x, n);
  return _mm512_scalef_ps(_mm512_add_ps(t, set1(1.0f)), n);
}

inline __m512 expm1_v(__m512 x) {
  __m512 n;
  const __m512 t = exp_reduced(x, n);
  const __m512 p = _mm512_scalef_ps(set1(1.0f), n);  // 2^n
  return _mm512_fmadd_ps(t, p, _mm512_sub_ps(p, set1(1.0f)));
}

inline __m512 sigmoid_v(__m512 x) { return _mm512_div_ps(set1(1.0f), _mm512_add_ps(set1(1.0f), exp_v(_mm512_sub_ps(_mm512_setzero_ps(), x)))); }

inline __m512 tanh_v(__m512 x) {
  const __m512 e = expm1_v(_mm512_add_ps(x, x));
  return _mm512_div_ps(e, _mm512_add_ps(e, set1(2.0f)));
}

inline std::uint32_t threshold_of(float p) { return static_cast<std::uint32_t>(static_cast<double>(p) * 4294967296.0); }

// The keep mask of 16 consecutive elements from `index` (the formula of kernels::dropout_hash).
inline __mmask16 keep_mask(std::uint32_t index, std::uint32_t seed, std::uint32_t threshold) {
  const __m512i lanes = _mm512_set_epi32(15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0);
  __m512i x = _mm512_add_epi32(_mm512_set1_epi32(static_cast<int>(index)), lanes);
  x = _mm512_xor_si512(_mm512_mullo_epi32(x, _mm512_set1_epi32(static_cast<int>(0x9E3779B1u))), _mm512_set1_epi32(static_cast<int>(seed)));
  x = _mm512_xor_si512(x, _mm512_srli_epi32(x, 16));
  x = _mm512_mullo_epi32(x, _mm512_set1_epi32(static_cast<int>(0x85EBCA6Bu)));
  x = _mm512_xor_si512(x, _mm512_srli_epi32(x, 13));
  x = _mm512_mullo_epi32(x, _mm512_set1_epi32(static_cast<int>(0xC2B2AE35u)));
  x = _mm512_xor_si512(x, _mm512_srli_epi32(x, 16));
  return _mm512_cmpge_epu32_mask(x, _mm512_set1_epi32(static_cast<int>(threshold)));
}

inline __m512 load(const float* p) { return _mm512_loadu_ps(p); }
inline void store(float* p, __m512 v) { _mm512_storeu_ps(p, v); }

}  // namespace

long packed_size(long k, long n) { return panels(n) * kNR * k; }

void pack(const float* b, long ldb, long k, long n, bool transposed, float* out) {
  for (long p = 0; p < panels(n); ++p)
    for (long kk = 0; kk < k; ++kk) {
      float* o = out + (p * k + kk) * kNR;
      for (long j = 0; j < kNR; ++j) {
        const long col = p * kNR + j;
        o[j] = col < n ? (transposed ? b[col * ldb + kk] : b[kk * ldb + col]) : 0.0f;
      }
    }
}

void gemm(long m, const float* a, long lda, const float* bp, long k, long n, float* c, long ldc, const float* bias,
          bool accumulate) {
  for (long k0 = 0; k0 < k; k0 += kKC) {
    const long kc = min_l(kKC, k - k0);
    const bool load_c = accumulate || k0 > 0;
    for (long p = 0; p < panels(n); ++p) {
      __mmask16 mk[4];
      column_masks(n, p * kNR, mk);
      const float* slice = bp + (p * k + k0) * kNR;
      const float* bias_p = !load_c && bias ? bias + p * kNR : nullptr;
      for (long i0 = 0; i0 < m; i0 += kMR)
        tile_rows<false>(min_l(kMR, m - i0), kc, a + i0 * lda + k0, lda, slice, c + i0 * ldc + p * kNR, ldc, mk, load_c, bias_p);
    }
  }
}

void gemm_tn(long m, const float* a, long lda, const float* bp, long k, long n, float* c, long ldc) {
  // Aᵀ's row tiles are packed per k block (kc x 6, k-major), so the tile reads 6 contiguous floats
  // per k instead of 6 floats from rows lda apart.
  const long tiles = (m + kMR - 1) / kMR;
  auto* ap = static_cast<float*>(std::aligned_alloc(64, static_cast<std::size_t>(((tiles * kMR * kKC * 4) + 63) / 64 * 64)));
  for (long k0 = 0; k0 < k; k0 += kKC) {
    const long kc = min_l(kKC, k - k0);
    for (long t = 0; t < tiles; ++t) {
      float* o = ap + t * kMR * kc;
      const long i0 = t * kMR, mr = min_l(kMR, m - i0);
      for (long kk = 0; kk < kc; ++kk) {
        const float* row = a + (k0 + kk) * lda + i0;
        for (long i = 0; i < kMR; ++i) o[kk * kMR + i] = i < mr ? row[i] : 0.0f;
      }
    }
    for (long p = 0; p < panels(n); ++p) {
      __mmask16 mk[4];
      column_masks(n, p * kNR, mk);
      const float* slice = bp + (p * k + k0) * kNR;
      for (long t = 0; t < tiles; ++t) {
        const long i0 = t * kMR;
        tile_rows<true>(min_l(kMR, m - i0), kc, ap + t * kMR * kc, kMR, slice, c + i0 * ldc + p * kNR, ldc, mk, k0 > 0, nullptr);
      }
    }
  }
  std::free(ap);
}

namespace {

// NZ columns of Z against 32 columns of A (2 x NZ accumulators) over k rows, added to `out` when
// `accumulate` (out is NZ-major per column: out[j * NZ + c]).
template <int NZ>
void reduce_block(long k, const float* a, long lda, long width, const float* z, long ldz, float* out, bool accumulate) {
  const __mmask16 m0 = width >= 16 ? static_cast<__mmask16>(0xFFFF) : static_cast<__mmask16>((1u << width) - 1u);
  const __mmask16 m1 = width >= 32 ? static_cast<__mmask16>(0xFFFF)
                       : width <= 16 ? static_cast<__mmask16>(0)
                                     : static_cast<__mmask16>((1u << (width - 16)) - 1u);
  __m512 acc0[NZ], acc1[NZ];
#pragma GCC unroll 8
  for (int c = 0; c < NZ; ++c) acc0[c] = acc1[c] = _mm512_setzero_ps();
  for (long kk = 0; kk < k; ++kk) {
    const __m512 x0 = _mm512_maskz_loadu_ps(m0, a + kk * lda), x1 = _mm512_maskz_loadu_ps(m1, a + kk * lda + 16);
#pragma GCC unroll 8
    for (int c = 0; c < NZ; ++c) {
      const __m512 zc = _mm512_set1_ps(z[kk * ldz + c]);
      acc0[c] = _mm512_fmadd_ps(x0, zc, acc0[c]);
      acc1[c] = _mm512_fmadd_ps(x1, zc, acc1[c]);
    }
  }
  alignas(64) float t0[NZ][16], t1[NZ][16];
  for (int c = 0; c < NZ; ++c) {
    _mm512_store_ps(t0[c], acc0[c]);
    _mm512_store_ps(t1[c], acc1[c]);
  }
  for (long j = 0; j < width && j < 32; ++j)
    for (int c = 0; c < NZ; ++c) {
      const float v = j < 16 ? t0[c][j] : t1[c][j - 16];
      out[j * NZ + c] = accumulate ? out[j * NZ + c] + v : v;
    }
}

}  // namespace

void reduce_rows(long k, const float* a, long lda, long m, const float* z, long ldz, long nz, float* out) {
  // Rows in chunks so a chunk of A stays in cache while every column block passes over it; each
  // output is still the sum over rows in order (per chunk, then chunk by chunk).
  constexpr long kRows = 256;
  if (nz != 8 && nz != 4 && nz != 1) {
    for (long j = 0; j < m; ++j)
      for (long c = 0; c < nz; ++c) {
        float s = 0.0f;
        for (long kk = 0; kk < k; ++kk) s += a[kk * lda + j] * z[kk * ldz + c];
        out[j * nz + c] = s;
      }
    return;
  }
  for (long k0 = 0; k0 < k; k0 += kRows) {
    const long kc = min_l(kRows, k - k0);
    const float* ak = a + k0 * lda;
    const float* zk = z + k0 * ldz;
    for (long j0 = 0; j0 < m; j0 += 32) {
      const long w = min_l(32, m - j0);
      if (nz == 8) reduce_block<8>(kc, ak + j0, lda, w, zk, ldz, out + j0 * 8, k0 > 0);
      else if (nz == 4) reduce_block<4>(kc, ak + j0, lda, w, zk, ldz, out + j0 * 4, k0 > 0);
      else reduce_block<1>(kc, ak + j0, lda, w, zk, ldz, out + j0, k0 > 0);
    }
  }
}

void dropout(long n, const float* x, float* y, Dropout drop, std::uint32_t index0) {
  const std::uint32_t thr = threshold_of(drop.p);
  const __m512 scale = set1(1.0f / (1.0f - drop.p));
  for (long i = 0; i < n; i += 16) {
    const __mmask16 in = n - i >= 16 ? static_cast<__mmask16>(0xFFFF) : static_cast<__mmask16>((1u << (n - i)) - 1u);
    const __mmask16 keep = keep_mask(index0 + static_cast<std::uint32_t>(i), drop.seed, thr);
    _mm512_mask_storeu_ps(y + i, in, _mm512_maskz_mul_ps(keep, _mm512_maskz_loadu_ps(in, x + i), scale));
  }
}

namespace {

// kernels::dropout_hash, restated here so no inline function is shared with other files.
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
  float p, inv_keep;
  std::uint32_t seed, thr;
  float apply(float x, std::uint32_t index) const {
    if (p <= 0.0f) return x;
    return hash32(index, seed) >= thr ? x * inv_keep : 0.0f;
  }
};

Drop drop_of(const Dropout& d) { return {d.p, d.p > 0.0f ? 1.0f / (1.0f - d.p) : 1.0f, d.seed, threshold_of(d.p)}; }

inline __mmask16 tail(long n) { return n >= 16 ? static_cast<__mmask16>(0xFFFF) : static_cast<__mmask16>((1u << n) - 1u); }

}  // namespace

// One head is one zmm (d = 16): scores by a multiply and a horizontal sum per key, the softmax 16
// keys at a time, weighted values and all gradients by broadcast FMAs.
void attention_forward(const AttentionItem<float>& a) {
  const long E = a.heads * 16;
  const Drop drop = drop_of(a.drop);
  const __m512 ninf = set1(-__builtin_inff());
  for (long h = 0; h < a.heads; ++h)
    for (long i = 0; i < a.Lq; ++i) {
      const __m512 qv = load(a.q + i * a.ldq + h * 16);
      float* pi = a.p + (h * a.Lq + i) * a.Lk;
      float m = -__builtin_inff();
      for (long j = 0; j < a.Lk; ++j) {
        if (a.mask && a.mask[j]) {
          pi[j] = -__builtin_inff();
          continue;
        }
        pi[j] = _mm512_reduce_add_ps(_mm512_mul_ps(qv, load(a.k + j * a.ldkv + h * 16))) * a.scale;
        m = pi[j] > m ? pi[j] : m;
      }
      float* oi = a.out + i * E + h * 16;
      if (m == -__builtin_inff()) {
        for (long j = 0; j < a.Lk; ++j) pi[j] = 0.0f;
        store(oi, _mm512_setzero_ps());
        continue;
      }
      __m512 sum = _mm512_setzero_ps();
      for (long j = 0; j < a.Lk; j += 16) {
        const __mmask16 in = tail(a.Lk - j);
        const __m512 x = _mm512_mask_loadu_ps(ninf, in, pi + j);
        const __mmask16 live = _mm512_cmp_ps_mask(x, ninf, _CMP_NEQ_OQ);  // ignored keys weigh exactly 0
        const __m512 e = _mm512_maskz_mov_ps(live, exp_v(_mm512_sub_ps(x, set1(m))));
        _mm512_mask_storeu_ps(pi + j, in, e);
        sum = _mm512_add_ps(sum, e);
      }
      const float inv = 1.0f / _mm512_reduce_add_ps(sum);
      const std::uint32_t idx = a.index0 + static_cast<std::uint32_t>((h * a.Lq + i) * a.Lk);
      __m512 acc = _mm512_setzero_ps();
      for (long j = 0; j < a.Lk; ++j) {
        pi[j] *= inv;
        const float w = drop.apply(pi[j], idx + static_cast<std::uint32_t>(j));
        if (w != 0.0f) acc = _mm512_fmadd_ps(set1(w), load(a.v + j * a.ldkv + h * 16), acc);
      }
      store(oi, acc);
    }
}

void attention_backward(const AttentionItem<float>& a) {
  const long E = a.heads * 16;
  const Drop drop = drop_of(a.drop);
  for (long h = 0; h < a.heads; ++h) {
    for (long j = 0; j < a.Lk; ++j) {
      store(a.dk + j * a.ldkv + h * 16, _mm512_setzero_ps());
      store(a.dv + j * a.ldkv + h * 16, _mm512_setzero_ps());
    }
    for (long i = 0; i < a.Lq; ++i) {
      const float* pi = a.p + (h * a.Lq + i) * a.Lk;
      const __m512 gv = load(a.dout + i * E + h * 16);
      const __m512 qv = load(a.q + i * a.ldq + h * 16);
      const std::uint32_t idx = a.index0 + static_cast<std::uint32_t>((h * a.Lq + i) * a.Lk);
      float rowdot = 0.0f;
      for (long j = 0; j < a.Lk; ++j) {
        const float w = drop.apply(pi[j], idx + static_cast<std::uint32_t>(j));
        float* dvj = a.dv + j * a.ldkv + h * 16;
        store(dvj, _mm512_fmadd_ps(set1(w), gv, load(dvj)));
        const float dot = _mm512_reduce_add_ps(_mm512_mul_ps(gv, load(a.v + j * a.ldkv + h * 16)));
        a.scratch[j] = pi[j] == 0.0f ? 0.0f : drop.apply(dot, idx + static_cast<std::uint32_t>(j));  // through the dropout
        rowdot += a.scratch[j] * pi[j];
      }
      __m512 dq = _mm512_setzero_ps();
      for (long j = 0; j < a.Lk; ++j) {
        const float ds = pi[j] * (a.scratch[j] - rowdot) * a.scale;
        if (ds == 0.0f) continue;
        const __m512 dsv = set1(ds);
        dq = _mm512_fmadd_ps(dsv, load(a.k + j * a.ldkv + h * 16), dq);
        float* dkj = a.dk + j * a.ldkv + h * 16;
        store(dkj, _mm512_fmadd_ps(dsv, qv, load(dkj)));
      }
      store(a.dq + i * a.ldq + h * 16, dq);
    }
  }
}

void gru_forward(const GruForward<float>& g) {
  const long H = g.hidden;
  const std::uint32_t thr = threshold_of(g.drop.p);
  const __m512 scale = set1(g.drop.p > 0.0f ? 1.0f / (1.0f - g.drop.p) : 1.0f);
  for (long i = 0; i < g.rows; ++i) {
    const float* st = g.state + i * g.state_ld;
    const __m512 s0 = set1(st[0]), s1 = set1(st[1]), s2 = set1(st[2]);
    const float* pt = g.plan.data ? g.plan.data + g.plan.batch[i] * g.plan.ld : nullptr;
    const __m512 gv = set1(pt ? g.gate[i] : 0.0f);
    const float* gh = g.gh + i * 3 * H;
    const float* ws = g.w_state;
    const long o = i * H;
    for (long j = 0; j < H; j += 16) {
      __m512 gi[3];
      for (int q = 0; q < 3; ++q) {
        const long col = q * H + j;
        __m512 x = _mm512_fmadd_ps(s2, load(ws + 6 * H + col), load(g.c_state + col));
        x = _mm512_fmadd_ps(s1, load(ws + 3 * H + col), x);
        x = _mm512_fmadd_ps(s0, load(ws + col), x);
        if (pt) x = _mm512_fmadd_ps(gv, load(pt + col), x);
        gi[q] = x;
      }
      const __m512 r = sigmoid_v(_mm512_add_ps(gi[0], load(gh + j)));
      const __m512 z = sigmoid_v(_mm512_add_ps(gi[1], load(gh + H + j)));
      const __m512 ghn = load(gh + 2 * H + j);
      const __m512 n = tanh_v(_mm512_fmadd_ps(r, ghn, gi[2]));
      const __m512 h = _mm512_fmadd_ps(z, _mm512_sub_ps(load(g.h_prev + o + j), n), n);
      store(g.r + o + j, r);
      store(g.z + o + j, z);
      store(g.n + o + j, n);
      store(g.ghn + o + j, ghn);
      store(g.h + o + j, h);
      if (g.drop.p > 0.0f) {
        const __mmask16 keep = keep_mask(g.drop_index0 + static_cast<std::uint32_t>(o + j), g.drop.seed, thr);
        store(g.u + o + j, _mm512_maskz_mul_ps(keep, h, scale));
      } else {
        store(g.u + o + j, h);
      }
    }
  }
}

void head_forward(const HeadForward<float>& hf) {
  for (long i = 0; i < hf.rows; ++i) {
    float* a = hf.a + i * hf.width;
    __m512 acc0 = _mm512_setzero_ps(), acc1 = acc0, acc2 = acc0;
    for (long j = 0; j < hf.width; j += 16) {
      const __m512 x = load(a + j);
      const __m512 e = _mm512_mask_blend_ps(_mm512_cmp_ps_mask(x, _mm512_setzero_ps(), _CMP_GT_OQ), expm1_v(x), x);
      store(a + j, e);
      acc0 = _mm512_fmadd_ps(e, load(hf.w2 + j), acc0);
      acc1 = _mm512_fmadd_ps(e, load(hf.w2 + hf.width + j), acc1);
      acc2 = _mm512_fmadd_ps(e, load(hf.w2 + 2 * hf.width + j), acc2);
    }
    const float* sp = hf.s_prev + i * hf.s_prev_ld;
    float* sn = hf.s_next + i * hf.s_next_ld;
    sn[0] = _mm512_reduce_add_ps(acc0) + hf.b2[0] + sp[0];
    sn[1] = _mm512_reduce_add_ps(acc1) + hf.b2[1] + sp[1];
    sn[2] = _mm512_reduce_add_ps(acc2) + hf.b2[2] + sp[2];
  }
}

void head_backward(const HeadBackward<float>& hb) {
  for (long i = 0; i < hb.rows; ++i) {
    const float* ds = hb.ds + i * 3;
    const __m512 d0 = set1(ds[0]), d1 = set1(ds[1]), d2 = set1(ds[2]);
    for (long j = 0; j < hb.width; j += 16) {
      const __m512 e = load(hb.e + i * hb.width + j);
      __m512 de = _mm512_mul_ps(d0, load(hb.w2 + j));
      de = _mm512_fmadd_ps(d1, load(hb.w2 + hb.width + j), de);
      de = _mm512_fmadd_ps(d2, load(hb.w2 + 2 * hb.width + j), de);
      // elu'(a) = 1 for a > 0, else e^a = e + 1.
      const __m512 slope = _mm512_mask_blend_ps(_mm512_cmp_ps_mask(e, _mm512_setzero_ps(), _CMP_GT_OQ),
                                                _mm512_add_ps(e, set1(1.0f)), set1(1.0f));
      store(hb.da + i * hb.width + j, _mm512_mul_ps(de, slope));
    }
  }
}

void gru_backward(const GruBackward<float>& g) {
  const long H = g.hidden;
  const std::uint32_t thr = threshold_of(g.drop.p);
  const __m512 scale = set1(g.drop.p > 0.0f ? 1.0f / (1.0f - g.drop.p) : 1.0f);
  const __m512 one = set1(1.0f);
  const float* ws = g.w_state;
  for (long i = 0; i < g.rows; ++i) {
    const long o = i * H;
    const float* pt = g.plan.data ? g.plan.data + g.plan.batch[i] * g.plan.ld : nullptr;
    float* dgh = g.dgh + i * 3 * H;
    __m512 as0 = _mm512_setzero_ps(), as1 = as0, as2 = as0, ag = as0;
    for (long j = 0; j < H; j += 16) {
      __m512 du = load(g.du + o + j);
      if (g.drop.p > 0.0f) du = _mm512_maskz_mul_ps(keep_mask(g.drop_index0 + static_cast<std::uint32_t>(o + j), g.drop.seed, thr), du, scale);
      const __m512 dh = _mm512_add_ps(load(g.dh_next + o + j), du);
      const __m512 r = load(g.r + o + j), z = load(g.z + o + j), n = load(g.n + o + j);
      const __m512 dn = _mm512_mul_ps(dh, _mm512_sub_ps(one, z));
      const __m512 dz = _mm512_mul_ps(dh, _mm512_sub_ps(load(g.h_prev + o + j), n));
      const __m512 dpn = _mm512_mul_ps(dn, _mm512_fnmadd_ps(n, n, one));
      const __m512 dr = _mm512_mul_ps(dpn, load(g.ghn + o + j));
      const __m512 dpr = _mm512_mul_ps(_mm512_mul_ps(dr, r), _mm512_sub_ps(one, r));
      const __m512 dpz = _mm512_mul_ps(_mm512_mul_ps(dz, z), _mm512_sub_ps(one, z));
      store(dgh + j, dpr);
      store(dgh + H + j, dpz);
      store(dgh + 2 * H + j, _mm512_mul_ps(dpn, r));
      store(g.dgi_n + o + j, dpn);
      store(g.dh_prev + o + j, _mm512_mul_ps(dh, z));
      as0 = _mm512_fmadd_ps(dpr, load(ws + j), as0);
      as0 = _mm512_fmadd_ps(dpz, load(ws + H + j), as0);
      as0 = _mm512_fmadd_ps(dpn, load(ws + 2 * H + j), as0);
      as1 = _mm512_fmadd_ps(dpr, load(ws + 3 * H + j), as1);
      as1 = _mm512_fmadd_ps(dpz, load(ws + 4 * H + j), as1);
      as1 = _mm512_fmadd_ps(dpn, load(ws + 5 * H + j), as1);
      as2 = _mm512_fmadd_ps(dpr, load(ws + 6 * H + j), as2);
      as2 = _mm512_fmadd_ps(dpz, load(ws + 7 * H + j), as2);
      as2 = _mm512_fmadd_ps(dpn, load(ws + 8 * H + j), as2);
      if (pt) {
        ag = _mm512_fmadd_ps(dpr, load(pt + j), ag);
        ag = _mm512_fmadd_ps(dpz, load(pt + H + j), ag);
        ag = _mm512_fmadd_ps(dpn, load(pt + 2 * H + j), ag);
      }
    }
    float* ds = g.ds + i * 3;
    ds[0] += _mm512_reduce_add_ps(as0);
    ds[1] += _mm512_reduce_add_ps(as1);
    ds[2] += _mm512_reduce_add_ps(as2);
    if (pt) g.dgate[i] += _mm512_reduce_add_ps(ag);
  }
}

}  // namespace interplay::predictor::kernels::avx512
