#pragma once
// The numerical kernels of the neural predictor, its training and the RL networks (predictor/ and
// learn/ sources only). Three kernel sets — AVX-512, AVX2 + FMA, scalar — compute every float
// output with the same operations in the same order (kernels_generic.hpp says how), so a result
// is the same bits whichever set runs and however rows are split among threads. The set is chosen
// once per process: the fastest the CPU supports, or INTERPLAY_KERNELS=avx512|avx2|scalar.
//
// double has plain reference loops (the finite-difference tests); no result is computed in it.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "interplay/predictor/kernel_set.hpp"
#include "kernel_types.hpp"

namespace interplay::predictor::kernels {

using Isa = KernelSet;

inline const char* isa_name(Isa isa) { return kernel_set_name(isa); }
inline bool isa_supported(Isa isa) { return kernel_set_supported(isa); }
inline std::vector<Isa> supported_isas() { return supported_kernel_sets(); }
/// The set float kernels use now: one forced by IsaScope, else default_kernel_set() (read once:
/// INTERPLAY_KERNELS or the fastest; a bad value throws std::invalid_argument).
Isa active_isa();
/// The active set's functions.
const KernelTable& table();
const KernelTable& table_of(Isa isa);

/// Forces a kernel set for the life of the object (tests, benchmarks); nests.
class IsaScope {
 public:
  explicit IsaScope(Isa isa);
  ~IsaScope();
  IsaScope(const IsaScope&) = delete;
  IsaScope& operator=(const IsaScope&) = delete;

 private:
  int previous_;
};

/// murmur3's 32-bit finaliser of (index, seed): the dropout hash (every kernel set computes it so).
inline std::uint32_t dropout_hash(std::uint32_t index, std::uint32_t seed) {
  std::uint32_t x = (index * 0x9E3779B1u) ^ seed;
  x ^= x >> 16;
  x *= 0x85EBCA6Bu;
  x ^= x >> 13;
  x *= 0xC2B2AE35u;
  x ^= x >> 16;
  return x;
}

/// An aligned array that owns its elements (packed operands, scratch).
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

/// A right-hand operand B (k x n) laid out for repeated products: float as the panels of the set
/// that packed it (which its products then use), double as a plain row-major copy.
template <class T>
struct PackedB {
  Buffer<T> data;
  long k = 0, n = 0;
  const KernelTable* set = nullptr;
};

/// Packs B (k x n, row stride ldb); with `transposed` the memory holds Bᵀ (n x k, row stride ldb).
template <class T>
PackedB<T> pack(const T* b, long ldb, long k, long n, bool transposed);

/// C (m x n, row stride ldc) = A (m x k, row stride lda) · B, plus `bias` (n) when given, or
/// C += A · B with `accumulate`: each output one FMA chain over k from its start.
template <class T>
void gemm(long m, const T* a, long lda, const PackedB<T>& b, T* c, long ldc, const T* bias, bool accumulate);

/// C (m x n) = Aᵀ · B where A is stored k x m (row stride lda): sums over the k rows, as weight
/// gradients are. Columns m0.. of A go to rows m0.. of C, so callers split m among threads.
template <class T>
void gemm_tn(long m, const T* a, long lda, const PackedB<T>& b, T* c, long ldc);

/// out (m x nz, row-major) = Aᵀ Z for the columns m0 .. m0+m of A (k x ·, row stride lda) and Z
/// (k x nz, row stride ldz): one chain per output over the k rows in order (bias gradients, the
/// folded input layer's moments).
template <class T>
void reduce_rows(long k, const T* a, long lda, long m, const T* z, long ldz, long nz, T* out);

/// out[j] = Σ_rows a[row, j] b[row, j] for j < m (LayerNorm's γ gradient).
void column_dots(long k, const float* a, long lda, const float* b, long ldb, long m, float* out);

/// y[i] = x[i] · keep(index0 + i) / (1 − p) for n elements (x == y allowed).
template <class T>
void dropout(long n, const T* x, T* y, Dropout drop, std::uint32_t index0);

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

void layer_norm_forward(const LayerNormRows& a);
void layer_norm_backward(const LayerNormRows& a);
/// y = f(x) for n floats (x == y allowed).
void unary(Unary op, long n, const float* x, float* y);
/// f(x) for one float: the same bits as the vector form.
float unary(Unary op, float x);
void adam(const AdamStep& a);
void key_attention_forward(const KeySpaceAttention& a);
void key_attention_backward(const KeySpaceAttention& a);

/// sin and cos of x in double by one reduction and polynomial (no libm: its results may depend on
/// the CPU), within 2 ulp for |x| < 1e5; the positional-encoding tables.
double det_sin(double x);
double det_cos(double x);
/// exp(x) in double, the same way, for |x| < 700.
double det_exp(double x);

}  // namespace interplay::predictor::kernels
