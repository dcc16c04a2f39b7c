// The fused GRU decoder (Huang et al. 2023, Section III-B: a GRU cell that at each future step takes
// the last predicted state and the ego's planned state scaled by the interaction gate).
//
// Forward, per row block (rows = agents x batch; rows are independent, so threads split them and
// never meet inside the 30 steps): one GEMM W_hh·h per step against W_hh packed once; the input
// layer folded into the cell (W_ih (W_s s + b_s + g (W_p p + b_p)) + b_ih = Ws' s + cs + g P, with
// P = W_ih (W_p p + b_p) for every batch element and step in one product before the loop); the
// gates, dropout and the 3-output head in fused passes over preallocated buffers.
//
// Backward through time, per row block: the head, the dropout mask recomputed from its hash, the
// gate gradients, then one W_hh GEMM per step for dh_prev. Weight gradients come after the loop as
// single products over all steps and rows (K = T x M): dW_hh = dGHᵀ H_prev, dW1 = dAᵀ U. The input
// layer is rank 8 — x = Wcat [s, 1, g p, g] — so all its gradients follow from Q = dGIᵀ Z (3H x 8):
// dW_ih = Q Wcatᵀ, dWcat = W_ihᵀ Q, with no T x M x 128 product at all.

#include "fused_decoder.hpp"

#include <ATen/Parallel.h>

#include <algorithm>
#include <stdexcept>
#include <vector>

#include "fused_layers.hpp"
#include "kernels.hpp"

namespace interplay::predictor {

namespace {

using torch::Tensor;
using torch::autograd::AutogradContext;
using torch::autograd::variable_list;
namespace k = kernels;

template <class T>
T* ptr(Tensor& t) {
  return t.data_ptr<T>();
}
template <class T>
const T* cptr(const Tensor& t) {
  return t.data_ptr<T>();
}

// Splits [0, rows) among the intra-op threads. Every kernel computes a row alike whatever block
// it is in, so the split never changes a result.
template <class T, class F>
void for_row_blocks(long rows, F&& f, int64_t grain = 1) {
  at::parallel_for(0, rows, grain, [&](int64_t b, int64_t e) { f(static_cast<long>(b), static_cast<long>(e)); });
}

// C (m x n) = A (m x k, row-major) · B (k x n), or with `b_transposed` B given as Bᵀ (n x k), plus
// a bias over the columns: the kernels' ordered product for the small fold and gradient products.
template <class T>
Tensor product(const Tensor& a, const Tensor& b, bool b_transposed, const Tensor& bias = Tensor()) {
  const Tensor ac = a.contiguous(), bc = b.contiguous();
  const long m = ac.size(0), kk = ac.size(1), n = b_transposed ? bc.size(0) : bc.size(1);
  const auto bp = k::pack<T>(bc.data_ptr<T>(), bc.size(1), kk, n, b_transposed);
  Tensor out = torch::empty({m, n}, ac.options());
  const Tensor biasc = bias.defined() ? bias.contiguous() : Tensor();
  k::gemm<T>(m, ac.data_ptr<T>(), kk, bp, out.data_ptr<T>(), n, biasc.defined() ? biasc.data_ptr<T>() : nullptr, false);
  return out;
}

struct Shapes {
  long M, H, T, B, width;
  bool interaction;
};

Shapes shapes_of(const Tensor& h0, const Tensor& plan, const Tensor& batch, const Tensor& w1, bool interaction) {
  Shapes s{h0.size(0), h0.size(1), plan.size(1), plan.size(0), w1.size(0), interaction};
  if (batch.numel() != s.M || batch.scalar_type() != torch::kLong) throw std::invalid_argument("fused_decode: one int64 batch index per row");
  if (s.H % 16 != 0 || s.width % 16 != 0) throw std::invalid_argument("fused_decode: hidden and head widths must be multiples of 16");
  return s;
}

// Which rows run at each step. Rows are ordered longest first, so the rows still running at step
// t are a prefix, `active[t]` of them; every per-step buffer holds only those, step after step
// (compact row `offset[t] + m` is row m at step t). Without lengths every row runs every step:
// offset[t] = t M, the dense (T, M) layout.
struct Layout {
  std::vector<long> active, offset;
  long total = 0;  ///< Σ active: the compact rows
  static Layout of(long M, long T, const std::int64_t* steps) {
    Layout l;
    for (long t = 0; t < T; ++t) {
      long n = M;
      if (steps) {
        n = 0;
        while (n < M && steps[n] > t) ++n;
      }
      l.active.push_back(n);
      l.offset.push_back(l.total);
      l.total += n;
    }
    return l;
  }
  // Rows of [r0, r1) running at step t (0 when none).
  long rows(long t, long r0, long r1) const { return std::max<long>(0, std::min(r1, active[static_cast<std::size_t>(t)]) - r0); }
  long at(long t) const { return offset[static_cast<std::size_t>(t)]; }
  // Runs f(r0, r1) on contiguous row blocks, one per intra-op thread, of about equal row-steps (the
  // longest rows come first: an even split of rows would leave the later threads idle). A row's
  // result does not depend on its block, so the split changes no bit.
  template <class F>
  void for_balanced_blocks(long M, F&& f) const {
    const long threads = std::max<long>(1, std::min<long>(at::get_num_threads(), M));
    std::vector<long> edge{0};
    long done = 0, row = 0;
    for (long b = 1; b < threads; ++b) {
      while (row < M && done * threads < total * b) done += steps_of(row++);
      edge.push_back(std::max(row, edge.back()));
    }
    edge.push_back(M);
    at::parallel_for(0, threads, 1, [&](int64_t b0, int64_t b1) {
      for (int64_t b = b0; b < b1; ++b)
        if (edge[static_cast<std::size_t>(b)] < edge[static_cast<std::size_t>(b) + 1])
          f(edge[static_cast<std::size_t>(b)], edge[static_cast<std::size_t>(b) + 1]);
    });
  }
  long steps_of(long row) const {
    long n = 0;
    while (n < static_cast<long>(active.size()) && active[static_cast<std::size_t>(n)] > row) ++n;
    return n;
  }
};

// The layout of a call: every row every step, or `steps` (int64, M) rows' steps, longest first.
Layout layout_of(const Shapes& s, const Tensor& steps) {
  if (steps.numel() == 0) return Layout::of(s.M, s.T, nullptr);
  if (steps.numel() != s.M || steps.scalar_type() != torch::kLong) throw std::invalid_argument("fused_decode: one int64 step count per row");
  const std::int64_t* st = steps.data_ptr<std::int64_t>();
  for (long m = 0; m < s.M; ++m)
    if (st[m] < 0 || st[m] > s.T || (m > 0 && st[m] > st[m - 1]))
      throw std::invalid_argument("fused_decode: step counts must be in [0, T] and ordered longest first");
  return Layout::of(s.M, s.T, st);
}

// The folded input layer: Ws' (3 x 3H), cs (3H) and, with interaction, P (B, T, 3H).
struct Folded {
  Tensor w_state, c_state, plan_term;
};

// The folded input layer's weights, all as ordered products: Ws' = W_sᵀ W_ihᵀ, cs = b_sᵀ W_ihᵀ +
// b_ih, Wp' = W_pᵀ W_ihᵀ, cp = b_pᵀ W_ihᵀ (rows of 3H).
struct FoldedWeights {
  Tensor w_state, c_state, w_plan, c_plan;
};

template <class T>
FoldedWeights fold_weights(const DecoderParams& p, bool interaction) {
  FoldedWeights f;
  if (!interaction) {
    f.w_state = p.w_ih.t().contiguous();
    f.c_state = p.b_ih.contiguous();
    return f;
  }
  const Tensor w_ih = p.w_ih.contiguous();  // (3H, I): the right operand W_ihᵀ given as its transpose
  f.w_state = product<T>(p.w_state.t(), w_ih, true);
  f.c_state = product<T>(p.b_state.view({1, -1}), w_ih, true, p.b_ih).view({-1});
  f.w_plan = product<T>(p.w_plan.t(), w_ih, true);
  f.c_plan = product<T>(p.b_plan.view({1, -1}), w_ih, true).view({-1});
  return f;
}

// P = plan Wp' + cp for every batch element and step: (B, T, 3H).
template <class T>
Tensor plan_term_of(const FoldedWeights& f, const Tensor& plan, long B, long Tn, long H) {
  return product<T>(plan.contiguous().reshape({B * Tn, 3}), f.w_plan, false, f.c_plan).reshape({B, Tn, 3 * H});
}

Folded fold(const Shapes& s, const Tensor& plan, const DecoderParams& p) {
  Folded f;
  AT_DISPATCH_FLOATING_TYPES(p.w_ih.scalar_type(), "fold", [&] {
    const FoldedWeights w = fold_weights<scalar_t>(p, s.interaction);
    f.w_state = w.w_state;
    f.c_state = w.c_state;
    if (s.interaction) f.plan_term = plan_term_of<scalar_t>(w, plan, s.B, s.T, s.H);
  });
  return f;
}

// Where step t of a row block reads and writes (already offset to the block's first row).
template <class T>
struct Slots {
  const T* h_prev;
  T *h, *r, *z, *n, *ghn, *u, *a;
  std::uint32_t drop_index0;
};

// The forward recurrence of rows [r0, r1): training keeps every step's slots for the backward
// pass, inference reuses one set. `y` is (M, T, 3).
template <class T, class SlotsOf>
void forward_rows(const Shapes& s, const Layout& lay, long r0, long r1, const T* s0, const T* gate, const T* w_state, const T* c_state,
                  const T* plan_term, const std::int64_t* batch, const k::PackedB<T>& whh, const k::PackedB<T>& w1, const T* b_hh, const T* b1,
                  const T* w2, const T* b2, k::Dropout drop, SlotsOf&& slots_of, T* y, const T* gh0 = nullptr, long gh0_period = 0) {
  const long H = s.H;
  k::Buffer<T> gh(static_cast<std::size_t>((r1 - r0) * 3 * H));
  T* yb = y + r0 * s.T * 3;
  for (long t = 0; t < s.T; ++t) {
    const long rows = lay.rows(t, r0, r1);
    if (rows == 0) break;  // rows are longest first: none of the block runs later either
    const Slots<T> sl = slots_of(t);
    if (t == 0 && gh0) {
      // Rows that share their initial hidden state share W_hh h0 + b_hh (computed once per
      // distinct state: a row's product does not depend on the rows beside it).
      for (long i = 0; i < rows; ++i) std::copy_n(gh0 + ((r0 + i) % gh0_period) * 3 * H, 3 * H, gh.data() + i * 3 * H);
    } else {
      k::gemm<T>(rows, sl.h_prev, H, whh, gh.data(), 3 * H, b_hh, false);
    }
    k::GruForward<T> g;
    g.rows = rows;
    g.hidden = H;
    g.gh = gh.data();
    g.state = t == 0 ? s0 + r0 * 3 : yb + (t - 1) * 3;
    g.state_ld = t == 0 ? 3 : s.T * 3;
    g.w_state = w_state;
    g.c_state = c_state;
    g.gate = s.interaction ? gate + r0 : nullptr;
    if (s.interaction) g.plan = {plan_term + t * 3 * H, s.T * 3 * H, batch + r0};
    g.h_prev = sl.h_prev;
    g.h = sl.h;
    g.r = sl.r;
    g.z = sl.z;
    g.n = sl.n;
    g.ghn = sl.ghn;
    g.u = sl.u;
    g.drop = drop;
    g.drop_index0 = sl.drop_index0;
    k::gru_forward(g);
    k::gemm<T>(rows, g.u, H, w1, sl.a, s.width, b1, false);
    k::HeadForward<T> hf;
    hf.rows = rows;
    hf.width = s.width;
    hf.a = sl.a;
    hf.w2 = w2;
    hf.b2 = b2;
    hf.s_prev = g.state;
    hf.s_prev_ld = g.state_ld;
    hf.s_next = yb + t * 3;
    hf.s_next_ld = s.T * 3;
    k::head_forward(hf);
  }
}

template <class T>
void backward_rows(const Shapes& s, const Layout& lay, long r0, long r1, const Tensor& dy, const Folded& f, const std::int64_t* batch,
                   const k::PackedB<T>& whh,
                   const k::PackedB<T>& w1, const DecoderParams& p, k::Dropout drop, const Tensor& hs, const Tensor& rg,
                   const Tensor& zg, const Tensor& ng, const Tensor& ghn, const Tensor& e, Tensor& dgh, Tensor& dgi_n,
                   Tensor& da, Tensor& ds_all, Tensor& dh0, Tensor& dgate) {
  const long H = s.H;
  k::Buffer<T> dh(static_cast<std::size_t>((r1 - r0) * H)), du(static_cast<std::size_t>((r1 - r0) * H)),
      ds(static_cast<std::size_t>((r1 - r0) * 3));
  std::fill(dh.data(), dh.data() + dh.size(), T(0));
  std::fill(ds.data(), ds.data() + ds.size(), T(0));
  const T* dyb = cptr<T>(dy) + r0 * s.T * 3;
  for (long t = s.T - 1; t >= 0; --t) {
    // Rows past their last step have no gradient there (no loss, nothing from later steps): they
    // start once they run, with dh = ds = 0.
    const long rows = lay.rows(t, r0, r1);
    if (rows == 0) continue;
    const long c0 = lay.at(t) + r0;  // the block's first compact row at step t
    // Gradient of s_{t+1}: the loss's plus what flowed back from later steps.
    T* dst = ptr<T>(ds_all) + c0 * 3;
    for (long i = 0; i < rows; ++i)
      for (int c = 0; c < 3; ++c) dst[i * 3 + c] = ds.data()[i * 3 + c] = dyb[i * s.T * 3 + t * 3 + c] + ds.data()[i * 3 + c];
    k::HeadBackward<T> hb;
    hb.rows = rows;
    hb.width = s.width;
    hb.ds = dst;
    hb.e = cptr<T>(e) + c0 * s.width;
    hb.w2 = cptr<T>(p.w2);
    hb.da = ptr<T>(da) + c0 * s.width;
    k::head_backward(hb);
    k::gemm<T>(rows, hb.da, s.width, w1, du.data(), H, nullptr, false);
    const long o = c0 * H;
    const long prev = t == 0 ? r0 * H : (s.M + lay.at(t - 1) + r0) * H;  // h_prev: h0, or step t-1's output
    k::GruBackward<T> g;
    g.rows = rows;
    g.hidden = H;
    g.dh_next = dh.data();
    g.du = du.data();
    g.drop = drop;
    g.drop_index0 = static_cast<std::uint32_t>(o);
    g.r = cptr<T>(rg) + o;
    g.z = cptr<T>(zg) + o;
    g.n = cptr<T>(ng) + o;
    g.ghn = cptr<T>(ghn) + o;
    g.h_prev = cptr<T>(hs) + prev;
    g.w_state = cptr<T>(f.w_state);
    if (s.interaction) g.plan = {cptr<T>(f.plan_term) + t * 3 * H, s.T * 3 * H, batch + r0};
    g.dgh = ptr<T>(dgh) + c0 * 3 * H;
    g.dgi_n = ptr<T>(dgi_n) + o;
    g.dh_prev = dh.data();  // in place: each element is read before it is written
    g.ds = ds.data();
    g.dgate = s.interaction ? ptr<T>(dgate) + r0 : nullptr;
    k::gru_backward(g);
    k::gemm<T>(rows, g.dgh, 3 * H, whh, dh.data(), H, nullptr, true);
  }
  std::copy(dh.data(), dh.data() + (r1 - r0) * H, ptr<T>(dh0) + r0 * H);
}

// dW = Aᵀ B over all T x M rows, the output rows split among threads.
template <class T>
Tensor weight_gradient(const Tensor& a, const Tensor& b, long rows, long m, long n) {
  const k::PackedB<T> bp = k::pack<T>(cptr<T>(b), n, rows, n, false);
  Tensor out = torch::empty({m, n}, a.options());
  T* o = ptr<T>(out);
  const T* ap = cptr<T>(a);
  for_row_blocks<T>(m, [&](long b0, long b1) { k::gemm_tn<T>(b1 - b0, ap + b0, m, bp, o + b0 * n, n); }, 16);
  return out;
}

// out (m, nz) = Aᵀ Z over all rows, for A (rows, m) with row stride lda: column blocks among threads.
template <class T>
Tensor moments(const T* a, long lda, long rows, long m, const Tensor& z) {
  const long nz = z.size(1);
  Tensor out = torch::empty({m, nz}, z.options());
  T* o = ptr<T>(out);
  const T* zp = cptr<T>(z);
  at::parallel_for(0, (m + 31) / 32, 1, [&](int64_t b0, int64_t b1) {
    const long j0 = b0 * 32, j1 = std::min<long>(m, b1 * 32);
    k::reduce_rows<T>(rows, a + j0, lda, j1 - j0, zp, nz, nz, o + j0 * nz);
  });
  return out;
}

class FusedDecoder : public torch::autograd::Function<FusedDecoder> {
 public:
  static Tensor forward(AutogradContext* ctx, Tensor h0, Tensor gate, Tensor s0, Tensor plan, Tensor w_ih, Tensor b_ih,
                        Tensor w_hh, Tensor b_hh, Tensor w_state, Tensor b_state, Tensor w_plan, Tensor b_plan, Tensor w1,
                        Tensor b1, Tensor w2, Tensor b2, Tensor batch, Tensor steps, double dropout, int64_t seed) {
    DecoderParams p;
    p.w_ih = w_ih.contiguous();
    p.b_ih = b_ih.contiguous();
    p.w_hh = w_hh.contiguous();
    p.b_hh = b_hh.contiguous();
    p.w_state = w_state;
    p.b_state = b_state;
    p.w_plan = w_plan;
    p.b_plan = b_plan;
    p.w1 = w1.contiguous();
    p.b1 = b1.contiguous();
    p.w2 = w2.contiguous();
    p.b2 = b2.contiguous();
    h0 = h0.contiguous();
    s0 = s0.contiguous();
    plan = plan.contiguous();
    gate = gate.contiguous();
    batch = batch.contiguous();
    steps = steps.contiguous();
    const Shapes s = shapes_of(h0, plan, batch, w1, w_state.numel() > 0);
    const Layout lay = layout_of(s, steps);
    const Folded f = fold(s, plan, p);
    const auto opt = h0.options();
    // hs: h0 (M rows), then each step's output rows (compact).
    Tensor hs = torch::empty({s.M + lay.total, s.H}, opt);
    hs.narrow(0, 0, s.M).copy_(h0);
    Tensor rg = torch::empty({lay.total, s.H}, opt), zg = torch::empty_like(rg), ng = torch::empty_like(rg),
           ghn = torch::empty_like(rg), u = torch::empty_like(rg);
    Tensor e = torch::empty({lay.total, s.width}, opt);
    Tensor y = torch::zeros({s.M, s.T, 3}, opt);  // steps a row does not run stay 0
    const k::Dropout drop{static_cast<float>(dropout), static_cast<std::uint32_t>(seed)};
    AT_DISPATCH_FLOATING_TYPES(h0.scalar_type(), "fused_decode", [&] {
      using T = scalar_t;
      const auto whh = k::pack<T>(cptr<T>(p.w_hh), s.H, s.H, 3 * s.H, true);
      const auto w1p = k::pack<T>(cptr<T>(p.w1), s.H, s.H, s.width, true);
      lay.for_balanced_blocks(s.M, [&](long r0, long r1) {
        auto slots = [&](long t) {
          const long c0 = lay.at(t) + r0, o = c0 * s.H;
          const long prev = t == 0 ? r0 * s.H : (s.M + lay.at(t - 1) + r0) * s.H;
          return Slots<T>{ptr<T>(hs) + prev, ptr<T>(hs) + (s.M + c0) * s.H, ptr<T>(rg) + o, ptr<T>(zg) + o, ptr<T>(ng) + o,
                          ptr<T>(ghn) + o, ptr<T>(u) + o, ptr<T>(e) + c0 * s.width, static_cast<std::uint32_t>(o)};
        };
        forward_rows<T>(s, lay, r0, r1, cptr<T>(s0), s.interaction ? cptr<T>(gate) : nullptr, cptr<T>(f.w_state), cptr<T>(f.c_state),
                        s.interaction ? cptr<T>(f.plan_term) : nullptr, cptr<std::int64_t>(batch), whh, w1p, cptr<T>(p.b_hh), cptr<T>(p.b1),
                        cptr<T>(p.w2), cptr<T>(p.b2), drop, slots, ptr<T>(y));
      });
    });
    ctx->save_for_backward({h0, gate, s0, plan, w_ih, w_hh, w_state, b_state, w_plan, b_plan, w1, w2, batch, steps});
    auto& sd = ctx->saved_data;
    sd["hs"] = hs;
    sd["r"] = rg;
    sd["z"] = zg;
    sd["n"] = ng;
    sd["ghn"] = ghn;
    sd["u"] = u;
    sd["e"] = e;
    sd["y"] = y.detach();  // not the output itself: that would tie the graph to itself
    sd["w_state_folded"] = f.w_state;
    sd["plan_term"] = f.plan_term.defined() ? f.plan_term : torch::empty({0}, opt);
    sd["dropout"] = dropout;
    sd["seed"] = seed;
    return y;
  }

  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    const auto saved = ctx->get_saved_variables();
    const Tensor &h0 = saved[0], &gate = saved[1], &s0 = saved[2], &plan = saved[3], &w_ih = saved[4], &w_hh = saved[5];
    const Tensor &w_state = saved[6], &b_state = saved[7], &w_plan = saved[8], &b_plan = saved[9], &w1 = saved[10],
                 &w2 = saved[11];
    auto& sd = ctx->saved_data;
    const Tensor &batch = saved[12], &steps = saved[13];
    const Shapes s = shapes_of(h0, plan, batch, w1, w_state.numel() > 0);
    const Layout lay = layout_of(s, steps);
    DecoderParams p;
    p.w2 = w2.contiguous();
    Folded f;
    f.w_state = sd["w_state_folded"].toTensor();
    if (s.interaction) f.plan_term = sd["plan_term"].toTensor();
    const Tensor hs = sd["hs"].toTensor(), rg = sd["r"].toTensor(), zg = sd["z"].toTensor(), ng = sd["n"].toTensor(),
                 ghn = sd["ghn"].toTensor(), u = sd["u"].toTensor(), e = sd["e"].toTensor(), y = sd["y"].toTensor();
    const k::Dropout drop{static_cast<float>(sd["dropout"].toDouble()), static_cast<std::uint32_t>(sd["seed"].toInt())};
    const Tensor dy = grads[0].contiguous();
    const auto opt = h0.options();
    const long TM = lay.total;  // the compact rows: every (step, row) that runs
    Tensor dgh = torch::empty({TM, 3 * s.H}, opt), dgi_n = torch::empty({TM, s.H}, opt);
    Tensor da = torch::empty({TM, s.width}, opt), ds_all = torch::empty({TM, 3}, opt);
    Tensor dh0 = torch::empty({s.M, s.H}, opt), dgate = torch::zeros({s.M, 1}, opt);
    const Tensor ones = torch::ones({TM, 1}, opt);
    Tensor dw_hh, dw1, qh, qn, db1, e_ds, db2;
    AT_DISPATCH_FLOATING_TYPES(h0.scalar_type(), "fused_decode_backward", [&] {
      using T = scalar_t;
      // Z = [s_t, 1, g p_t, g] per compact row: the folded input layer is Wcat z.
      const long nz = s.interaction ? 8 : 4;
      Tensor z = torch::empty({TM, nz}, opt);
      // h_prev per compact row: h0 at the first step, else the row's previous output (dense: hs itself).
      const bool dense = TM == s.T * s.M;
      Tensor h_prev = dense ? hs.narrow(0, 0, TM) : torch::empty({TM, s.H}, opt);
      {
        const T *s0p = cptr<T>(s0), *yp = cptr<T>(y), *pp = cptr<T>(plan), *gp = s.interaction ? cptr<T>(gate) : nullptr;
        const std::int64_t* bp = cptr<std::int64_t>(batch);
        T* zp = ptr<T>(z);
        for (long t = 0; t < s.T; ++t)
          for (long m = 0; m < lay.active[static_cast<std::size_t>(t)]; ++m) {
            T* zr = zp + (lay.at(t) + m) * nz;
            const T* st = t == 0 ? s0p + m * 3 : yp + (m * s.T + t - 1) * 3;
            for (int c = 0; c < 3; ++c) zr[c] = st[c];
            zr[3] = T(1);
            if (s.interaction) {
              const T g = gp[m];
              const T* pt = pp + (bp[m] * s.T + t) * 3;
              for (int c = 0; c < 3; ++c) zr[4 + c] = pt[c] * g;
              zr[7] = g;
            }
            if (!dense) {
              const T* src = cptr<T>(hs) + (t == 0 ? m : s.M + lay.at(t - 1) + m) * s.H;
              std::copy_n(src, s.H, ptr<T>(h_prev) + (lay.at(t) + m) * s.H);
            }
          }
      }
      const Tensor whh_c = w_hh.contiguous(), w1_c = w1.contiguous();
      const auto whh = k::pack<T>(cptr<T>(whh_c), s.H, 3 * s.H, s.H, false);
      const auto w1p = k::pack<T>(cptr<T>(w1_c), s.H, s.width, s.H, false);
      lay.for_balanced_blocks(s.M, [&](long r0, long r1) {
        backward_rows<T>(s, lay, r0, r1, dy, f, cptr<std::int64_t>(batch), whh, w1p, p, drop, hs, rg, zg, ng, ghn, e, dgh, dgi_n, da, ds_all, dh0, dgate);
      });
      dw_hh = weight_gradient<T>(dgh, h_prev, TM, 3 * s.H, s.H);
      dw1 = weight_gradient<T>(da, u, TM, s.width, s.H);
      const Tensor ds_one = torch::cat({ds_all, ones}, 1).contiguous();
      // Everything else as ordered sums over the compact rows (deterministic for any thread count).
      qh = moments<T>(cptr<T>(dgh), 3 * s.H, TM, 3 * s.H, z);   // dGHᵀ Z
      qn = moments<T>(cptr<T>(dgi_n), s.H, TM, s.H, z);         // dGI_nᵀ Z
      db1 = moments<T>(cptr<T>(da), s.width, TM, s.width, ones);
      e_ds = moments<T>(cptr<T>(e), s.width, TM, s.width, ds_one);  // (width, 4): Eᵀ [dS, 1]
      db2 = moments<T>(cptr<T>(ds_all), 3, TM, 3, ones);
    });
    const Tensor db_hh = qh.select(1, 3).contiguous();
    const Tensor dw2 = e_ds.narrow(1, 0, 3).t().contiguous();
    const Tensor q = torch::cat({qh.narrow(0, 0, 2 * s.H), qn}, 0);  // dGIᵀ Z, (3H, 4 or 8)
    const Tensor db_ih = q.select(1, 3).contiguous();
    Tensor dw_ih, dw_state, db_state, dw_plan, db_plan;
    if (s.interaction) {
      const Tensor wcat = torch::cat({w_state, b_state.unsqueeze(1), w_plan, b_plan.unsqueeze(1)}, 1);  // (128, 8)
      Tensor dwcat;
      AT_DISPATCH_FLOATING_TYPES(q.scalar_type(), "fused_decode_input", [&] {
        dw_ih = product<scalar_t>(q, wcat, true);  // q wcatᵀ
        const Tensor w_ih_c = w_ih.contiguous(), q_c = q.contiguous();
        const auto qp = k::pack<scalar_t>(q_c.data_ptr<scalar_t>(), q_c.size(1), q_c.size(0), q_c.size(1), false);
        dwcat = torch::empty({w_ih_c.size(1), q_c.size(1)}, q_c.options());
        k::gemm_tn<scalar_t>(w_ih_c.size(1), w_ih_c.data_ptr<scalar_t>(), w_ih_c.size(1), qp, dwcat.data_ptr<scalar_t>(), q_c.size(1));  // w_ihᵀ q
      });
      dw_state = dwcat.narrow(1, 0, 3).contiguous();
      db_state = dwcat.select(1, 3).contiguous();
      dw_plan = dwcat.narrow(1, 4, 3).contiguous();
      db_plan = dwcat.select(1, 7).contiguous();
    } else {
      dw_ih = q.narrow(1, 0, 3).contiguous();
    }
    sd.clear();  // the buffers are large: free them now rather than with the graph
    return {dh0,     s.interaction ? dgate : Tensor(), Tensor(), Tensor(), dw_ih, db_ih, dw_hh, db_hh, dw_state, db_state,
            dw_plan, db_plan, dw1, db1.view({-1}), dw2, db2.view({-1}), Tensor(), Tensor(), Tensor(), Tensor()};  // none for the batch index and steps
  }
};

}  // namespace

struct DecoderInference::State {
  bool interaction = false;
  long H = 0, width = 0;
  Tensor w_state, c_state, w_plan, c_plan, b_hh, b1, w2, b2;
  k::PackedB<float> whh, w1;
};

DecoderInference::DecoderInference(const DecoderParams& p) {
  torch::NoGradGuard ng;
  auto state = std::make_shared<State>();
  State& st = *state;
  st.interaction = p.w_state.defined() && p.w_state.numel() > 0;
  st.H = p.w_hh.size(1);
  st.width = p.w1.size(0);
  const FoldedWeights f = fold_weights<float>(p, st.interaction);
  st.w_state = f.w_state;
  st.c_state = f.c_state;
  st.w_plan = f.w_plan;
  st.c_plan = f.c_plan;
  st.b_hh = p.b_hh.contiguous();
  st.b1 = p.b1.contiguous();
  st.w2 = p.w2.contiguous();
  st.b2 = p.b2.contiguous();
  const Tensor whh = p.w_hh.contiguous(), w1 = p.w1.contiguous();
  st.whh = k::pack<float>(whh.data_ptr<float>(), st.H, st.H, 3 * st.H, true);
  st.w1 = k::pack<float>(w1.data_ptr<float>(), st.H, st.H, st.width, true);
  state_ = std::move(state);
}

Tensor DecoderInference::decode(const Tensor& h0, const Tensor& gate, const Tensor& s0, const Tensor& plan, const Tensor& batch,
                                long h0_period) const {
  const State& st = *state_;
  const Tensor h = h0.contiguous(), s = s0.contiguous(), g = st.interaction ? gate.contiguous() : Tensor();
  const Tensor bi = batch.contiguous();
  const Shapes sh{h.size(0), st.H, plan.size(1), plan.size(0), st.width, st.interaction};
  if (bi.numel() != sh.M || bi.scalar_type() != torch::kLong) throw std::invalid_argument("DecoderInference: one int64 batch index per row");
  Tensor plan_term;
  if (st.interaction) plan_term = plan_term_of<float>(FoldedWeights{st.w_state, st.c_state, st.w_plan, st.c_plan}, plan, sh.B, sh.T, sh.H);
  Tensor y = torch::empty({sh.M, sh.T, 3}, h.options());
  const long H = sh.H;
  const Layout dense = Layout::of(sh.M, sh.T, nullptr);
  k::Buffer<float> gh0;
  if (h0_period > 0) {
    if (sh.M % h0_period != 0) throw std::invalid_argument("DecoderInference: the rows are not a whole number of h0 periods");
    gh0.resize(static_cast<std::size_t>(h0_period * 3 * H));
    k::gemm<float>(h0_period, h.data_ptr<float>(), H, st.whh, gh0.data(), 3 * H, st.b_hh.data_ptr<float>(), false);
  }
  for_row_blocks<float>(sh.M, [&](long r0, long r1) {
    const long rows = r1 - r0;
    // One set of slots for every step; the hidden state alternates between two buffers.
    k::Buffer<float> work(static_cast<std::size_t>(rows * (7 * H + sh.width)));
    float* w = work.data();
    float* hbuf[2] = {w, w + rows * H};
    std::copy(h.data_ptr<float>() + r0 * H, h.data_ptr<float>() + r1 * H, hbuf[0]);
    auto slots = [&](long t) {
      return Slots<float>{hbuf[t % 2], hbuf[(t + 1) % 2], w + 2 * rows * H, w + 3 * rows * H, w + 4 * rows * H,
                          w + 5 * rows * H, w + 6 * rows * H, w + 7 * rows * H, 0};
    };
    forward_rows<float>(sh, dense, r0, r1, s.data_ptr<float>(), st.interaction ? g.data_ptr<float>() : nullptr,
                        st.w_state.data_ptr<float>(), st.c_state.data_ptr<float>(),
                        st.interaction ? plan_term.data_ptr<float>() : nullptr, bi.data_ptr<std::int64_t>(), st.whh, st.w1,
                        st.b_hh.data_ptr<float>(),
                        st.b1.data_ptr<float>(), st.w2.data_ptr<float>(), st.b2.data_ptr<float>(), k::Dropout{}, slots,
                        y.data_ptr<float>(), h0_period > 0 ? gh0.data() : nullptr, h0_period);
  });
  return y;
}

Tensor dense_batch_index(int64_t batch, int64_t agents) {
  return torch::arange(batch, torch::kLong).repeat_interleave(agents);
}

Tensor fused_decode(const Tensor& h0, const Tensor& gate, const Tensor& s0, const Tensor& plan, const Tensor& batch,
                    const DecoderParams& p, double dropout, std::uint32_t seed, const Tensor& steps) {
  // Autograd functions take defined tensors only: the no-interaction variant passes empty ones.
  const auto or_empty = [&](const Tensor& t, torch::Dtype d) { return t.defined() ? t : torch::empty({0}, h0.options().dtype(d)); };
  const auto dt = h0.scalar_type();
  const auto apply = [&](const Tensor& h, const Tensor& g, const Tensor& s, const Tensor& b, const Tensor& st) {
    return FusedDecoder::apply(h, or_empty(g, dt), s, plan, p.w_ih, p.b_ih, p.w_hh, p.b_hh, or_empty(p.w_state, dt), or_empty(p.b_state, dt),
                               or_empty(p.w_plan, dt), or_empty(p.b_plan, dt), p.w1, p.b1, p.w2, p.b2, b, or_empty(st, torch::kLong), dropout,
                               static_cast<int64_t>(seed));
  };
  if (!steps.defined()) return apply(h0, gate, s0, batch, Tensor());
  // Longest first (stable), so that the rows running at each step are a prefix; back in order after.
  const Tensor sc = steps.to(torch::kLong).contiguous();
  const std::int64_t* sp = sc.data_ptr<std::int64_t>();
  std::vector<std::int64_t> order(static_cast<std::size_t>(sc.numel()));
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<std::int64_t>(i);
  std::stable_sort(order.begin(), order.end(), [&](std::int64_t a, std::int64_t b) { return sp[a] > sp[b]; });
  std::vector<std::int64_t> back(order.size());
  for (std::size_t i = 0; i < order.size(); ++i) back[static_cast<std::size_t>(order[i])] = static_cast<std::int64_t>(i);
  const Tensor perm = torch::tensor(order, torch::kLong), inverse = torch::tensor(back, torch::kLong);
  const Tensor y = apply(gather_rows(h0, perm), gate.defined() ? gather_rows(gate, perm) : Tensor(), s0.index_select(0, perm),
                         batch.index_select(0, perm), sc.index_select(0, perm));
  return gather_rows(y, inverse);
}

}  // namespace interplay::predictor
