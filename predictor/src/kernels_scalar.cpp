// The scalar kernel set, for any x86-64 CPU: the generic kernels (kernels_generic.hpp) on 16
// plain floats, and a GEMM with the same per-output FMA chains as the vector sets (one row and 16
// columns at a time). Slow by design: it is the fallback where no vector set runs, and the third
// witness in the tests that every set gives the same bits.

#include "simd_scalar.hpp"

namespace {

constexpr long kPanel = 16;

}  // namespace

#include "gemm_parts.hpp"

namespace {

void isa_gemm(long m, const float* a, long lda, const float* bp, long k, long n, float* c, long ldc, const float* bias,
              bool accumulate) {
  for (long i = 0; i < m; ++i)
    for (long p = 0; p < panels(n); ++p) {
      const long cols = n - p * kPanel;
      float* ci = c + i * ldc + p * kPanel;
      V acc = accumulate ? loadn(ci, cols) : bias ? loadn(bias + p * kPanel, cols) : zero();
      const float* slice = bp + p * k * kPanel;
      for (long kk = 0; kk < k; ++kk) acc = fma(set1(a[i * lda + kk]), load(slice + kk * kPanel), acc);
      storen(ci, acc, cols);
    }
}

void isa_gemm_tn(long m, const float* a, long lda, const float* bp, long k, long n, float* c, long ldc) {
  for (long i = 0; i < m; ++i)
    for (long p = 0; p < panels(n); ++p) {
      const long cols = n - p * kPanel;
      V acc = zero();
      const float* slice = bp + p * k * kPanel;
      for (long kk = 0; kk < k; ++kk) acc = fma(set1(a[kk * lda + i]), load(slice + kk * kPanel), acc);
      storen(c + i * ldc + p * kPanel, acc, cols);
    }
}

}  // namespace

#include "kernels_generic.hpp"

namespace interplay::predictor::kernels {
const KernelTable kScalarTable = make_table();
}  // namespace interplay::predictor::kernels
