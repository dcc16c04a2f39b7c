// The kernels' dispatch and their portable implementation: plain loops with the standard library's
// exp/tanh and LibTorch's GEMM (whatever BLAS it was built with). Used for double always and for
// float where the CPU has no AVX-512.

#include "kernels.hpp"

#include <omp.h>

#include <ATen/Parallel.h>
#include <torch/torch.h>

#include <algorithm>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>

#include "kernels_avx512.hpp"

namespace interplay::predictor::kernels {

namespace {

bool cpu_has_avx512() {
  static const bool ok = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
                         __builtin_cpu_supports("avx512dq");
  return ok;
}

bool env_forces_portable() {
  static const bool forced = [] {
    const char* v = std::getenv("INTERPLAY_KERNELS");
    return v && std::string(v) == "portable";
  }();
  return forced;
}

std::atomic<bool> g_forced{false};  // tests only; read on every dispatch

template <class T>
constexpr bool is_float = std::is_same_v<T, float>;

template <class T>
bool avx512_for() {
  if constexpr (is_float<T>) return active_isa() == Isa::kAvx512;
  return false;
}

template <class T>
torch::Dtype dtype_of() {
  return is_float<T> ? torch::kFloat : torch::kDouble;
}

// A strided matrix view as a tensor over foreign memory (no copy).
template <class T>
torch::Tensor view(const T* p, long rows, long cols, long ld) {
  return torch::from_blob(const_cast<T*>(p), {rows, cols}, {ld, 1}, torch::TensorOptions().dtype(dtype_of<T>()));
}

// BLAS on one thread for the portable path's products. OpenBLAS (Debian's OpenMP build) uses
// omp_get_max_threads() threads for a call made outside a parallel region, and how it splits a
// product among them can change the last bits; the callers split rows among threads themselves in
// fixed blocks, so a block's product must not depend on the thread count either. The ICV is the
// calling thread's own, restored on exit.
class OneBlasThread {
 public:
  OneBlasThread() : before_(omp_get_max_threads()) {
    if (before_ != 1) omp_set_num_threads(1);
  }
  ~OneBlasThread() {
    if (before_ != 1) omp_set_num_threads(before_);
  }
  OneBlasThread(const OneBlasThread&) = delete;
  OneBlasThread& operator=(const OneBlasThread&) = delete;

 private:
  int before_;
};

template <class T>
T sigmoid(T x) {
  return T(1) / (T(1) + std::exp(-x));
}

}  // namespace

Isa active_isa() { return cpu_has_avx512() && !env_forces_portable() && !g_forced.load() ? Isa::kAvx512 : Isa::kPortable; }

bool force_portable(bool on) { return g_forced.exchange(on); }

template <class T>
void Buffer<T>::Free::operator()(T* p) const {
  std::free(p);
}

template <class T>
void Buffer<T>::resize(std::size_t n) {
  if (n == size_) return;
  const std::size_t bytes = (n * sizeof(T) + 63) / 64 * 64;
  data_.reset(n ? static_cast<T*>(std::aligned_alloc(64, bytes)) : nullptr);
  if (n && !data_) throw std::bad_alloc();
  size_ = n;
}

template <class T>
PackedB<T> pack(const T* b, long ldb, long k, long n, bool transposed) {
  PackedB<T> out;
  out.k = k;
  out.n = n;
  if constexpr (is_float<T>) {
    if (avx512_for<T>()) {
      out.isa = Isa::kAvx512;
      out.data.resize(static_cast<std::size_t>(avx512::packed_size(k, n)));
      // Panels are independent: split them among threads (large operands are packed once per step).
      const long panels = (n + 63) / 64;
      float* o = out.data.data();
      at::parallel_for(0, panels, 1, [&](int64_t p0, int64_t p1) {
        for (long p = p0; p < p1; ++p) {
          const long cols = std::min<long>(64, n - p * 64);
          avx512::pack(transposed ? b + p * 64 * ldb : b + p * 64, ldb, k, cols, transposed, o + p * 64 * k);
        }
      });
      return out;
    }
  }
  out.isa = Isa::kPortable;
  out.data.resize(static_cast<std::size_t>(k * n));
  T* o = out.data.data();
  for (long kk = 0; kk < k; ++kk)
    for (long j = 0; j < n; ++j) o[kk * n + j] = transposed ? b[j * ldb + kk] : b[kk * ldb + j];
  return out;
}

template <class T>
void gemm(long m, const T* a, long lda, const PackedB<T>& b, T* c, long ldc, const T* bias, bool accumulate) {
  if (m <= 0) return;
  if constexpr (is_float<T>) {
    if (b.isa == Isa::kAvx512) return avx512::gemm(m, a, lda, b.data.data(), b.k, b.n, c, ldc, bias, accumulate);
  }
  const OneBlasThread one;
  torch::Tensor out = view(c, m, b.n, ldc);
  const torch::Tensor av = view(a, m, b.k, lda), bv = view(b.data.data(), b.k, b.n, b.n);
  if (accumulate) out.addmm_(av, bv);
  else if (bias) torch::addmm_out(out, view(bias, 1, b.n, b.n).expand({m, b.n}), av, bv);
  else torch::mm_out(out, av, bv);
}

template <class T>
void gemm_tn(long m, const T* a, long lda, const PackedB<T>& b, T* c, long ldc) {
  if (m <= 0) return;
  if constexpr (is_float<T>) {
    if (b.isa == Isa::kAvx512) return avx512::gemm_tn(m, a, lda, b.data.data(), b.k, b.n, c, ldc);
  }
  const OneBlasThread one;
  torch::Tensor out = view(c, m, b.n, ldc);
  torch::mm_out(out, view(a, b.k, m, lda).t(), view(b.data.data(), b.k, b.n, b.n));
}

template <class T>
void reduce_rows(long k, const T* a, long lda, long m, const T* z, long ldz, long nz, T* out) {
  if constexpr (is_float<T>) {
    if (avx512_for<T>()) return avx512::reduce_rows(k, a, lda, m, z, ldz, nz, out);
  }
  for (long j = 0; j < m * nz; ++j) out[j] = T(0);
  for (long kk = 0; kk < k; ++kk)
    for (long j = 0; j < m; ++j)
      for (long c = 0; c < nz; ++c) out[j * nz + c] += a[kk * lda + j] * z[kk * ldz + c];
}

template <class T>
void dropout(long n, const T* x, T* y, Dropout drop, std::uint32_t index0) {
  if constexpr (is_float<T>) {
    if (avx512_for<T>()) return avx512::dropout(n, x, y, drop, index0);
  }
  const T scale = T(1) / (T(1) - T(drop.p));
  for (long i = 0; i < n; ++i) y[i] = drop.keep(index0 + static_cast<std::uint32_t>(i)) ? x[i] * scale : T(0);
}

namespace {
template <class T>
T dropped(const Dropout& drop, T x, std::uint32_t index) {
  if (drop.p <= 0.0f) return x;
  return drop.keep(index) ? x / (T(1) - T(drop.p)) : T(0);
}
}  // namespace

template <class T>
void attention_forward(const AttentionItem<T>& a) {
  if constexpr (is_float<T>) {
    if (avx512_for<T>() && a.d == 16) return avx512::attention_forward(a);
  }
  const long d = a.d, E = a.heads * d;
  constexpr T kInf = std::numeric_limits<T>::infinity();
  for (long h = 0; h < a.heads; ++h)
    for (long i = 0; i < a.Lq; ++i) {
      const T* qi = a.q + i * a.ldq + h * d;
      T* pi = a.p + (h * a.Lq + i) * a.Lk;
      T m = -kInf;
      for (long j = 0; j < a.Lk; ++j) {
        if (a.mask && a.mask[j]) {
          pi[j] = -kInf;
          continue;
        }
        const T* kj = a.k + j * a.ldkv + h * d;
        T s = 0;
        for (long c = 0; c < d; ++c) s += qi[c] * kj[c];
        pi[j] = s * a.scale;
        m = std::max(m, pi[j]);
      }
      T* oi = a.out + i * E + h * d;
      std::fill(oi, oi + d, T(0));
      if (m == -kInf) {
        std::fill(pi, pi + a.Lk, T(0));
        continue;
      }
      T sum = 0;
      for (long j = 0; j < a.Lk; ++j) {
        pi[j] = std::exp(pi[j] - m);  // exp(-inf) = 0 for ignored keys
        sum += pi[j];
      }
      const T inv = T(1) / sum;
      const std::uint32_t idx = a.index0 + static_cast<std::uint32_t>((h * a.Lq + i) * a.Lk);
      for (long j = 0; j < a.Lk; ++j) {
        pi[j] *= inv;
        const T w = dropped(a.drop, pi[j], idx + static_cast<std::uint32_t>(j));
        if (w == T(0)) continue;
        const T* vj = a.v + j * a.ldkv + h * d;
        for (long c = 0; c < d; ++c) oi[c] += w * vj[c];
      }
    }
}

template <class T>
void attention_backward(const AttentionItem<T>& a) {
  if constexpr (is_float<T>) {
    if (avx512_for<T>() && a.d == 16) return avx512::attention_backward(a);
  }
  const long d = a.d, E = a.heads * d;
  for (long h = 0; h < a.heads; ++h) {
    for (long j = 0; j < a.Lk; ++j) {
      std::fill(a.dk + j * a.ldkv + h * d, a.dk + j * a.ldkv + h * d + d, T(0));
      std::fill(a.dv + j * a.ldkv + h * d, a.dv + j * a.ldkv + h * d + d, T(0));
    }
    for (long i = 0; i < a.Lq; ++i) {
      const T* pi = a.p + (h * a.Lq + i) * a.Lk;
      const T* gi = a.dout + i * E + h * d;
      const T* qi = a.q + i * a.ldq + h * d;
      const std::uint32_t idx = a.index0 + static_cast<std::uint32_t>((h * a.Lq + i) * a.Lk);
      T rowdot = 0;
      for (long j = 0; j < a.Lk; ++j) {
        const T w = dropped(a.drop, pi[j], idx + static_cast<std::uint32_t>(j));
        const T* vj = a.v + j * a.ldkv + h * d;
        T* dvj = a.dv + j * a.ldkv + h * d;
        T dot = 0;
        for (long c = 0; c < d; ++c) {
          dot += gi[c] * vj[c];
          dvj[c] += w * gi[c];
        }
        a.scratch[j] = pi[j] == T(0) ? T(0) : dropped(a.drop, dot, idx + static_cast<std::uint32_t>(j));  // through the dropout
        rowdot += a.scratch[j] * pi[j];
      }
      T* dqi = a.dq + i * a.ldq + h * d;
      std::fill(dqi, dqi + d, T(0));
      for (long j = 0; j < a.Lk; ++j) {
        const T ds = pi[j] * (a.scratch[j] - rowdot) * a.scale;
        if (ds == T(0)) continue;
        const T* kj = a.k + j * a.ldkv + h * d;
        T* dkj = a.dk + j * a.ldkv + h * d;
        for (long c = 0; c < d; ++c) {
          dqi[c] += ds * kj[c];
          dkj[c] += ds * qi[c];
        }
      }
    }
  }
}

template <class T>
void gru_forward(const GruForward<T>& g) {
  if constexpr (is_float<T>) {
    if (avx512_for<T>()) return avx512::gru_forward(g);
  }
  const long H = g.hidden;
  const T scale = g.drop.p > 0.0f ? T(1) / (T(1) - T(g.drop.p)) : T(1);
  for (long i = 0; i < g.rows; ++i) {
    const T* st = g.state + i * g.state_ld;
    const T* pt = g.plan.data ? g.plan.row(i) : nullptr;
    const T gv = pt ? g.gate[i] : T(0);
    const T* gh = g.gh + i * 3 * H;
    const T* ws = g.w_state;
    const long o = i * H;
    for (long j = 0; j < H; ++j) {
      T gi[3];
      for (int q = 0; q < 3; ++q) {
        const long col = q * H + j;
        T x = st[2] * ws[6 * H + col] + g.c_state[col];
        x = st[1] * ws[3 * H + col] + x;
        x = st[0] * ws[col] + x;
        if (pt) x = gv * pt[col] + x;
        gi[q] = x;
      }
      const T r = sigmoid(gi[0] + gh[j]), z = sigmoid(gi[1] + gh[H + j]);
      const T ghn = gh[2 * H + j];
      const T n = std::tanh(r * ghn + gi[2]);
      const T h = z * (g.h_prev[o + j] - n) + n;
      g.r[o + j] = r;
      g.z[o + j] = z;
      g.n[o + j] = n;
      g.ghn[o + j] = ghn;
      g.h[o + j] = h;
      g.u[o + j] = g.drop.p > 0.0f && !g.drop.keep(g.drop_index0 + static_cast<std::uint32_t>(o + j)) ? T(0) : h * scale;
    }
  }
}

template <class T>
void head_forward(const HeadForward<T>& hf) {
  if constexpr (is_float<T>) {
    if (avx512_for<T>()) return avx512::head_forward(hf);
  }
  for (long i = 0; i < hf.rows; ++i) {
    T* a = hf.a + i * hf.width;
    T acc[3] = {0, 0, 0};
    for (long j = 0; j < hf.width; ++j) {
      const T e = a[j] > T(0) ? a[j] : std::expm1(a[j]);
      a[j] = e;
      for (int c = 0; c < 3; ++c) acc[c] += e * hf.w2[c * hf.width + j];
    }
    const T* sp = hf.s_prev + i * hf.s_prev_ld;
    T* sn = hf.s_next + i * hf.s_next_ld;
    for (int c = 0; c < 3; ++c) sn[c] = acc[c] + hf.b2[c] + sp[c];
  }
}

template <class T>
void head_backward(const HeadBackward<T>& hb) {
  if constexpr (is_float<T>) {
    if (avx512_for<T>()) return avx512::head_backward(hb);
  }
  for (long i = 0; i < hb.rows; ++i) {
    const T* ds = hb.ds + i * 3;
    for (long j = 0; j < hb.width; ++j) {
      const T e = hb.e[i * hb.width + j];
      const T de = ds[0] * hb.w2[j] + ds[1] * hb.w2[hb.width + j] + ds[2] * hb.w2[2 * hb.width + j];
      hb.da[i * hb.width + j] = de * (e > T(0) ? T(1) : e + T(1));  // elu'(a) = e^a = e + 1 below 0
    }
  }
}

template <class T>
void gru_backward(const GruBackward<T>& g) {
  if constexpr (is_float<T>) {
    if (avx512_for<T>()) return avx512::gru_backward(g);
  }
  const long H = g.hidden;
  const T scale = g.drop.p > 0.0f ? T(1) / (T(1) - T(g.drop.p)) : T(1);
  const T* ws = g.w_state;
  for (long i = 0; i < g.rows; ++i) {
    const long o = i * H;
    const T* pt = g.plan.data ? g.plan.row(i) : nullptr;
    T* dgh = g.dgh + i * 3 * H;
    T as[3] = {0, 0, 0}, ag = 0;
    for (long j = 0; j < H; ++j) {
      T du = g.du[o + j];
      if (g.drop.p > 0.0f) du = g.drop.keep(g.drop_index0 + static_cast<std::uint32_t>(o + j)) ? du * scale : T(0);
      const T dh = g.dh_next[o + j] + du;
      const T r = g.r[o + j], z = g.z[o + j], n = g.n[o + j];
      const T dn = dh * (T(1) - z), dz = dh * (g.h_prev[o + j] - n);
      const T dpn = dn * (T(1) - n * n);
      const T dpr = g.ghn[o + j] * dpn * r * (T(1) - r), dpz = dz * z * (T(1) - z);
      dgh[j] = dpr;
      dgh[H + j] = dpz;
      dgh[2 * H + j] = dpn * r;
      g.dgi_n[o + j] = dpn;
      g.dh_prev[o + j] = dh * z;
      for (int c = 0; c < 3; ++c) as[c] += dpr * ws[c * 3 * H + j] + dpz * ws[c * 3 * H + H + j] + dpn * ws[c * 3 * H + 2 * H + j];
      if (pt) ag += dpr * pt[j] + dpz * pt[H + j] + dpn * pt[2 * H + j];
    }
    for (int c = 0; c < 3; ++c) g.ds[i * 3 + c] += as[c];
    if (pt) g.dgate[i] += ag;
  }
}

#define IPL_INSTANTIATE(T)                                                                          \
  template class Buffer<T>;                                                                         \
  template PackedB<T> pack(const T*, long, long, long, bool);                                       \
  template void gemm(long, const T*, long, const PackedB<T>&, T*, long, const T*, bool);            \
  template void gemm_tn(long, const T*, long, const PackedB<T>&, T*, long);                         \
  template void reduce_rows(long, const T*, long, long, const T*, long, long, T*);                 \
  template void dropout(long, const T*, T*, Dropout, std::uint32_t);                                \
  template void attention_forward(const AttentionItem<T>&);                                         \
  template void attention_backward(const AttentionItem<T>&);                                        \
  template void gru_forward(const GruForward<T>&);                                                  \
  template void head_forward(const HeadForward<T>&);                                                \
  template void head_backward(const HeadBackward<T>&);                                              \
  template void gru_backward(const GruBackward<T>&);
IPL_INSTANTIATE(float)
IPL_INSTANTIATE(double)
#undef IPL_INSTANTIATE

}  // namespace interplay::predictor::kernels
