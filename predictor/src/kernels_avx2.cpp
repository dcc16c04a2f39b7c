// The AVX2 + FMA kernel set: the generic kernels (kernels_generic.hpp) on two ymm registers per
// 16-lane vector, and a GEMM register tile of 6 x 16 (12 ymm accumulators: AVX2 has 16
// registers). Built with AVX2 and FMA enabled; runs only where the CPU reports both. Everything in
// it has internal linkage but the table.
//
// Each GEMM output is one FMA chain over k in order, as in kernels_avx512.cpp: the two sets give
// the same bits.

#include <immintrin.h>

#include <cstdlib>

#include "simd_avx2.hpp"

namespace {

constexpr long kPanel = 16;  // columns of a packed panel and of the register tile
constexpr long kMR = 6;
constexpr long kKC = 384;    // a panel slice of 384 x 16 floats is 24 KiB

}  // namespace

#include "gemm_parts.hpp"

namespace {

template <int MR, bool TA>
inline __attribute__((always_inline)) void tile(long kc, const float* a, long lda, const float* bp, float* c, long ldc, long cols,
                                               bool load_c, const float* bias) {
  const __m256i m0 = first8(cols), m1 = first8(cols - 8);
#define IPL_ROW(i) __m256 c##i##0, c##i##1;
  IPL_ROW(0) IPL_ROW(1) IPL_ROW(2) IPL_ROW(3) IPL_ROW(4) IPL_ROW(5)
#undef IPL_ROW
#define IPL_INIT(i)                                                  \
  if (MR > i && load_c) {                                            \
    c##i##0 = _mm256_maskload_ps(c + i * ldc, m0);                   \
    c##i##1 = _mm256_maskload_ps(c + i * ldc + 8, m1);               \
  } else if (MR > i && bias) {                                       \
    c##i##0 = _mm256_maskload_ps(bias, m0);                          \
    c##i##1 = _mm256_maskload_ps(bias + 8, m1);                      \
  } else {                                                           \
    c##i##0 = c##i##1 = _mm256_setzero_ps();                         \
  }
  IPL_INIT(0) IPL_INIT(1) IPL_INIT(2) IPL_INIT(3) IPL_INIT(4) IPL_INIT(5)
#undef IPL_INIT
  for (long k = 0; k < kc; ++k) {
    const float* b = bp + k * kPanel;
    const __m256 b0 = _mm256_load_ps(b), b1 = _mm256_load_ps(b + 8);
#define IPL_FMA(i)                                                          \
  if (MR > i) {                                                             \
    const __m256 ai = _mm256_broadcast_ss(TA ? a + k * lda + i : a + i * lda + k); \
    c##i##0 = _mm256_fmadd_ps(ai, b0, c##i##0);                             \
    c##i##1 = _mm256_fmadd_ps(ai, b1, c##i##1);                             \
  }
    IPL_FMA(0) IPL_FMA(1) IPL_FMA(2) IPL_FMA(3) IPL_FMA(4) IPL_FMA(5)
#undef IPL_FMA
  }
#define IPL_STORE(i)                                  \
  if (MR > i) {                                       \
    _mm256_maskstore_ps(c + i * ldc, m0, c##i##0);    \
    _mm256_maskstore_ps(c + i * ldc + 8, m1, c##i##1); \
  }
  IPL_STORE(0) IPL_STORE(1) IPL_STORE(2) IPL_STORE(3) IPL_STORE(4) IPL_STORE(5)
#undef IPL_STORE
}

template <bool TA>
void tile_rows(long mr, long kc, const float* a, long lda, const float* bp, float* c, long ldc, long cols, bool load_c,
               const float* bias) {
  switch (mr) {
    case 6: tile<6, TA>(kc, a, lda, bp, c, ldc, cols, load_c, bias); break;
    case 5: tile<5, TA>(kc, a, lda, bp, c, ldc, cols, load_c, bias); break;
    case 4: tile<4, TA>(kc, a, lda, bp, c, ldc, cols, load_c, bias); break;
    case 3: tile<3, TA>(kc, a, lda, bp, c, ldc, cols, load_c, bias); break;
    case 2: tile<2, TA>(kc, a, lda, bp, c, ldc, cols, load_c, bias); break;
    default: tile<1, TA>(kc, a, lda, bp, c, ldc, cols, load_c, bias); break;
  }
}

void isa_gemm(long m, const float* a, long lda, const float* bp, long k, long n, float* c, long ldc, const float* bias,
              bool accumulate) {
  if (k == 0) return no_terms(m, n, c, ldc, bias, accumulate);
  for (long k0 = 0; k0 < k; k0 += kKC) {
    const long kc = minl(kKC, k - k0);
    const bool load_c = accumulate || k0 > 0;
    for (long p = 0; p < panels(n); ++p) {
      const long cols = n - p * kPanel;
      const float* slice = bp + (p * k + k0) * kPanel;
      const float* bias_p = !load_c && bias ? bias + p * kPanel : nullptr;
      for (long i0 = 0; i0 < m; i0 += kMR)
        tile_rows<false>(minl(kMR, m - i0), kc, a + i0 * lda + k0, lda, slice, c + i0 * ldc + p * kPanel, ldc, cols, load_c, bias_p);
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
      const long cols = n - p * kPanel;
      const float* slice = bp + (p * k + k0) * kPanel;
      for (long t = 0; t < tiles; ++t) {
        const long i0 = t * kMR;
        tile_rows<true>(minl(kMR, m - i0), kc, ap + t * kMR * kc, kMR, slice, c + i0 * ldc + p * kPanel, ldc, cols, k0 > 0, nullptr);
      }
    }
  }
  std::free(ap);
}

}  // namespace

#include "kernels_generic.hpp"

namespace interplay::predictor::kernels {
const KernelTable kAvx2Table = make_table();
}  // namespace interplay::predictor::kernels
