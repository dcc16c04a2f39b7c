// Linear layers on the packed GEMM kernels, and LayerNorm with ordered parameter-gradient sums.
// Forward: y = x Wᵀ + b with Wᵀ packed once per call.
// Backward: dx = dy W (W packed), dW = dyᵀ x as one product over all rows (x packed), db the
// ordered column sums. Every output row, and every weight-gradient entry, is summed in the same
// order whatever the split among threads.

#include "fused_layers.hpp"

#include <ATen/Parallel.h>

#include "kernels.hpp"

namespace interplay::predictor {

namespace {

using torch::Tensor;
using torch::autograd::AutogradContext;
using torch::autograd::variable_list;
namespace k = kernels;

constexpr int64_t kRowGrain = 48;  // rows per thread at least (8 register tiles)
constexpr long kPortableGrain = 256;  // rows per BLAS call on the portable path (fixed: see split_rows)

// Column sums of a (rows, n) contiguous tensor, each summed over rows in order.
Tensor column_sums(const Tensor& a) {
  const Tensor x = a.contiguous();
  const long n = x.size(-1), rows = x.numel() / n;
  Tensor out = torch::empty({n}, x.options());
  const Tensor ones = torch::ones({rows}, x.options());
  AT_DISPATCH_FLOATING_TYPES(x.scalar_type(), "column_sums", [&] {
    scalar_t* o = out.data_ptr<scalar_t>();
    const scalar_t* p = x.data_ptr<scalar_t>();
    at::parallel_for(0, (n + 31) / 32, 1, [&](int64_t b0, int64_t b1) {
      const long j0 = b0 * 32, j1 = std::min<long>(n, b1 * 32);
      k::reduce_rows<scalar_t>(rows, p + j0, n, j1 - j0, ones.data_ptr<scalar_t>(), 1, 1, o + j0);
    });
  });
  return out;
}

// Splits [0, rows) among the threads. The AVX-512 kernels compute every row alike however many
// rows a call has; the portable path multiplies through LibTorch (BLAS), whose result for a row
// can depend on the call's shape, so there every call gets a fixed block of `grain` rows.
template <class F>
void split_rows(long rows, long grain, F&& f) {
  if (k::active_isa() == k::Isa::kAvx512) {
    at::parallel_for(0, rows, grain, [&](int64_t r0, int64_t r1) { f(static_cast<long>(r0), static_cast<long>(r1)); });
    return;
  }
  grain = std::max(grain, kPortableGrain);  // BLAS works best on larger blocks
  at::parallel_for(0, (rows + grain - 1) / grain, 1, [&](int64_t b0, int64_t b1) {
    for (int64_t b = b0; b < b1; ++b) f(static_cast<long>(b) * grain, std::min<long>(rows, (static_cast<long>(b) + 1) * grain));
  });
}

// y (rows, n) = a (rows, kk) · B, rows split among threads.
void rows_times(const float* a, long rows, long kk, const k::PackedB<float>& b, float* y, const float* bias) {
  split_rows(rows, kRowGrain, [&](long r0, long r1) { k::gemm<float>(r1 - r0, a + r0 * kk, kk, b, y + r0 * b.n, b.n, bias, false); });
}

class FusedLinear : public torch::autograd::Function<FusedLinear> {
 public:
  static Tensor forward(AutogradContext* ctx, Tensor x, Tensor w, Tensor b) {
    const Tensor xc = x.contiguous(), wc = w.contiguous(), bc = b.contiguous();
    const long in = w.size(1), out = w.size(0), rows = xc.numel() / in;
    const auto wt = k::pack<float>(wc.data_ptr<float>(), in, in, out, true);
    std::vector<int64_t> shape = x.sizes().vec();
    shape.back() = out;
    Tensor y = torch::empty(shape, x.options());
    rows_times(xc.data_ptr<float>(), rows, in, wt, y.data_ptr<float>(), bc.data_ptr<float>());
    ctx->save_for_backward({xc, wc});
    return y;
  }

  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    const auto saved = ctx->get_saved_variables();
    const Tensor &x = saved[0], &w = saved[1];
    const long in = w.size(1), out = w.size(0), rows = x.numel() / in;
    const Tensor dy = grads[0].contiguous();
    const float* g = dy.data_ptr<float>();
    Tensor dx;
    if (ctx->needs_input_grad(0)) {
      dx = torch::empty_like(x);
      const auto wp = k::pack<float>(w.data_ptr<float>(), in, out, in, false);
      rows_times(g, rows, out, wp, dx.data_ptr<float>(), nullptr);
    }
    Tensor dw = torch::empty({out, in}, w.options());
    const auto xp = k::pack<float>(x.data_ptr<float>(), in, rows, in, false);
    float* dwp = dw.data_ptr<float>();
    split_rows(out, 16, [&](long m0, long m1) { k::gemm_tn<float>(m1 - m0, g + m0, out, xp, dwp + m0 * in, in); });
    return {dx, dw, column_sums(dy)};
  }
};

class FusedLayerNorm : public torch::autograd::Function<FusedLayerNorm> {
 public:
  static Tensor forward(AutogradContext* ctx, Tensor x, Tensor gamma, Tensor beta, double eps) {
    const Tensor mu = x.mean(-1, true);
    const Tensor xc = x - mu;
    const Tensor rstd = ((xc * xc).mean(-1, true) + eps).rsqrt();
    const Tensor xhat = xc * rstd;
    ctx->save_for_backward({xhat, rstd, gamma});
    return xhat * gamma + beta;
  }
  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    const auto saved = ctx->get_saved_variables();
    const Tensor &xhat = saved[0], &rstd = saved[1], &gamma = saved[2];
    const Tensor& dy = grads[0];
    const Tensor dxhat = dy * gamma;
    const Tensor dx = rstd * (dxhat - dxhat.mean(-1, true) - xhat * (dxhat * xhat).mean(-1, true));
    return {dx, column_sums(dy * xhat), column_sums(dy), Tensor()};
  }
};

}  // namespace

Tensor fused_layer_norm(const Tensor& x, const Tensor& gamma, const Tensor& beta, double eps) {
  return FusedLayerNorm::apply(x, gamma, beta, eps);
}

Tensor fused_linear(const Tensor& x, const Tensor& weight, const Tensor& bias) {
  // Also on the portable path: LibTorch's own linear sums its gradients (dW over the rows, db) in
  // an order that changes with the thread count.
  if (x.scalar_type() != torch::kFloat || !bias.defined()) return torch::nn::functional::linear(x, weight, bias);
  return FusedLinear::apply(x, weight, bias);
}

}  // namespace interplay::predictor
