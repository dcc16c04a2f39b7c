#pragma once
// A row-major GEMM with bias for the decoder's hidden-state product, with a runtime choice of
// kernel (AVX-512 when the CPU has it).

namespace interplay::predictor {

/// C (m x n) = A (m x k) B (k x n) + bias (n); AVX-512 build, call only when avx512_available().
void gemm_bias_avx512(const float* a, long m, long k, const float* b, long n, const float* bias, float* c);

inline bool avx512_available() {
  static const bool ok = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
                         __builtin_cpu_supports("avx512dq");
  return ok;
}

}  // namespace interplay::predictor
