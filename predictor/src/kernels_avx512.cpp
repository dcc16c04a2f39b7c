// The AVX-512 kernel set: the generic kernels (kernels_generic.hpp) on one zmm register per
// 16-lane vector, and a GEMM register tile of 6 x 64. The only file built with AVX-512 enabled; it
// runs only where the CPU reports AVX-512 F, VL, DQ and BW (kernels.cpp decides). Everything in it
// has internal linkage but the table.
//
// GEMM: a 6 x 64 tile (24 zmm accumulators, 4 loads of B and 6 broadcasts of A per k), B packed
// once into 64-column panels, k blocked by 384 (a 96 KiB panel slice, read from L2) while all row tiles
// pass over it. Each output is one FMA chain over k in order (a k block reloads the partial sum and
// continues it), the order every kernel set follows.

#include <cstdlib>

#include "simd_avx512.hpp"

namespace {

constexpr long kPanel = 64;  // columns of a packed panel and of the register tile
constexpr long kMR = 6;      // rows of the register tile
constexpr long kKC = 384;    // k block: a panel slice of 384 x 64 floats is 96 KiB (from L2; measured faster than 128)

}  // namespace

#include "gemm_parts.hpp"

namespace {

// Store masks for the four 16-float vectors of a panel whose first column is `col0`.
inline void column_masks(long n, long col0, __mmask16 mk[4]) {
  for (int v = 0; v < 4; ++v) mk[v] = first(n - (col0 + 16 * v));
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
    const float* b = bp + k * kPanel;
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

void isa_gemm(long m, const float* a, long lda, const float* bp, long k, long n, float* c, long ldc, const float* bias,
              bool accumulate) {
  if (k == 0) return no_terms(m, n, c, ldc, bias, accumulate);
  for (long k0 = 0; k0 < k; k0 += kKC) {
    const long kc = minl(kKC, k - k0);
    const bool load_c = accumulate || k0 > 0;
    for (long p = 0; p < panels(n); ++p) {
      __mmask16 mk[4];
      column_masks(n, p * kPanel, mk);
      const float* slice = bp + (p * k + k0) * kPanel;
      const float* bias_p = !load_c && bias ? bias + p * kPanel : nullptr;
      for (long i0 = 0; i0 < m; i0 += kMR)
        tile_rows<false>(minl(kMR, m - i0), kc, a + i0 * lda + k0, lda, slice, c + i0 * ldc + p * kPanel, ldc, mk, load_c, bias_p);
    }
  }
}

void isa_gemm_tn(long m, const float* a, long lda, const float* bp, long k, long n, float* c, long ldc) {
  if (k == 0) return no_terms(m, n, c, ldc, nullptr, false);
  const long tiles = (m + kMR - 1) / kMR;
  auto* ap = static_cast<float*>(std::aligned_alloc(64, static_cast<std::size_t>(((tiles * kMR * kKC * 4) + 63) / 64 * 64)));
  for (long k0 = 0; k0 < k; k0 += kKC) {
    const long kc = minl(kKC, k - k0);
    pack_at_tiles<kMR>(m, a, lda, k0, kc, ap);
    for (long p = 0; p < panels(n); ++p) {
      __mmask16 mk[4];
      column_masks(n, p * kPanel, mk);
      const float* slice = bp + (p * k + k0) * kPanel;
      for (long t = 0; t < tiles; ++t) {
        const long i0 = t * kMR;
        tile_rows<true>(minl(kMR, m - i0), kc, ap + t * kMR * kc, kMR, slice, c + i0 * ldc + p * kPanel, ldc, mk, k0 > 0, nullptr);
      }
    }
  }
  std::free(ap);
}

}  // namespace

#include "kernels_generic.hpp"

namespace interplay::predictor::kernels {
const KernelTable kAvx512Table = make_table();
}  // namespace interplay::predictor::kernels
