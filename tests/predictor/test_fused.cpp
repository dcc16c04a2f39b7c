// The fused training kernels against LibTorch autograd on the reference modules (float32), against
// finite differences (float64, a tiny configuration), across thread counts and across the kernel
// sets (AVX-512, AVX2, scalar: the same bits). White-box: includes predictor/src.

// LibTorch first: glog's CHECK macros must be replaced by doctest's, not the other way round.
#include <torch/torch.h>
// clang-format off
#include <doctest/doctest.h>
// clang-format on

#include <map>
#include <string>

#include "fused_decoder.hpp"
#include "torch_model.hpp"
#include "kernels.hpp"

using namespace interplay::predictor;
using torch::Tensor;

namespace {

constexpr double kGradRelative = 1e-4;   // float32 fused vs autograd, per tensor, relative to its largest entry
constexpr double kFiniteDifference = 1e-6;  // float64 analytic vs central differences, relative

struct Inputs {
  Tensor ego, neighbors, ego_map, neighbors_map, plan, weight, mask;
};

// A batch with padded agents (all-zero neighbours), padded steps (mask 0) and random values.
Inputs random_inputs(int64_t B, torch::Dtype dtype, uint64_t seed) {
  torch::manual_seed(seed);
  const auto o = torch::TensorOptions().dtype(dtype);
  Inputs in;
  in.ego = torch::rand({B, 11, 5}, o) * 20 + 0.5;
  in.neighbors = torch::rand({B, 5, 11, 5}, o) * 20 + 0.5;
  in.ego_map = torch::rand({B, 3, 51, 4}, o) * 20 + 0.5;
  in.neighbors_map = torch::rand({B, 5, 3, 51, 4}, o) * 20 + 0.5;
  in.plan = torch::rand({B, 30, 5}, o) * 10;
  in.neighbors.index_put_({0, 2}, 0);      // padded agent
  in.neighbors.index_put_({B - 1, 4}, 0);
  in.neighbors.index_put_({1, 1, torch::indexing::Slice(0, 6)}, 0);  // padded history steps
  in.weight = torch::randn({B, 5, 30, 3}, o);
  in.mask = (torch::rand({B, 5, 30}, o) > 0.2).to(dtype);  // padded future steps
  in.mask.index_put_({0, 2}, 0);
  in.mask.index_put_({B - 1, 4}, 0);
  return in;
}

std::map<std::string, Tensor> gradients(PredictorNet& net, const Inputs& in, bool fused) {
  for (auto& p : net->parameters()) p.mutable_grad() = Tensor();
  net->set_fused(fused);
  const Tensor out = net->forward(in.ego, in.neighbors, in.ego_map, in.neighbors_map, in.plan);
  (out * in.weight * in.mask.unsqueeze(-1)).sum().backward();
  std::map<std::string, Tensor> g;
  for (const auto& p : net->named_parameters())
    if (p.value().grad().defined()) g[p.key()] = p.value().grad().clone();
  g["(output)"] = out.detach();
  return g;
}

double relative(const Tensor& a, const Tensor& b) {
  return ((a - b).abs().max() / b.abs().max().clamp_min(1e-12)).item<double>();
}

void check_against_reference(bool interaction) {
  ModelConfig c;
  c.use_interaction = interaction;
  torch::manual_seed(5);
  PredictorNet net(c);
  net->eval();  // dropout off: the reference and the fused path see the same function
  const Inputs in = random_inputs(6, torch::kFloat, 17);
  const auto ref = gradients(net, in, false), fused = gradients(net, in, true);
  CHECK(ref.size() == fused.size());
  int decoder_tensors = 0;
  for (const auto& [name, g] : ref) {
    CAPTURE(name);
    REQUIRE(fused.count(name));
    CHECK(relative(fused.at(name), g) < kGradRelative);
    decoder_tensors += name.rfind("decoder.", 0) == 0;
  }
  CHECK(decoder_tensors == (interaction ? 12 : 8));
}

// The decoder alone in float64 on a tiny problem: parameters, h0 and gate as leaves.
struct TinyDecoder {
  DecoderParams p;
  Tensor h0, gate, s0, plan, weight, batch;
  int64_t agents = 3;
  std::vector<Tensor*> leaves;

  explicit TinyDecoder(bool interaction) {
    torch::manual_seed(23);
    const auto o = torch::TensorOptions().dtype(torch::kDouble);
    const int64_t B = 2, M = B * agents, H = 16, T = 4, I = 8, W = 16;
    auto leaf = [&](std::vector<int64_t> shape, double scale) { return (torch::randn(shape, o) * scale).requires_grad_(true); };
    p.w_ih = leaf({3 * H, interaction ? I : 3}, 0.3);
    p.b_ih = leaf({3 * H}, 0.1);
    p.w_hh = leaf({3 * H, H}, 0.3);
    p.b_hh = leaf({3 * H}, 0.1);
    if (interaction) {
      p.w_state = leaf({I, 3}, 0.3);
      p.b_state = leaf({I}, 0.1);
      p.w_plan = leaf({I, 3}, 0.3);
      p.b_plan = leaf({I}, 0.1);
      gate = leaf({M, 1}, 0.5);
    }
    p.w1 = leaf({W, H}, 0.3);
    p.b1 = leaf({W}, 0.1);
    p.w2 = leaf({3, W}, 0.3);
    p.b2 = leaf({3}, 0.1);
    h0 = leaf({M, H}, 0.5);
    s0 = torch::randn({M, 3}, o);
    plan = torch::randn({B, T, 3}, o);
    weight = torch::randn({M, T, 3}, o);
    batch = dense_batch_index(B, agents);
    for (Tensor* t : {&p.w_ih, &p.b_ih, &p.w_hh, &p.b_hh, &p.w_state, &p.b_state, &p.w_plan, &p.b_plan, &p.w1, &p.b1, &p.w2,
                      &p.b2, &h0, &gate})
      if (t->defined()) leaves.push_back(t);
  }
  Tensor loss(double dropout) const { return (fused_decode(h0, gate, s0, plan, batch, p, dropout, 99) * weight).sum(); }
};

void check_finite_differences(bool interaction, double dropout) {
  TinyDecoder d(interaction);
  d.loss(dropout).backward();
  const double eps = 1e-6;
  for (Tensor* leaf : d.leaves) {
    const Tensor analytic = leaf->grad().clone();
    Tensor flat = leaf->detach().view({-1});  // shares storage with the leaf
    double worst = 0.0;
    for (int64_t i = 0; i < flat.numel(); ++i) {
      torch::NoGradGuard ng;
      const double x = flat[i].item<double>();
      flat[i] = x + eps;
      const double up = d.loss(dropout).item<double>();
      flat[i] = x - eps;
      const double down = d.loss(dropout).item<double>();
      flat[i] = x;
      const double numeric = (up - down) / (2 * eps);
      const double a = analytic.view({-1})[i].item<double>();
      worst = std::max(worst, std::abs(a - numeric) / std::max(1.0, std::abs(numeric)));
    }
    CHECK(worst < kFiniteDifference);
  }
}

// Every kernel set this CPU runs, each forced in turn.
template <class F>
void for_each_isa(F&& f) {
  for (kernels::Isa isa : kernels::supported_isas()) {
    CAPTURE(std::string(kernels::isa_name(isa)));
    const kernels::IsaScope scope(isa);
    f(isa);
  }
}

}  // namespace

TEST_CASE("fused decoder: every gradient equals LibTorch autograd on the reference modules (float32), on every kernel set") {
  for_each_isa([](kernels::Isa) {
    check_against_reference(true);
    check_against_reference(false);
  });
}

TEST_CASE("fused decoder: float64 gradients equal central finite differences") {
  for (bool interaction : {true, false})
    for (double dropout : {0.0, 0.5}) {
      CAPTURE(interaction);
      CAPTURE(dropout);
      check_finite_differences(interaction, dropout);
    }
}

TEST_CASE("fused decoder: dropout keeps about 1 - p of the units and its mask follows the seed") {
  TinyDecoder d(true);
  torch::NoGradGuard ng;
  const Tensor a = fused_decode(d.h0, d.gate, d.s0, d.plan, d.batch, d.p, 0.3, 1);
  const Tensor b = fused_decode(d.h0, d.gate, d.s0, d.plan, d.batch, d.p, 0.3, 1);
  const Tensor c = fused_decode(d.h0, d.gate, d.s0, d.plan, d.batch, d.p, 0.3, 2);
  CHECK(torch::equal(a, b));
  CHECK_FALSE(torch::equal(a, c));
  kernels::Dropout drop{0.3f, 7};
  int kept = 0;
  for (std::uint32_t i = 0; i < 100000; ++i) kept += drop.keep(i);
  CHECK(kept == doctest::Approx(70000).epsilon(0.01));
}

TEST_CASE("fused decoder: results are bit-identical for 1 and 2 threads, on every kernel set") {
  ModelConfig c;
  torch::manual_seed(8);
  PredictorNet net(c);
  net->train();
  const Inputs in = random_inputs(8, torch::kFloat, 3);
  const Encoded e = [&] {
    torch::NoGradGuard ng;
    return net->encode(in.ego, in.neighbors, in.ego_map, in.neighbors_map);
  }();
  const int before = torch::get_num_threads();
  for_each_isa([&](kernels::Isa) {
    std::map<std::string, Tensor> g[2];
    for (int threads : {1, 2}) {
      torch::set_num_threads(threads);
      torch::manual_seed(1);  // the same dropout masks
      Tensor h0 = e.decoder_init_hidden.clone().requires_grad_(true), gate = e.gate.clone().requires_grad_(true);
      Encoded leaves = e;
      leaves.decoder_init_hidden = h0;
      leaves.gate = gate;
      for (auto& p : net->parameters()) p.mutable_grad() = Tensor();
      const Tensor out = net->decode_fused(leaves, in.plan);
      (out * in.weight).sum().backward();
      auto& m = g[threads - 1];
      m["(output)"] = out.detach();
      m["(h0)"] = h0.grad();
      m["(gate)"] = gate.grad();
      for (const auto& p : net->named_parameters())
        if (p.value().grad().defined()) m[p.key()] = p.value().grad().clone();
    }
    for (const auto& [name, t] : g[0]) {
      CAPTURE(name);
      CHECK(torch::equal(t, g[1].at(name)));
    }
  });
  torch::set_num_threads(before);
}

TEST_CASE("every kernel set gives the same bits: the whole model's outputs and gradients, training mode, 1 and 2 threads") {
  ModelConfig c;
  torch::manual_seed(9);
  PredictorNet net(c);
  net->train();  // dropout on: its masks must agree too
  const Inputs in = random_inputs(5, torch::kFloat, 4);
  const int before = torch::get_num_threads();
  std::map<std::string, Tensor> first;
  std::string first_name;
  for_each_isa([&](kernels::Isa isa) {
    for (int threads : {1, 2}) {
      CAPTURE(threads);
      torch::set_num_threads(threads);
      torch::manual_seed(77);
      const auto g = gradients(net, in, true);
      if (first.empty()) {
        first = g;
        first_name = std::string(kernels::isa_name(isa)) + " x" + std::to_string(threads);
        continue;
      }
      CAPTURE(first_name);
      REQUIRE(g.size() == first.size());
      for (const auto& [name, t] : g) {
        CAPTURE(name);
        CHECK(torch::equal(t, first.at(name)));
      }
    }
  });
  torch::set_num_threads(before);
  if (kernels::supported_isas().size() < 2) MESSAGE("this CPU runs only the scalar kernels: thread counts compared, kernel sets not");
}

TEST_CASE("training's sparse path (absent agents and ignored lanes left out) is the same function for present agents") {
  ModelConfig c;
  torch::manual_seed(12);
  PredictorNet net(c);
  net->eval();  // the same (no) dropout on both paths
  Inputs in = random_inputs(6, torch::kFloat, 21);
  // Some lanes with fewer than 11 real waypoints (ignored by the lane attention except lane 0).
  in.neighbors_map.index_put_({2, 1, 1, torch::indexing::Slice(8, torch::indexing::None)}, 0);
  in.neighbors_map.index_put_({3, 0, 0, torch::indexing::Slice(5, torch::indexing::None)}, 0);
  const Tensor present = in.neighbors.select(2, 10).select(-1, 0).ne(0).to(torch::kFloat);  // (B, 5)
  auto run = [&](bool sparse) {
    for (auto& p : net->parameters()) p.mutable_grad() = Tensor();
    const Encoded e = net->encode(in.ego, in.neighbors, in.ego_map, in.neighbors_map, sparse);
    const Tensor out = net->decode_fused(e, in.plan, sparse);
    (out * in.weight * (in.mask * present.unsqueeze(-1)).unsqueeze(-1)).sum().backward();
    std::map<std::string, Tensor> g;
    for (const auto& p : net->named_parameters())
      if (p.value().grad().defined()) g[p.key()] = p.value().grad().clone();
    g["(present outputs)"] = (out * present.view({6, 5, 1, 1})).detach();
    return g;
  };
  const auto dense = run(false), sparse = run(true);
  for (const auto& [name, t] : dense) {
    CAPTURE(name);
    REQUIRE(sparse.count(name));
    CHECK(relative(sparse.at(name), t) < 1e-5);
  }
}

TEST_CASE("fused decoder: rows decoded up to their own step counts are the same function where later steps are not read") {
  for (bool interaction : {true, false}) {
    CAPTURE(interaction);
    TinyDecoder d(interaction);  // 6 rows, 4 steps, float64
    const Tensor steps = torch::tensor({4, 0, 2, 4, 1, 3}, torch::kLong);  // unordered, one row with none
    Tensor until = torch::zeros({6, 4, 1}, torch::kDouble);
    for (int64_t m = 0; m < 6; ++m) until.index_put_({m, torch::indexing::Slice(0, steps[m].item<int64_t>())}, 1.0);
    auto grads = [&](bool partial) {
      for (Tensor* l : d.leaves) l->mutable_grad() = Tensor();
      const Tensor y = partial ? fused_decode(d.h0, d.gate, d.s0, d.plan, d.batch, d.p, 0.0, 5, steps)
                               : fused_decode(d.h0, d.gate, d.s0, d.plan, d.batch, d.p, 0.0, 5);
      (y * d.weight * until).sum().backward();
      std::vector<Tensor> g{(y * until).detach(), y.detach()};
      for (Tensor* l : d.leaves) g.push_back(l->grad().defined() ? l->grad().clone() : torch::zeros_like(*l));
      return g;
    };
    const auto full = grads(false), part = grads(true);
    CHECK(torch::allclose(part[0], full[0], 1e-12, 1e-13));            // the running steps: the same values
    CHECK(torch::equal(part[1] * (1 - until), torch::zeros_like(part[1])));  // later steps: 0
    for (std::size_t i = 2; i < full.size(); ++i) {
      CAPTURE(i);
      CHECK(torch::allclose(part[i], full[i], 1e-10, 1e-12));
    }
  }
}
