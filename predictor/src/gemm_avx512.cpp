// C = A B + bias for row-major float matrices, compiled for AVX-512 (this file only) and called
// only when the CPU has it. In this environment OpenBLAS is pinned to its Haswell (AVX2) kernels
// (OPENBLAS_CORETYPE), which measured ~100 GFLOP/s on the decoder's 105 x 384 x 1152 product;
// Eigen's AVX-512 kernels measured ~180 GFLOP/s on the same product.

#include "gemm.hpp"

#include <Eigen/Core>

namespace interplay::predictor {

namespace {
using RowMat = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
}

void gemm_bias_avx512(const float* a, long m, long k, const float* b, long n, const float* bias, float* c) {
  const Eigen::Map<const RowMat> A(a, m, k), B(b, k, n);
  Eigen::Map<RowMat> C(c, m, n);
  C.noalias() = A * B;
  C.rowwise() += Eigen::Map<const Eigen::RowVectorXf>(bias, n);
}

}  // namespace interplay::predictor
