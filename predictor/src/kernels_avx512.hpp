#pragma once
// The AVX-512 float kernels (kernels_avx512.cpp, the only file built with AVX-512 enabled). Call
// them only through kernels.hpp, which checks the CPU first.

#include "kernels.hpp"

namespace interplay::predictor::kernels::avx512 {

/// Floats of B (k x n) packed as panels of 64 columns.
long packed_size(long k, long n);
void pack(const float* b, long ldb, long k, long n, bool transposed, float* out);
void gemm(long m, const float* a, long lda, const float* packed, long k, long n, float* c, long ldc, const float* bias,
          bool accumulate);
void gemm_tn(long m, const float* a, long lda, const float* packed, long k, long n, float* c, long ldc);
void reduce_rows(long k, const float* a, long lda, long m, const float* z, long ldz, long nz, float* out);
void dropout(long n, const float* x, float* y, Dropout drop, std::uint32_t index0);
void attention_forward(const AttentionItem<float>& a);  ///< d == 16
void attention_backward(const AttentionItem<float>& a); ///< d == 16
void gru_forward(const GruForward<float>& a);
void head_forward(const HeadForward<float>& a);
void head_backward(const HeadBackward<float>& a);
void gru_backward(const GruBackward<float>& a);

}  // namespace interplay::predictor::kernels::avx512
