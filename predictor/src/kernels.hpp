#pragma once
// Dense kernels of the fused GRU decoder (training and planning): row-major GEMMs against operands
// packed once per call, and the decoder's element-wise passes, each over a block of rows so the
// caller can split rows among threads. Two implementations are chosen at run time: AVX-512
// (float only; compiled in kernels_avx512.cpp alone) where the CPU reports it, and portable code
// with LibTorch's GEMM everywhere else and for double (the finite-difference checks).
//
// Every kernel computes each output row (or each weight-gradient element) with the same order of
// operations whatever the block it is handed, so results do not depend on the thread count.

#include <cstdint>
#include <memory>
#include <vector>

namespace interplay::predictor::kernels {

enum class Isa { kAvx512, kPortable };

/// The implementation float kernels use now: AVX-512 when the CPU has it (F, VL, DQ), unless the
/// portable code is forced (tests of the fallback) or INTERPLAY_KERNELS=portable is set.
Isa active_isa();
/// Forces (true) or releases (false) the portable kernels; returns the previous setting.
bool force_portable(bool on);

/// An aligned array that owns its floats (packed operands, scratch).
template <class T>
class Buffer {
 public:
  Buffer() = default;
  explicit Buffer(std::size_t n) { resize(n); }
  void resize(std::size_t n);
  T* data() { return data_.get(); }
  const T* data() const { return data_.get(); }
  std::size_t size() const { return size_; }

 private:
  struct Free {
    void operator()(T* p) const;
  };
  std::unique_ptr<T[], Free> data_;
  std::size_t size_ = 0;
};

/// A right-hand operand B (k x n) laid out for repeated products: on AVX-512 as panels of 64
/// columns (each k x 64, zero-padded), elsewhere as a plain row-major copy.
template <class T>
struct PackedB {
  Buffer<T> data;
  long k = 0, n = 0;
  Isa isa = Isa::kPortable;
};

/// Packs B (k x n, row stride ldb); with `transposed` the memory holds Bᵀ (n x k, row stride ldb).
template <class T>
PackedB<T> pack(const T* b, long ldb, long k, long n, bool transposed);

/// C (m x n, row stride ldc) = A (m x k, row stride lda) · B, plus `bias` (n) when given, or
/// C += A · B with `accumulate`.
template <class T>
void gemm(long m, const T* a, long lda, const PackedB<T>& b, T* c, long ldc, const T* bias, bool accumulate);

/// C (m x n) = Aᵀ · B where A is stored k x m (row stride lda): sums over the k rows, as weight
/// gradients are. Columns m0.. of A go to rows m0.. of C, so callers split m among threads.
template <class T>
void gemm_tn(long m, const T* a, long lda, const PackedB<T>& b, T* c, long ldc);

/// out (m x nz, row-major) = Aᵀ Z for the columns m0 .. m0+m of A (k x ·, row stride lda) and a
/// narrow Z (k x nz, row stride ldz, nz <= 8): sums over k rows in order (bias gradients and the
/// folded input layer's moments).
template <class T>
void reduce_rows(long k, const T* a, long lda, long m, const T* z, long ldz, long nz, T* out);

/// Inverted dropout whose keep mask is a hash of (seed, element index): the backward pass
/// recomputes it instead of storing it, and it is the same however rows are split.
struct Dropout {
  float p = 0.0f;           ///< drop probability; 0 = off
  std::uint32_t seed = 0;
  std::uint32_t threshold() const { return static_cast<std::uint32_t>(static_cast<double>(p) * 4294967296.0); }
  bool keep(std::uint32_t index) const;
};

/// murmur3's 32-bit finaliser of (index, seed): the dropout hash (kernels vectorise the same formula).
inline std::uint32_t dropout_hash(std::uint32_t index, std::uint32_t seed) {
  std::uint32_t x = (index * 0x9E3779B1u) ^ seed;
  x ^= x >> 16;
  x *= 0x85EBCA6Bu;
  x ^= x >> 13;
  x *= 0xC2B2AE35u;
  x ^= x >> 16;
  return x;
}
inline bool Dropout::keep(std::uint32_t index) const { return dropout_hash(index, seed) >= threshold(); }

/// y[i] = x[i] · keep(index0 + i) / (1 − p) for n elements (x == y allowed).
template <class T>
void dropout(long n, const T* x, T* y, Dropout drop, std::uint32_t index0);

/// Where row i of a block finds its batch element's plan term: data + batch[i] * ld.
template <class T>
struct PlanTerm {
  const T* data = nullptr;             ///< null: no plan input (the no-interaction variant)
  long ld = 0;
  const std::int64_t* batch = nullptr;  ///< the batch element of each row of the block
  const T* row(long i) const { return data + batch[i] * ld; }
};

/// One decoder step's GRU cell for a block of rows, with the input layer folded in:
/// gi = s·Ws + cs + g·P (P the plan term of the row's batch element), gh given;
/// r, z = σ(gi + gh), n = tanh(gi_n + r·gh_n), h = n + z·(h_prev − n), u = dropout(h).
template <class T>
struct GruForward {
  long rows = 0, hidden = 0;
  const T* gh = nullptr;                    ///< rows x 3H: W_hh h_prev + b_hh
  const T* state = nullptr;                 ///< rows x 3, row stride state_ld
  long state_ld = 3;
  const T* w_state = nullptr;               ///< 3 x 3H
  const T* c_state = nullptr;               ///< 3H
  const T* gate = nullptr;                  ///< rows (with a plan term)
  PlanTerm<T> plan;                         ///< 3H per batch element
  const T* h_prev = nullptr;                ///< rows x H
  T *h = nullptr, *r = nullptr, *z = nullptr, *n = nullptr, *ghn = nullptr, *u = nullptr;  ///< rows x H
  Dropout drop;
  std::uint32_t drop_index0 = 0;            ///< mask index of (row 0, unit 0); rows are H apart
};

/// The decode head after its first GEMM, for a block of rows: a = elu(a) in place, then
/// s_next = a·W2ᵀ + b2 + s_prev (3 outputs).
template <class T>
struct HeadForward {
  long rows = 0, width = 0;
  T* a = nullptr;                           ///< rows x width: W1 u + b1 in, elu out
  const T* w2 = nullptr;                    ///< 3 x width
  const T* b2 = nullptr;                    ///< 3
  const T* s_prev = nullptr;
  long s_prev_ld = 3;
  T* s_next = nullptr;
  long s_next_ld = 3;
};

/// Backward of the head: da = (ds·W2) ⊙ elu'(a), from the stored e = elu(a).
template <class T>
struct HeadBackward {
  long rows = 0, width = 0;
  const T* ds = nullptr;                    ///< rows x 3: gradient of s_next
  const T* e = nullptr;                     ///< rows x width
  const T* w2 = nullptr;                    ///< 3 x width
  T* da = nullptr;                          ///< rows x width
};

/// Backward of one GRU step for a block of rows. dh = dh_next + dropout'(du); then the gate
/// gradients dgh (= [dr, dz, dn·r] pre-activation) and dgi_n, dh_prev = z·dh (the caller adds
/// dgh·W_hh), and the gradients through the folded input: ds += dgi·Wsᵀ, dgate += dgi·P.
template <class T>
struct GruBackward {
  long rows = 0, hidden = 0;
  const T* dh_next = nullptr;               ///< rows x H
  const T* du = nullptr;                    ///< rows x H
  Dropout drop;
  std::uint32_t drop_index0 = 0;
  const T *r = nullptr, *z = nullptr, *n = nullptr, *ghn = nullptr, *h_prev = nullptr;  ///< rows x H
  const T* w_state = nullptr;               ///< 3 x 3H
  PlanTerm<T> plan;
  T* dgh = nullptr;                         ///< rows x 3H
  T* dgi_n = nullptr;                       ///< rows x H (dgi's r and z parts equal dgh's)
  T* dh_prev = nullptr;                     ///< rows x H
  T* ds = nullptr;                          ///< rows x 3, accumulated
  T* dgate = nullptr;                       ///< rows, accumulated (with a plan term)
};

/// One batch element of multi-head attention: Lq queries, Lk keys, `heads` heads of width d; rows
/// of q, k and v (and of their gradients) are ldq / ldkv apart, head h at column h·d. Scores
/// q·k·scale, ignored keys skipped, softmax, dropout on the weights, weighted values.
template <class T>
struct AttentionItem {
  long Lq = 0, Lk = 0, heads = 0, d = 0;
  const T *q = nullptr, *k = nullptr, *v = nullptr;
  long ldq = 0, ldkv = 0;
  const bool* mask = nullptr;   ///< Lk, true where a key is ignored (null: none)
  T scale = 1;
  Dropout drop;
  std::uint32_t index0 = 0;     ///< mask index of (head 0, query 0, key 0); (h, i, j) is index0 + (h·Lq + i)·Lk + j
  T* p = nullptr;               ///< heads x Lq x Lk: the softmax weights before dropout (written forward, read backward)
  T* out = nullptr;             ///< Lq rows of E = heads·d (forward)
  const T* dout = nullptr;      ///< Lq rows of E (backward)
  T *dq = nullptr, *dk = nullptr, *dv = nullptr;  ///< gradients, strided as q and k/v; every row is written
  T* scratch = nullptr;         ///< Lk (backward)
};

/// Forward: p and out. A query whose keys are all ignored gets zero weights and output.
template <class T>
void attention_forward(const AttentionItem<T>& a);
/// Backward: dq, dk, dv from dout and the stored p.
template <class T>
void attention_backward(const AttentionItem<T>& a);

template <class T>
void gru_forward(const GruForward<T>& a);
template <class T>
void head_forward(const HeadForward<T>& a);
template <class T>
void head_backward(const HeadBackward<T>& a);
template <class T>
void gru_backward(const GruBackward<T>& a);

}  // namespace interplay::predictor::kernels
