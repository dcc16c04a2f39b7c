#pragma once
// The kernels' argument structs and the table of one kernel set (predictor/ sources only). Plain
// aggregates and function pointers: the ISA files (kernels_{avx512,avx2,scalar}.cpp) include this
// header, so it holds no inline code they could emit (no std templates, no inline functions).

#include <cstdint>

namespace interplay::predictor::kernels {

/// Inverted dropout whose keep mask is a hash of (seed, element index): the backward pass
/// recomputes it instead of storing it, and it is the same however rows are split.
struct Dropout {
  float p = 0.0f;           ///< drop probability; 0 = off
  std::uint32_t seed = 0;
  std::uint32_t threshold() const;
  bool keep(std::uint32_t index) const;
};

/// Where row i of a block finds its batch element's plan term: data + batch[i] * ld.
template <class T>
struct PlanTerm {
  const T* data = nullptr;             ///< null: no plan input (the no-interaction variant)
  long ld = 0;
  const std::int64_t* batch = nullptr;  ///< the batch element of each row of the block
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

/// LayerNorm over rows of `width` (contiguous, row stride = width): y = xhat γ + β with
/// xhat = (x − mean) · rstd, rstd = 1 / sqrt(var + eps) (biased variance, PyTorch's definition).
/// Forward reads x, gamma, beta and writes y, and xhat and rstd where given; backward reads dy,
/// xhat, rstd, gamma and writes dx.
struct LayerNormRows {
  long rows = 0, width = 0;
  const float* x = nullptr;
  const float* gamma = nullptr;
  const float* beta = nullptr;
  float eps = 1e-5f;
  float* y = nullptr;
  float* xhat = nullptr;   ///< rows x width (forward output, backward input)
  float* rstd = nullptr;   ///< rows
  const float* dy = nullptr;
  float* dx = nullptr;
};

/// Element-wise functions of the kernel sets (one polynomial each, shared by every set).
enum class Unary { kExp, kExpm1, kTanh, kSigmoid, kLog, kSoftplus };

/// One Adam step over n floats (PyTorch's formula, in this order for every element):
/// m = (1−β1) g + β1 m; v = (1−β2) g·g + β2 v; p −= step · m / (sqrt(v) / sqrt_bc2 + eps).
struct AdamStep {
  long n = 0;
  float* param = nullptr;
  const float* grad = nullptr;
  float* m = nullptr;
  float* v = nullptr;
  float beta1 = 0.9f, beta2 = 0.999f, one_minus_beta1 = 0.1f, one_minus_beta2 = 0.001f;
  float step = 0.0f;       ///< lr / (1 − β1^t)
  float sqrt_bc2 = 1.0f;   ///< sqrt(1 − β2^t)
  float eps = 1e-8f;
};

/// Attention of Lq queries over L keys per batch element computed in the key space: per head h,
/// qk = W_k,hᵀ Q_h (a d-vector), scores qk · x_l / sqrt(dh) (b_k's term is the same for every key
/// and cancels in the softmax), softmax over the valid keys, dropout on the weights w,
/// mixed = Σ w_l x_l, ctx_h = W_v,h mixed + b_v,h. In exact arithmetic (and without dropout) the
/// usual attention with key and value projections; it costs O(L d) per query and head instead of
/// O(L d²) per key, so it wins where few queries look at many keys. A row whose batch element has
/// no valid key gets ctx = 0 (and no gradient).
struct KeySpaceAttention {
  long batch = 0, Lq = 0, L = 0, d = 0, heads = 0;   ///< dh = d / heads
  const float* q = nullptr;       ///< batch x Lq x d (the projected queries)
  const float* keys = nullptr;    ///< batch x L x d
  const bool* valid = nullptr;    ///< batch x L
  const float* wk = nullptr;      ///< d x d (W_k, rows h·dh .. h·dh + dh − 1 for head h)
  const float* wv = nullptr;      ///< d x d
  const float* bv = nullptr;      ///< d
  float scale = 1.0f;             ///< 1 / sqrt(dh)
  Dropout drop;                   ///< on the weights; mask index of (row, h, l) is index0 + (row·heads + h)·L + l
  std::uint32_t index0 = 0;
  // Forward writes alpha (batch x Lq x heads x L), qk and mixed (batch x Lq x heads x d), ctx (batch x Lq x d).
  float *alpha = nullptr, *qk = nullptr, *mixed = nullptr, *ctx = nullptr;
  // Backward reads dctx and the forward's alpha, qk, mixed; writes dq, dkeys (every element),
  // and the per-row parts of the weight gradients: dmixed (batch x Lq x heads x d) and dqk (same),
  // from which the caller forms dW_v = Σ dctx_h mixedᵀ and dW_k = Σ Q_h dqkᵀ as ordered products.
  const float* dctx = nullptr;
  float *dq = nullptr, *dkeys = nullptr, *dmixed = nullptr, *dqk = nullptr;
  float* scratch = nullptr;       ///< batch x Lq x heads x L (backward)
  long b0 = 0, b1 = 0;            ///< the batch elements this call handles
};

/// One kernel set: its name, the panel width of its packed GEMM operands, and its functions. Every
/// set computes every output with the same operations in the same order, so their results are
/// bit-identical; they differ only in how many outputs run side by side.
struct KernelTable {
  const char* name;
  long panel;  ///< columns per packed panel of a GEMM's right operand
  void (*pack)(const float* b, long ldb, long k, long n, bool transposed, float* out);
  void (*gemm)(long m, const float* a, long lda, const float* packed, long k, long n, float* c, long ldc, const float* bias,
               bool accumulate);
  void (*gemm_tn)(long m, const float* a, long lda, const float* packed, long k, long n, float* c, long ldc);
  void (*reduce_rows)(long k, const float* a, long lda, long m, const float* z, long ldz, long nz, float* out);
  void (*column_dots)(long k, const float* a, long lda, const float* b, long ldb, long m, float* out);
  void (*dropout)(long n, const float* x, float* y, Dropout drop, std::uint32_t index0);
  void (*attention_forward)(const AttentionItem<float>& a);
  void (*attention_backward)(const AttentionItem<float>& a);
  void (*gru_forward)(const GruForward<float>& a);
  void (*gru_backward)(const GruBackward<float>& a);
  void (*head_forward)(const HeadForward<float>& a);
  void (*head_backward)(const HeadBackward<float>& a);
  void (*layer_norm_forward)(const LayerNormRows& a);
  void (*layer_norm_backward)(const LayerNormRows& a);
  void (*unary)(Unary op, long n, const float* x, float* y);
  void (*adam)(const AdamStep& a);
  void (*key_attention_forward)(const KeySpaceAttention& a);
  void (*key_attention_backward)(const KeySpaceAttention& a);
};

/// The kernel sets (kernels_avx512.cpp, kernels_avx2.cpp, kernels_scalar.cpp).
extern const KernelTable kAvx512Table;
extern const KernelTable kAvx2Table;
extern const KernelTable kScalarTable;

}  // namespace interplay::predictor::kernels
