#pragma once
// A linear layer (y = x Wᵀ + b) whose forward and backward run on the packed GEMM kernels, rows
// split among threads (predictor/ sources only: includes LibTorch).

#include <torch/torch.h>

namespace interplay::predictor {

/// y = x Wᵀ + b over the last dimension of x (any leading shape), float32 on AVX-512 kernels;
/// anywhere else (another dtype, no AVX-512) LibTorch's linear.
torch::Tensor fused_linear(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias);

}  // namespace interplay::predictor
