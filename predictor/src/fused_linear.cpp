// Linear layers on the packed GEMM kernels. Forward: y = x Wᵀ + b with Wᵀ packed once per call.
// Backward: dx = dy W (W packed), dW = dyᵀ x as one product over all rows (x packed), db the
// ordered column sums. Every output row, and every weight-gradient entry, is summed in the same
// order whatever the split among threads.

#include "fused_linear.hpp"

#include <ATen/Parallel.h>

#include "kernels.hpp"

namespace interplay::predictor {

namespace {

using torch::Tensor;
using torch::autograd::AutogradContext;
using torch::autograd::variable_list;
namespace k = kernels;

constexpr int64_t kRowGrain = 48;  // rows per thread at least (8 register tiles)

// y (rows, n) = a (rows, kk) · B, rows split among threads.
void rows_times(const float* a, long rows, long kk, const k::PackedB<float>& b, float* y, const float* bias) {
  at::parallel_for(0, rows, kRowGrain, [&](int64_t r0, int64_t r1) {
    k::gemm<float>(r1 - r0, a + r0 * kk, kk, b, y + r0 * b.n, b.n, bias, false);
  });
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
    at::parallel_for(0, out, 16, [&](int64_t m0, int64_t m1) { k::gemm_tn<float>(m1 - m0, g + m0, out, xp, dwp + m0 * in, in); });
    Tensor db = torch::empty({out}, w.options());
    const Tensor ones = torch::ones({rows}, w.options());
    float* dbp = db.data_ptr<float>();
    at::parallel_for(0, (out + 31) / 32, 1, [&](int64_t b0, int64_t b1) {
      const long j0 = b0 * 32, j1 = std::min<long>(out, b1 * 32);
      k::reduce_rows<float>(rows, g + j0, out, j1 - j0, ones.data_ptr<float>(), 1, 1, dbp + j0);
    });
    return {dx, dw, db};
  }
};

}  // namespace

Tensor fused_linear(const Tensor& x, const Tensor& weight, const Tensor& bias) {
  if (x.scalar_type() != torch::kFloat || k::active_isa() != k::Isa::kAvx512 || !bias.defined())
    return torch::nn::functional::linear(x, weight, bias);
  return FusedLinear::apply(x, weight, bias);
}

}  // namespace interplay::predictor
