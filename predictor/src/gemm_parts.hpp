#pragma once
// The parts of a kernel set's GEMM that are plain C++: packing B into panels of kPanel columns,
// the product with no terms, and the k-major packing of Aᵀ's row tiles for gemm_tn. Included by
// each kernels_{avx512,avx2,scalar}.cpp after it defines kPanel (and, for the tiles, kMR): internal
// linkage and no std templates, as kernels_generic.hpp, so no set links another's copy.

namespace {

inline long panels(long n) { return (n + kPanel - 1) / kPanel; }
inline long minl(long a, long b) { return a < b ? a : b; }

void isa_pack(const float* b, long ldb, long k, long n, bool transposed, float* out) {
  for (long p = 0; p < panels(n); ++p)
    for (long kk = 0; kk < k; ++kk) {
      float* o = out + (p * k + kk) * kPanel;
      for (long j = 0; j < kPanel; ++j) {
        const long col = p * kPanel + j;
        o[j] = col < n ? (transposed ? b[col * ldb + kk] : b[kk * ldb + col]) : 0.0f;
      }
    }
}

// C = the chain's start when there are no terms: zeros or the bias, or C itself when accumulating.
[[maybe_unused]] void no_terms(long m, long n, float* c, long ldc, const float* bias, bool accumulate) {
  if (accumulate) return;
  for (long i = 0; i < m; ++i)
    for (long j = 0; j < n; ++j) c[i * ldc + j] = bias ? bias[j] : 0.0f;
}

// Aᵀ's row tiles (mr rows of A's columns i0 ..) for k rows k0 .. k0 + kc, packed k-major (kc x MR,
// zeros past m), so a tile reads MR contiguous floats per k instead of MR floats lda apart.
template <long MR>
void pack_at_tiles(long m, const float* a, long lda, long k0, long kc, float* ap) {
  const long tiles = (m + MR - 1) / MR;
  for (long t = 0; t < tiles; ++t) {
    float* o = ap + t * MR * kc;
    const long i0 = t * MR, mr = minl(MR, m - i0);
    for (long kk = 0; kk < kc; ++kk) {
      const float* row = a + (k0 + kk) * lda + i0;
      for (long i = 0; i < MR; ++i) o[kk * MR + i] = i < mr ? row[i] : 0.0f;
    }
  }
}

}  // namespace
