#pragma once
// Layers and operations whose results do not depend on the CPU or the thread count, as autograd
// functions over the kernel sets (predictor/ and learn/ sources only: LibTorch). LibTorch itself
// is used here only for what it computes exactly on every CPU (copies, indexing, and single IEEE
// operations per element: +, -, *, /, min, max, relu, where); everything that sums, multiplies
// matrices or evaluates a transcendental runs on the kernels, forward and backward. In particular
// no parameter that is broadcast may reach LibTorch's broadcasting (its backward is an ATen sum,
// whose order follows the vector width): broadcast() is the ordered form.
//
// float32 throughout; the double fallbacks (LibTorch's own ops) exist for the finite-difference
// tests only.

#include <torch/torch.h>

#include <map>
#include <memory>
#include <mutex>
#include <tuple>

#include "kernels.hpp"

namespace interplay::predictor {

/// The packed transposes of linear layers' weights, kept between calls where no gradient is
/// recorded (planning, where weights stay put), per weight and kernel set. Its owner clears it
/// whenever the weights may change.
class PackCache {
 public:
  const kernels::PackedB<float>& transposed(const torch::Tensor& weight);
  void clear();

 private:
  struct Key {
    const void* data;
    int64_t rows, cols;
    const kernels::KernelTable* set;
    bool operator<(const Key& o) const { return std::tie(data, rows, cols, set) < std::tie(o.data, o.rows, o.cols, o.set); }
  };
  std::mutex mutex_;
  std::map<Key, std::unique_ptr<kernels::PackedB<float>>> packs_;
};

/// y = x Wᵀ + b over the last dimension of x (any leading shape). With a cache and no gradient
/// recorded, Wᵀ is packed once and kept there.
torch::Tensor fused_linear(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias, PackCache* cache = nullptr);

/// LayerNorm over the last dimension (PyTorch's definition: biased variance, eps inside the root).
torch::Tensor fused_layer_norm(const torch::Tensor& x, const torch::Tensor& gamma, const torch::Tensor& beta, double eps);

/// Element-wise sigmoid, tanh, exp and softplus on the kernels' polynomials.
torch::Tensor det_sigmoid(const torch::Tensor& x);
torch::Tensor det_tanh(const torch::Tensor& x);
torch::Tensor det_exp(const torch::Tensor& x);
torch::Tensor det_softplus(const torch::Tensor& x);

/// log_softmax over the last dimension.
torch::Tensor det_log_softmax(const torch::Tensor& x);

/// Sum over the last dimension, in order (keepdim false).
torch::Tensor det_sum_last(const torch::Tensor& x);

/// The mean of every element (a 0-d tensor): a double sum in order, then / n.
torch::Tensor det_mean(const torch::Tensor& x);

/// x with a new dimension `dim` of `size` copies (x.unsqueeze(dim).expand): its gradient is the
/// sum over the copies in order.
torch::Tensor broadcast(const torch::Tensor& x, int64_t dim, int64_t size);

/// x.index_select(0, index) whose gradient adds rows back in index order.
torch::Tensor gather_rows(const torch::Tensor& x, const torch::Tensor& index);

/// The sin/cos positional table (length, dim) of the reference's PositionalEncoding:
/// pe[pos, 2i] = sin(pos / 10000^(2i/dim)), pe[pos, 2i+1] = cos(...), in double without libm
/// (kernels::det_sin), rounded to float.
torch::Tensor positional_table(int64_t length, int64_t dim);

/// Column sums of a contiguous tensor over all leading dimensions (each an ordered chain).
torch::Tensor column_sums(const torch::Tensor& a);

}  // namespace interplay::predictor
