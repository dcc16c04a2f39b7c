// The kernels' dispatch (which set runs), the float entry points, the double reference loops (the
// finite-difference tests) and the double sin / cos / exp of the positional tables.

#include "kernels.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

namespace interplay::predictor::kernels {

namespace {

// The default set, read once (INTERPLAY_KERNELS or the fastest); a bad value is kept as its error.
struct Default {
  Isa isa = Isa::kScalar;
  std::string error;
};
const Default& default_set() {
  static const Default d = [] {
    Default r;
    try {
      r.isa = default_kernel_set();
    } catch (const std::invalid_argument& e) {
      r.error = e.what();
    }
    return r;
  }();
  return d;
}

std::atomic<int> g_forced{-1};  // IsaScope (tests, benchmarks); -1: none

template <class T>
constexpr bool is_float = std::is_same_v<T, float>;

template <class T>
T sigmoid(T x) {
  return T(1) / (T(1) + std::exp(-x));
}

template <class T>
T dropped(const Dropout& drop, T x, std::uint32_t index) {
  if (drop.p <= 0.0f) return x;
  return drop.keep(index) ? x / (T(1) - T(drop.p)) : T(0);
}

}  // namespace

std::uint32_t Dropout::threshold() const { return static_cast<std::uint32_t>(static_cast<double>(p) * 4294967296.0); }
bool Dropout::keep(std::uint32_t index) const { return dropout_hash(index, seed) >= threshold(); }

Isa active_isa() {
  const int forced = g_forced.load(std::memory_order_relaxed);
  if (forced >= 0) return static_cast<Isa>(forced);
  const Default& d = default_set();
  if (!d.error.empty()) throw std::invalid_argument(d.error);
  return d.isa;
}

const KernelTable& table_of(Isa isa) {
  switch (isa) {
    case Isa::kAvx512: return kAvx512Table;
    case Isa::kAvx2: return kAvx2Table;
    case Isa::kScalar: return kScalarTable;
  }
  return kScalarTable;
}

const KernelTable& table() { return table_of(active_isa()); }

IsaScope::IsaScope(Isa isa) : previous_(g_forced.exchange(static_cast<int>(isa))) {
  if (!kernel_set_supported(isa)) {
    g_forced.store(previous_);
    throw std::invalid_argument(std::string("kernel set ") + isa_name(isa) + ": not supported by this CPU");
  }
}
IsaScope::~IsaScope() { g_forced.store(previous_); }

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

// ---------------------------------------------------------------- float entry points, double loops

template <class T>
PackedB<T> pack(const T* b, long ldb, long k, long n, bool transposed) {
  PackedB<T> out;
  out.k = k;
  out.n = n;
  if constexpr (is_float<T>) {
    const KernelTable& t = table();
    out.set = &t;
    const long panels = (n + t.panel - 1) / t.panel;
    out.data.resize(static_cast<std::size_t>(std::max<long>(1, panels * t.panel * k)));
    t.pack(b, ldb, k, n, transposed, out.data.data());
    return out;
  }
  out.data.resize(static_cast<std::size_t>(std::max<long>(1, k * n)));
  T* o = out.data.data();
  for (long kk = 0; kk < k; ++kk)
    for (long j = 0; j < n; ++j) o[kk * n + j] = transposed ? b[j * ldb + kk] : b[kk * ldb + j];
  return out;
}

template <class T>
void gemm(long m, const T* a, long lda, const PackedB<T>& b, T* c, long ldc, const T* bias, bool accumulate) {
  if (m <= 0 || b.n <= 0) return;
  if constexpr (is_float<T>) return b.set->gemm(m, a, lda, b.data.data(), b.k, b.n, c, ldc, bias, accumulate);
  const T* bp = b.data.data();
  for (long i = 0; i < m; ++i)
    for (long j = 0; j < b.n; ++j) {
      T s = accumulate ? c[i * ldc + j] : bias ? bias[j] : T(0);
      for (long kk = 0; kk < b.k; ++kk) s += a[i * lda + kk] * bp[kk * b.n + j];
      c[i * ldc + j] = s;
    }
}

template <class T>
void gemm_tn(long m, const T* a, long lda, const PackedB<T>& b, T* c, long ldc) {
  if (m <= 0 || b.n <= 0) return;
  if constexpr (is_float<T>) return b.set->gemm_tn(m, a, lda, b.data.data(), b.k, b.n, c, ldc);
  const T* bp = b.data.data();
  for (long i = 0; i < m; ++i)
    for (long j = 0; j < b.n; ++j) {
      T s = 0;
      for (long kk = 0; kk < b.k; ++kk) s += a[kk * lda + i] * bp[kk * b.n + j];
      c[i * ldc + j] = s;
    }
}

template <class T>
void reduce_rows(long k, const T* a, long lda, long m, const T* z, long ldz, long nz, T* out) {
  if constexpr (is_float<T>) return table().reduce_rows(k, a, lda, m, z, ldz, nz, out);
  for (long j = 0; j < m * nz; ++j) out[j] = T(0);
  for (long kk = 0; kk < k; ++kk)
    for (long j = 0; j < m; ++j)
      for (long c = 0; c < nz; ++c) out[j * nz + c] += a[kk * lda + j] * z[kk * ldz + c];
}

void column_dots(long k, const float* a, long lda, const float* b, long ldb, long m, float* out) {
  table().column_dots(k, a, lda, b, ldb, m, out);
}

template <class T>
void dropout(long n, const T* x, T* y, Dropout drop, std::uint32_t index0) {
  if constexpr (is_float<T>) return table().dropout(n, x, y, drop, index0);
  const T scale = T(1) / (T(1) - T(drop.p));
  for (long i = 0; i < n; ++i) y[i] = drop.keep(index0 + static_cast<std::uint32_t>(i)) ? x[i] * scale : T(0);
}

template <class T>
void attention_forward(const AttentionItem<T>& a) {
  if constexpr (is_float<T>) return table().attention_forward(a);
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
  if constexpr (is_float<T>) return table().attention_backward(a);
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
        a.scratch[j] = pi[j] == T(0) ? T(0) : dropped(a.drop, dot, idx + static_cast<std::uint32_t>(j));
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
  if constexpr (is_float<T>) return table().gru_forward(g);
  const long H = g.hidden;
  const T scale = g.drop.p > 0.0f ? T(1) / (T(1) - T(g.drop.p)) : T(1);
  for (long i = 0; i < g.rows; ++i) {
    const T* st = g.state + i * g.state_ld;
    const T* pt = g.plan.data ? g.plan.data + g.plan.batch[i] * g.plan.ld : nullptr;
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
  if constexpr (is_float<T>) return table().head_forward(hf);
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
  if constexpr (is_float<T>) return table().head_backward(hb);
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
  if constexpr (is_float<T>) return table().gru_backward(g);
  const long H = g.hidden;
  const T scale = g.drop.p > 0.0f ? T(1) / (T(1) - T(g.drop.p)) : T(1);
  const T* ws = g.w_state;
  for (long i = 0; i < g.rows; ++i) {
    const long o = i * H;
    const T* pt = g.plan.data ? g.plan.data + g.plan.batch[i] * g.plan.ld : nullptr;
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

void layer_norm_forward(const LayerNormRows& a) { table().layer_norm_forward(a); }
void layer_norm_backward(const LayerNormRows& a) { table().layer_norm_backward(a); }
void unary(Unary op, long n, const float* x, float* y) { table().unary(op, n, x, y); }
float unary(Unary op, float x) {
  float y;
  table().unary(op, 1, &x, &y);
  return y;
}
void adam(const AdamStep& a) { table().adam(a); }
void key_attention_forward(const KeySpaceAttention& a) { table().key_attention_forward(a); }
void key_attention_backward(const KeySpaceAttention& a) { table().key_attention_backward(a); }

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
template class Buffer<std::int64_t>;

// ---------------------------------------------------------------- double sin, cos, exp
// fdlibm's reduction and kernels (Sun Microsystems, freely distributable), in plain double
// arithmetic: built without FMA contraction (CMake sets -ffp-contract=off), so every x86-64 CPU
// computes the same bits.

namespace {

// x = k (pi/2) + r, |r| <= pi/4 (two-part Cody-Waite; exact for |k| < 2^20).
double reduce_half_pi(double x, long& k) {
  constexpr double kTwoOverPi = 6.36619772367581382433e-01;
  constexpr double kPio2Hi = 1.57079632673412561417e+00;  // the first 33 bits of pi/2
  constexpr double kPio2Lo = 6.07710050650619224932e-11;  // pi/2 - kPio2Hi
  const double kd = std::nearbyint(x * kTwoOverPi);
  k = static_cast<long>(kd);
  return (x - kd * kPio2Hi) - kd * kPio2Lo;
}

double kernel_sin(double x) {
  constexpr double S1 = -1.66666666666666324348e-01, S2 = 8.33333333332248946124e-03, S3 = -1.98412698298579493134e-04,
                   S4 = 2.75573137070700676789e-06, S5 = -2.50507602534068634195e-08, S6 = 1.58969099521155010221e-10;
  const double z = x * x, v = z * x;
  const double r = S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)));
  return x + v * (S1 + z * r);
}

double kernel_cos(double x) {
  constexpr double C1 = 4.16666666666666019037e-02, C2 = -1.38888888888741095749e-03, C3 = 2.48015872894767294178e-05,
                   C4 = -2.75573143513906633035e-07, C5 = 2.08757232129817482790e-09, C6 = -1.13596475577881948265e-11;
  const double z = x * x;
  const double r = z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6)))));
  const double hz = 0.5 * z, w = 1.0 - hz;
  return w + (((1.0 - w) - hz) + z * r);
}

}  // namespace

double det_sin(double x) {
  long k = 0;
  const double r = reduce_half_pi(x, k);
  switch (k & 3) {
    case 0: return kernel_sin(r);
    case 1: return kernel_cos(r);
    case 2: return -kernel_sin(r);
    default: return -kernel_cos(r);
  }
}

double det_cos(double x) {
  long k = 0;
  const double r = reduce_half_pi(x, k);
  switch (k & 3) {
    case 0: return kernel_cos(r);
    case 1: return -kernel_sin(r);
    case 2: return -kernel_cos(r);
    default: return kernel_sin(r);
  }
}

double det_exp(double x) {
  constexpr double kLn2Hi = 6.93147180369123816490e-01, kLn2Lo = 1.90821492927058770002e-10;
  constexpr double kInvLn2 = 1.44269504088896338700e+00;
  const double kd = std::nearbyint(x * kInvLn2);
  const double r = (x - kd * kLn2Hi) - kd * kLn2Lo;  // |r| <= 0.347
  // Taylor to degree 13: the remainder is below 2^-60 relative on |r| <= 0.347.
  double factorial[14] = {1.0};
  for (int n = 1; n <= 13; ++n) factorial[n] = factorial[n - 1] * n;  // exact: 13! < 2^53
  double p = 1.0 / factorial[13];
  for (int n = 12; n >= 0; --n) p = p * r + 1.0 / factorial[n];
  return std::ldexp(p, static_cast<int>(kd));  // exact scaling
}

}  // namespace interplay::predictor::kernels
