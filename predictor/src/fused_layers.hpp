#pragma once
// Linear and layer-norm layers as autograd functions whose parameter gradients are ordered sums
// over rows (the same bits for any thread count; LibTorch's own reduce in chunks that follow the
// thread count). Linear layers run on the packed GEMM kernels (predictor/ sources only: LibTorch).

#include <torch/torch.h>

namespace interplay::predictor {

/// y = x Wᵀ + b over the last dimension of x (any leading shape), float32 on AVX-512 kernels;
/// anywhere else (another dtype, no AVX-512) LibTorch's linear.
torch::Tensor fused_linear(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias);

/// LayerNorm over the last dimension (PyTorch's: biased variance, eps inside the square root),
/// float32 or float64.
torch::Tensor fused_layer_norm(const torch::Tensor& x, const torch::Tensor& gamma, const torch::Tensor& beta, double eps);

}  // namespace interplay::predictor
