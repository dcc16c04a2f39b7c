// Linear layers, LayerNorm and the element-wise operations of fused_layers.hpp as autograd
// functions over the kernels.
// Linear: forward y = x Wᵀ + b with Wᵀ packed once per call; backward dx = dy W (W packed),
// dW = dyᵀ x as one product over all rows (x packed), db the column sums. Every output is the
// kernels' chain in a fixed order, so any split of rows or columns among threads gives the same bits.

#include "fused_layers.hpp"

#include <ATen/Parallel.h>

#include <cmath>
#include <stdexcept>

#include "kernels.hpp"

namespace interplay::predictor {

namespace {

using torch::Tensor;
using torch::autograd::AutogradContext;
using torch::autograd::variable_list;
namespace k = kernels;

constexpr int64_t kRowGrain = 48;     // rows per thread at least (8 register tiles)
constexpr int64_t kElementGrain = 1 << 14;

bool is_float(const Tensor& t) { return t.scalar_type() == torch::kFloat; }

// y (rows, n) = a (rows, kk) · B, rows split among threads.
void rows_times(const float* a, long rows, long kk, const k::PackedB<float>& b, float* y, const float* bias) {
  at::parallel_for(0, rows, kRowGrain, [&](int64_t r0, int64_t r1) {
    k::gemm<float>(static_cast<long>(r1 - r0), a + r0 * kk, kk, b, y + r0 * b.n, b.n, bias, false);
  });
}

// f(i) for every element index, split among threads (element-wise, so any split is the same).
template <class F>
void each(int64_t n, F&& f) {
  at::parallel_for(0, n, kElementGrain, [&](int64_t b, int64_t e) {
    for (int64_t i = b; i < e; ++i) f(i);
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
    at::parallel_for(0, out, 16, [&](int64_t m0, int64_t m1) {
      k::gemm_tn<float>(static_cast<long>(m1 - m0), g + m0, out, xp, dwp + m0 * in, in);
    });
    return {dx, dw, column_sums(dy)};
  }
};

class FusedLayerNorm : public torch::autograd::Function<FusedLayerNorm> {
 public:
  static Tensor forward(AutogradContext* ctx, Tensor x, Tensor gamma, Tensor beta, double eps) {
    const Tensor xc = x.contiguous(), gc = gamma.contiguous(), bc = beta.contiguous();
    const long E = xc.size(-1), rows = xc.numel() / E;
    Tensor y = torch::empty_like(xc), xhat = torch::empty_like(xc), rstd = torch::empty({rows}, xc.options());
    at::parallel_for(0, rows, 64, [&](int64_t r0, int64_t r1) {
      k::LayerNormRows a;
      a.rows = static_cast<long>(r1 - r0);
      a.width = E;
      a.x = xc.data_ptr<float>() + r0 * E;
      a.gamma = gc.data_ptr<float>();
      a.beta = bc.data_ptr<float>();
      a.eps = static_cast<float>(eps);
      a.y = y.data_ptr<float>() + r0 * E;
      a.xhat = xhat.data_ptr<float>() + r0 * E;
      a.rstd = rstd.data_ptr<float>() + r0;
      k::layer_norm_forward(a);
    });
    ctx->save_for_backward({xhat, rstd, gc});
    return y;
  }
  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    const auto saved = ctx->get_saved_variables();
    const Tensor &xhat = saved[0], &rstd = saved[1], &gamma = saved[2];
    const Tensor dy = grads[0].contiguous();
    const long E = xhat.size(-1), rows = xhat.numel() / E;
    Tensor dx = torch::empty_like(xhat);
    at::parallel_for(0, rows, 64, [&](int64_t r0, int64_t r1) {
      k::LayerNormRows a;
      a.rows = static_cast<long>(r1 - r0);
      a.width = E;
      a.gamma = gamma.data_ptr<float>();
      a.xhat = xhat.data_ptr<float>() + r0 * E;
      a.rstd = rstd.data_ptr<float>() + r0;
      a.dy = dy.data_ptr<float>() + r0 * E;
      a.dx = dx.data_ptr<float>() + r0 * E;
      k::layer_norm_backward(a);
    });
    Tensor dgamma = torch::empty({E}, dy.options());
    const float* g = dy.data_ptr<float>();
    const float* xh = xhat.data_ptr<float>();
    float* dg = dgamma.data_ptr<float>();
    at::parallel_for(0, (E + 15) / 16, 1, [&](int64_t b0, int64_t b1) {
      const long j0 = b0 * 16, j1 = std::min<long>(E, b1 * 16);
      k::column_dots(rows, g + j0, E, xh + j0, E, j1 - j0, dg + j0);
    });
    return {dx, dgamma, column_sums(dy), Tensor()};
  }
};

// y = f(x) on the kernels; the backward from the saved output (and input, for softplus).
class DetUnary : public torch::autograd::Function<DetUnary> {
 public:
  static Tensor forward(AutogradContext* ctx, Tensor x, int64_t op) {
    const Tensor xc = x.contiguous();
    Tensor y = torch::empty_like(xc);
    const float* xp = xc.data_ptr<float>();
    float* yp = y.data_ptr<float>();
    const auto u = static_cast<k::Unary>(op);
    at::parallel_for(0, xc.numel(), kElementGrain, [&](int64_t b, int64_t e) { k::unary(u, e - b, xp + b, yp + b); });
    ctx->save_for_backward({u == k::Unary::kSoftplus ? xc : y});
    ctx->saved_data["op"] = op;
    return y;
  }
  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    const Tensor s = ctx->get_saved_variables()[0];
    const auto u = static_cast<k::Unary>(ctx->saved_data["op"].toInt());
    const Tensor g = grads[0].contiguous();
    Tensor dx = torch::empty_like(s);
    const float* gp = g.data_ptr<float>();
    const float* sp = s.data_ptr<float>();
    float* dp = dx.data_ptr<float>();
    switch (u) {
      case k::Unary::kSigmoid: each(s.numel(), [&](int64_t i) { dp[i] = gp[i] * (sp[i] * (1.0f - sp[i])); }); break;
      case k::Unary::kTanh: each(s.numel(), [&](int64_t i) { dp[i] = gp[i] * (1.0f - sp[i] * sp[i]); }); break;
      case k::Unary::kExp: each(s.numel(), [&](int64_t i) { dp[i] = gp[i] * sp[i]; }); break;
      case k::Unary::kSoftplus: {
        // softplus'(x) = sigmoid(x).
        at::parallel_for(0, s.numel(), kElementGrain, [&](int64_t b, int64_t e) {
          k::unary(k::Unary::kSigmoid, e - b, sp + b, dp + b);
          for (int64_t i = b; i < e; ++i) dp[i] = gp[i] * dp[i];
        });
        break;
      }
      default: throw std::logic_error("DetUnary: no backward for this function");
    }
    return {dx, Tensor()};
  }
};

Tensor unary_op(const Tensor& x, k::Unary op) {
  if (!is_float(x)) {
    // float64 (the finite-difference tests only): LibTorch's own functions.
    switch (op) {
      case k::Unary::kSigmoid: return torch::sigmoid(x);
      case k::Unary::kTanh: return torch::tanh(x);
      case k::Unary::kExp: return torch::exp(x);
      case k::Unary::kSoftplus: return torch::nn::functional::softplus(x);
      default: throw std::invalid_argument("det_* operations take float32 tensors");
    }
  }
  return DetUnary::apply(x, static_cast<int64_t>(op));
}

class DetLogSoftmax : public torch::autograd::Function<DetLogSoftmax> {
 public:
  static Tensor forward(AutogradContext* ctx, Tensor x) {
    const Tensor xc = x.contiguous();
    const long n = xc.size(-1), rows = xc.numel() / n;
    Tensor y = torch::empty_like(xc);
    const float* xp = xc.data_ptr<float>();
    float* yp = y.data_ptr<float>();
    at::parallel_for(0, rows, 64, [&](int64_t r0, int64_t r1) {
      std::vector<float> e(static_cast<std::size_t>(n));
      for (int64_t r = r0; r < r1; ++r) {
        const float* xr = xp + r * n;
        float m = xr[0];
        for (long j = 1; j < n; ++j) m = xr[j] > m ? xr[j] : m;
        for (long j = 0; j < n; ++j) e[static_cast<std::size_t>(j)] = xr[j] - m;
        k::unary(k::Unary::kExp, n, e.data(), e.data());
        float s = 0.0f;
        for (long j = 0; j < n; ++j) s += e[static_cast<std::size_t>(j)];
        const float lse = m + k::unary(k::Unary::kLog, s);
        for (long j = 0; j < n; ++j) yp[r * n + j] = xr[j] - lse;
      }
    });
    ctx->save_for_backward({y});
    return y;
  }
  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    const Tensor y = ctx->get_saved_variables()[0];
    const Tensor g = grads[0].contiguous();
    const long n = y.size(-1), rows = y.numel() / n;
    Tensor dx = torch::empty_like(y);
    const float* yp = y.data_ptr<float>();
    const float* gp = g.data_ptr<float>();
    float* dp = dx.data_ptr<float>();
    at::parallel_for(0, rows, 64, [&](int64_t r0, int64_t r1) {
      for (int64_t r = r0; r < r1; ++r) {
        float sg = 0.0f;
        for (long j = 0; j < n; ++j) sg += gp[r * n + j];
        k::unary(k::Unary::kExp, n, yp + r * n, dp + r * n);  // softmax
        for (long j = 0; j < n; ++j) dp[r * n + j] = gp[r * n + j] - dp[r * n + j] * sg;
      }
    });
    return {dx};
  }
};

class DetSumLast : public torch::autograd::Function<DetSumLast> {
 public:
  static Tensor forward(AutogradContext* ctx, Tensor x) {
    const Tensor xc = x.contiguous();
    const long n = xc.size(-1), rows = xc.numel() / n;
    std::vector<int64_t> shape = xc.sizes().vec();
    shape.pop_back();
    Tensor y = torch::empty(shape, xc.options());
    const float* xp = xc.data_ptr<float>();
    float* yp = y.data_ptr<float>();
    each(rows, [&](int64_t r) {
      float s = 0.0f;
      for (long j = 0; j < n; ++j) s += xp[r * n + j];
      yp[r] = s;
    });
    ctx->saved_data["n"] = static_cast<int64_t>(n);
    return y;
  }
  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    const int64_t n = ctx->saved_data["n"].toInt();
    const Tensor g = grads[0];
    std::vector<int64_t> shape = g.sizes().vec();
    shape.push_back(n);
    return {g.unsqueeze(-1).expand(shape).contiguous()};
  }
};

class DetMean : public torch::autograd::Function<DetMean> {
 public:
  static Tensor forward(AutogradContext* ctx, Tensor x) {
    const Tensor xc = x.contiguous();
    const int64_t n = xc.numel();
    const float* p = xc.data_ptr<float>();
    double s = 0.0;
    for (int64_t i = 0; i < n; ++i) s += static_cast<double>(p[i]);
    ctx->saved_data["shape"] = xc.sizes().vec();
    return torch::tensor(static_cast<float>(n > 0 ? s / static_cast<double>(n) : 0.0), xc.options());
  }
  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    const auto shape = ctx->saved_data["shape"].toIntVector();
    int64_t n = 1;
    for (int64_t s : shape) n *= s;
    const float g = grads[0].item<float>();
    return {torch::full(shape, g / static_cast<float>(std::max<int64_t>(n, 1)), grads[0].options())};
  }
};

class Broadcast : public torch::autograd::Function<Broadcast> {
 public:
  static Tensor forward(AutogradContext* ctx, Tensor x, int64_t dim, int64_t size) {
    ctx->saved_data["dim"] = dim;
    std::vector<int64_t> shape = x.sizes().vec();
    shape.insert(shape.begin() + dim, size);
    return x.unsqueeze(dim).expand(shape).contiguous();
  }
  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    const int64_t dim = ctx->saved_data["dim"].toInt();
    const Tensor& g = grads[0];
    Tensor out = g.select(dim, 0).clone();
    for (int64_t s = 1; s < g.size(dim); ++s) out.add_(g.select(dim, s));  // in order: exact additions
    return {out, Tensor(), Tensor()};
  }
};

class GatherRows : public torch::autograd::Function<GatherRows> {
 public:
  static Tensor forward(AutogradContext* ctx, Tensor x, Tensor index) {
    ctx->save_for_backward({index});
    ctx->saved_data["rows"] = x.size(0);
    return x.index_select(0, index);
  }
  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    const Tensor index = ctx->get_saved_variables()[0].contiguous();
    const Tensor g = grads[0].contiguous();
    std::vector<int64_t> shape = g.sizes().vec();
    shape[0] = ctx->saved_data["rows"].toInt();
    Tensor out = torch::zeros(shape, g.options());
    const long width = g.numel() / std::max<int64_t>(g.size(0), 1);
    const float* gp = g.data_ptr<float>();
    float* op = out.data_ptr<float>();
    const std::int64_t* ip = index.data_ptr<std::int64_t>();
    // Rows in index order; a thread owns a range of columns.
    at::parallel_for(0, width, 256, [&](int64_t c0, int64_t c1) {
      for (int64_t i = 0; i < index.numel(); ++i)
        for (int64_t c = c0; c < c1; ++c) op[ip[i] * width + c] += gp[i * width + c];
    });
    return {out, Tensor()};
  }
};

}  // namespace

Tensor column_sums(const Tensor& a) {
  const Tensor x = a.contiguous();
  const long n = x.size(-1), rows = x.numel() / n;
  Tensor out = torch::empty({n}, x.options());
  AT_DISPATCH_FLOATING_TYPES(x.scalar_type(), "column_sums", [&] {
    const Tensor ones = torch::ones({rows}, x.options());
    scalar_t* o = out.data_ptr<scalar_t>();
    const scalar_t* p = x.data_ptr<scalar_t>();
    at::parallel_for(0, (n + 31) / 32, 1, [&](int64_t b0, int64_t b1) {
      const long j0 = b0 * 32, j1 = std::min<long>(n, b1 * 32);
      k::reduce_rows<scalar_t>(rows, p + j0, n, j1 - j0, ones.data_ptr<scalar_t>(), 1, 1, o + j0);
    });
  });
  return out;
}

Tensor positional_table(int64_t length, int64_t dim) {
  Tensor table = torch::zeros({length, dim});
  float* t = table.data_ptr<float>();
  constexpr double kLn10000 = 9.21034037197618273607;
  for (int64_t i = 0; 2 * i < dim; ++i) {
    const double div = k::det_exp(-static_cast<double>(2 * i) * kLn10000 / static_cast<double>(dim));
    for (int64_t pos = 0; pos < length; ++pos) {
      const double angle = static_cast<double>(pos) * div;
      t[pos * dim + 2 * i] = static_cast<float>(k::det_sin(angle));
      if (2 * i + 1 < dim) t[pos * dim + 2 * i + 1] = static_cast<float>(k::det_cos(angle));
    }
  }
  return table;
}

Tensor fused_layer_norm(const Tensor& x, const Tensor& gamma, const Tensor& beta, double eps) {
  if (!is_float(x)) return torch::layer_norm(x, {x.size(-1)}, gamma, beta, eps);
  return FusedLayerNorm::apply(x, gamma, beta, eps);
}

const k::PackedB<float>& PackCache::transposed(const Tensor& weight) {
  const Key key{weight.data_ptr(), weight.size(0), weight.size(1), &k::table()};
  const std::lock_guard<std::mutex> lock(mutex_);
  auto& slot = packs_[key];
  if (!slot) {
    const Tensor wc = weight.contiguous();
    slot = std::make_unique<k::PackedB<float>>(k::pack<float>(wc.data_ptr<float>(), wc.size(1), wc.size(1), wc.size(0), true));
  }
  return *slot;
}

void PackCache::clear() {
  const std::lock_guard<std::mutex> lock(mutex_);
  packs_.clear();
}

Tensor fused_linear(const Tensor& x, const Tensor& weight, const Tensor& bias, PackCache* cache) {
  if (!is_float(x) || !bias.defined()) return torch::nn::functional::linear(x, weight, bias);
  if (cache && !torch::GradMode::is_enabled() && weight.is_contiguous()) {
    // Planning: the same product as FusedLinear's forward, with the weight packed once.
    const Tensor xc = x.contiguous(), bc = bias.contiguous();
    const long in = weight.size(1), out = weight.size(0), rows = xc.numel() / in;
    std::vector<int64_t> shape = x.sizes().vec();
    shape.back() = out;
    Tensor y = torch::empty(shape, x.options());
    rows_times(xc.data_ptr<float>(), rows, in, cache->transposed(weight), y.data_ptr<float>(), bc.data_ptr<float>());
    return y;
  }
  return FusedLinear::apply(x, weight, bias);
}

Tensor det_sigmoid(const Tensor& x) { return unary_op(x, k::Unary::kSigmoid); }
Tensor det_tanh(const Tensor& x) { return unary_op(x, k::Unary::kTanh); }
Tensor det_exp(const Tensor& x) { return unary_op(x, k::Unary::kExp); }
Tensor det_softplus(const Tensor& x) { return unary_op(x, k::Unary::kSoftplus); }

// float64 (tests only) falls back to LibTorch's own operations.
Tensor det_log_softmax(const Tensor& x) { return is_float(x) ? DetLogSoftmax::apply(x) : torch::log_softmax(x, -1); }
Tensor det_sum_last(const Tensor& x) { return is_float(x) ? DetSumLast::apply(x) : x.sum(-1); }
Tensor det_mean(const Tensor& x) { return is_float(x) ? DetMean::apply(x) : x.mean(); }
Tensor broadcast(const Tensor& x, int64_t dim, int64_t size) { return Broadcast::apply(x, dim, size); }
Tensor gather_rows(const Tensor& x, const Tensor& index) {
  if (!is_float(x)) return x.index_select(0, index);
  return GatherRows::apply(x, index);
}

}  // namespace interplay::predictor
