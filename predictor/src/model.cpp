#include "torch_model.hpp"

#include <ATen/CPUGeneratorImpl.h>

#include <cmath>
#include <mutex>

#include "fused_attention.hpp"
#include "fused_decoder.hpp"
#include "fused_layers.hpp"
#include "interplay/sim/rng.hpp"

namespace interplay::predictor {

namespace nn = torch::nn;
namespace F = torch::nn::functional;
using torch::Tensor;

namespace {

// A dropout mask seed from torch's CPU generator, so checkpoints that save its state resume the
// same masks.
std::uint32_t draw_seed() {
  auto gen = at::detail::getDefaultCPUGenerator();
  std::lock_guard<std::mutex> lock(gen.mutex());
  return gen.get<at::CPUGeneratorImpl>()->random();
}

Tensor linear(const nn::LinearImpl& l, const Tensor& x, PackCache* cache) { return fused_linear(x, l.weight, l.bias, cache); }
Tensor linear(const Tensor& x, const Tensor& w, const Tensor& b, PackCache* cache) { return fused_linear(x, w, b, cache); }
Tensor layer_norm(const nn::LayerNormImpl& l, const Tensor& x) { return fused_layer_norm(x, l.weight, l.bias, l.options.eps()); }

// Linear -> ReLU -> Linear (the reference's two-layer MLPs), through fused_linear.
Tensor mlp(nn::Sequential& s, const Tensor& x, PackCache* cache) {
  return linear(*s[2]->as<nn::Linear>(), torch::relu(linear(*s[0]->as<nn::Linear>(), x, cache)), cache);
}

}  // namespace

PositionalEncodingImpl::PositionalEncodingImpl(int64_t length, int64_t dim, double dropout) {
  pe = register_buffer("pe", positional_table(length, dim).unsqueeze(0));
  drop = register_module("drop", nn::Dropout(dropout));
}

Tensor PositionalEncodingImpl::forward(const Tensor& x) {
  if (!fused) return drop(x + pe);
  const double p = is_training() ? drop->options.p() : 0.0;
  return hashed_dropout(x + pe, p, p > 0.0 ? draw_seed() : 0);
}

AttentionBlockImpl::AttentionBlockImpl(const std::string& attention_name, const ModelConfig& c) : heads(c.heads), dropout(c.dropout) {
  attention = register_module(attention_name, nn::MultiheadAttention(nn::MultiheadAttentionOptions(c.dim, c.heads).dropout(c.dropout)));
  ffn = register_module("ffn", nn::Sequential(nn::LayerNorm(nn::LayerNormOptions({c.dim})), nn::Linear(c.dim, c.ffn_dim),
                                              nn::ReLU(), nn::Dropout(c.dropout), nn::Linear(c.ffn_dim, c.dim),
                                              nn::LayerNorm(nn::LayerNormOptions({c.dim}))));
}

Tensor AttentionBlockImpl::forward(const Tensor& query, const Tensor& key, const Tensor& key_padding_mask) {
  if (!fused) {
    // LibTorch's attention is sequence-first; the reference is batch-first.
    const Tensor q = query.transpose(0, 1), k = key.transpose(0, 1);
    const Tensor out = std::get<0>(attention(q, k, k, key_padding_mask, /*need_weights=*/false));
    return ffn->forward(out.transpose(0, 1));
  }
  // MultiheadAttention's own computation (in_proj, per-head core, out_proj) with its parameters.
  const int64_t E = query.size(-1);
  const Tensor& w = attention->in_proj_weight;
  const Tensor& b = attention->in_proj_bias;
  const double p = is_training() ? dropout : 0.0;
  const std::uint32_t seed = p > 0.0 ? draw_seed() : 0;
  Tensor att;
  if (query.is_same(key)) {
    att = attention_core(linear(query, w, b, cache), Tensor(), key_padding_mask, heads, p, seed);
  } else if (query.size(1) == 1 && query.scalar_type() == torch::kFloat) {
    // One query over many keys (the lanes' waypoints, the map's lanes, an agent's history): the
    // key and value projections through the query and the weighted keys, not every key.
    att = key_space_attention(linear(query, w.narrow(0, 0, E), b.narrow(0, 0, E), cache), key, key_padding_mask.logical_not(),
                              w.narrow(0, E, E), w.narrow(0, 2 * E, E), b.narrow(0, 2 * E, E), heads, p, seed);
  } else {
    att = attention_core(linear(query, w.narrow(0, 0, E), b.narrow(0, 0, E), cache), linear(key, w.narrow(0, E, 2 * E), b.narrow(0, E, 2 * E), cache),
                         key_padding_mask, heads, p, seed);
  }
  const Tensor out = fused_linear(att, attention->out_proj->weight, attention->out_proj->bias, cache);
  // ffn: LayerNorm, Linear, ReLU, Dropout, Linear, LayerNorm.
  Tensor x = layer_norm(*ffn[0]->as<nn::LayerNorm>(), out);
  x = torch::relu(linear(*ffn[1]->as<nn::Linear>(), x, cache));
  x = hashed_dropout(x, p, p > 0.0 ? draw_seed() : 0);
  x = linear(*ffn[4]->as<nn::Linear>(), x, cache);
  return layer_norm(*ffn[5]->as<nn::LayerNorm>(), x);
}

AgentEncoderImpl::AgentEncoderImpl(const ModelConfig& c) {
  position = register_module("position", nn::Sequential(nn::Linear(5, 64), nn::ReLU(), nn::Linear(64, c.dim)));
  encode = register_module("encode", PositionalEncoding(c.history, c.dim, c.dropout));
  history_block = register_module("history", AttentionBlock("self_attention", c));
}

Tensor AgentEncoderImpl::forward(const Tensor& x) {
  // History steps are padding where x == 0 exactly; the current step never is.
  Tensor mask = x.select(-1, 0).eq(0);
  mask.select(-1, mask.size(-1) - 1).fill_(false);
  if (!fused) {
    const Tensor e = encode(position->forward(x));
    return history_block(e, e, mask).select(1, -1);
  }
  // Only the current step's output is used: its query alone over every step's keys (the same
  // function for that row).
  const Tensor e = encode(mlp(position, x, cache));
  return history_block(e.narrow(1, e.size(1) - 1, 1), e, mask).squeeze(1);
}

PredictorNetImpl::PredictorNetImpl(const ModelConfig& c) : config(c) {
  ego_net = register_module("ego_net", AgentEncoder(c));
  neighbor_net = register_module("neighbor_net", AgentEncoder(c));
  map_net = register_module("map_net", std::make_shared<nn::Module>());
  map_waypoint = map_net->register_module("waypoint", nn::Sequential(nn::Linear(4, 64), nn::ReLU(), nn::Linear(64, c.dim)));
  agent_map_holder = register_module("agent_map", std::make_shared<nn::Module>());
  map_position = agent_map_holder->register_module("position_encode", PositionalEncoding(c.waypoints, c.dim, c.dropout));
  lane_block = agent_map_holder->register_module("lane", AttentionBlock("cross_attention", c));
  map_block = agent_map_holder->register_module("map", AttentionBlock("cross_attention", c));
  agent_agent_holder = register_module("agent_agent", std::make_shared<nn::Module>());
  interaction_1 = agent_agent_holder->register_module("interaction_1", AttentionBlock("self_attention", c));
  interaction_2 = agent_agent_holder->register_module("interaction_2", AttentionBlock("self_attention", c));
  gate = register_module("gate", nn::Sequential(nn::Linear(2 * c.dim, 64), nn::ReLU(), nn::Linear(64, 1)));
  decoder = register_module("decoder", std::make_shared<nn::Module>());
  cell = decoder->register_module("cell", nn::GRUCell(nn::GRUCellOptions(c.use_interaction ? c.dim : 3, c.hidden)));
  if (c.use_interaction) {
    plan_input = decoder->register_module("plan_input", nn::Linear(3, c.dim));
    state_input = decoder->register_module("state_input", nn::Linear(3, c.dim));
  }
  decode_head = decoder->register_module("decode", nn::Sequential(nn::Dropout(c.dropout), nn::Linear(c.hidden, 64), nn::ELU(),
                                                                  nn::Linear(64, 3)));
  pack_cache = std::make_shared<PackCache>();
  for (const auto& m : modules(/*include_self=*/false)) {
    if (auto* a = m->as<AttentionBlockImpl>()) a->cache = pack_cache.get();
    if (auto* ae = m->as<AgentEncoderImpl>()) ae->cache = pack_cache.get();
  }
}

void PredictorNetImpl::clear_packed() { pack_cache->clear(); }

Encoded PredictorNetImpl::encode(const Tensor& ego_state, const Tensor& neighbors_state, const Tensor& ego_map,
                                 const Tensor& neighbors_map, bool skip_absent) {
  (void)ego_map;  // the reference encodes it and never uses it: skipping it changes nothing
  Encoded e;
  const int64_t B = neighbors_state.size(0), N = neighbors_state.size(1), L = neighbors_map.size(2),
                W = neighbors_map.size(3), D = config.dim;
  e.encoded_ego = ego_net(ego_state);
  e.current_state = neighbors_state.select(2, config.history - 1);
  const Tensor absent = e.current_state.select(-1, 0).eq(0);  // (B, N): a padded slot
  if (skip_absent) {
    // Absent agents are ignored keys in every attention that sees them and have no targets: their
    // encodings influence nothing, so they are not computed (zeros instead).
    const Tensor rows = absent.logical_not().reshape({B * N}).nonzero().squeeze(1);
    const Tensor enc = neighbor_net(neighbors_state.reshape({B * N, config.history, 5}).index_select(0, rows));
    e.encoded_neighbors = torch::zeros({B * N, D}, enc.options()).index_copy(0, rows, enc).reshape({B, N, D});
  } else {
    e.encoded_neighbors = neighbor_net(neighbors_state.reshape({B * N, config.history, 5})).reshape({B, N, D});
  }

  // Agent-agent: the ego (never masked) and the neighbours (absent where the current x == 0).
  Tensor agents = torch::cat({e.encoded_ego.unsqueeze(1), e.encoded_neighbors}, 1);
  Tensor agent_mask = torch::cat({torch::zeros({B, 1}, torch::kBool), absent}, 1);
  const Tensor o1 = interaction_1(agents, agents, agent_mask);
  const Tensor x2 = agents + o1;
  e.agent_agent = interaction_2(x2, x2, agent_mask);

  // Agent-map: per neighbour and lane, cross-attention over the waypoints, then over the lanes.
  Tensor wp_mask = neighbors_map.select(-1, 3).eq(0);  // (B, N, L, W)
  wp_mask.select(-1, 0).fill_(false);
  Tensor lane_mask = wp_mask.select(-1, 10).clone();  // a lane with < 11 real waypoints is ignored
  lane_mask.select(-1, 0).fill_(false);
  const Tensor agent_query = e.agent_agent.narrow(1, 1, N).reshape({B * N, D});
  Tensor lanes;
  if (skip_absent) {
    // Only the lanes the lane-level attention looks at (of present agents) are encoded.
    const Tensor groups = (lane_mask.logical_not() & absent.logical_not().unsqueeze(-1)).reshape({B * N * L}).nonzero().squeeze(1);
    const Tensor wp = neighbors_map.reshape({B * N * L, W, 4}).index_select(0, groups);
    const Tensor keys = map_position(fused_ ? mlp(map_waypoint, wp, pack_cache.get()) : map_waypoint->forward(wp));
    const Tensor query = gather_rows(agent_query, groups.div(L, "floor")).unsqueeze(1);
    const Tensor out = lane_block(query, keys, wp_mask.reshape({B * N * L, W}).index_select(0, groups)).reshape({-1, D});
    lanes = torch::zeros({B * N * L, D}, out.options()).index_copy(0, groups, out).reshape({B * N, L, D});
  } else {
    e.encoded_neighbor_map = fused_ ? mlp(map_waypoint, neighbors_map, pack_cache.get()) : map_waypoint->forward(neighbors_map);
    const Tensor query = (fused_ ? broadcast(agent_query, 1, L) : agent_query.unsqueeze(1).expand({B * N, L, D})).reshape({B * N * L, 1, D});
    const Tensor keys = map_position(e.encoded_neighbor_map.reshape({B * N * L, W, D}));
    lanes = lane_block(query, keys, wp_mask.reshape({B * N * L, W})).reshape({B * N, L, D});
  }
  e.agent_map = map_block(agent_query.unsqueeze(1), lanes, lane_mask.reshape({B * N, L})).reshape({B, N, D});

  if (fused_) {
    const Tensor pair = torch::cat({broadcast(e.encoded_ego, 1, N), e.encoded_neighbors}, -1);
    e.gate = det_sigmoid(mlp(gate, pair, pack_cache.get()));
  } else {
    const Tensor pair = torch::cat({e.encoded_ego.unsqueeze(1).expand({B, N, D}), e.encoded_neighbors}, -1);
    e.gate = torch::sigmoid(gate->forward(pair));
  }
  e.decoder_init_hidden = torch::cat({e.agent_map, e.encoded_neighbors, e.agent_agent.narrow(1, 1, N)}, -1);
  return e;
}

Tensor PredictorNetImpl::decode(const Encoded& e, const Tensor& plan) {
  const int64_t B = e.decoder_init_hidden.size(0), N = e.decoder_init_hidden.size(1);
  Tensor h = e.decoder_init_hidden.reshape({B * N, config.hidden});
  Tensor s = e.current_state.narrow(-1, 0, 3).reshape({B * N, 3});
  const Tensor g = e.gate.reshape({B * N, 1});
  std::vector<Tensor> out;
  out.reserve(static_cast<std::size_t>(config.future));
  for (int64_t t = 0; t < config.future; ++t) {
    Tensor in;
    if (config.use_interaction) {
      const Tensor p = plan.select(1, t).narrow(-1, 0, 3).unsqueeze(1).expand({B, N, 3}).reshape({B * N, 3});
      in = state_input(s) + plan_input(p) * g;
    } else {
      in = s;
    }
    h = cell(in, h);
    s = decode_head->forward(h) + s;
    out.push_back(s);
  }
  return torch::stack(out, 1).reshape({B, N, config.future, 3});
}

DecoderParams decoder_params(PredictorNetImpl& net) {
  DecoderParams p;
  p.w_ih = net.cell->weight_ih;
  p.b_ih = net.cell->bias_ih;
  p.w_hh = net.cell->weight_hh;
  p.b_hh = net.cell->bias_hh;
  if (net.config.use_interaction) {
    p.w_state = net.state_input->weight;
    p.b_state = net.state_input->bias;
    p.w_plan = net.plan_input->weight;
    p.b_plan = net.plan_input->bias;
  }
  const auto lin1 = net.decode_head[1]->as<nn::Linear>(), lin2 = net.decode_head[3]->as<nn::Linear>();
  p.w1 = lin1->weight;
  p.b1 = lin1->bias;
  p.w2 = lin2->weight;
  p.b2 = lin2->bias;
  return p;
}

Tensor PredictorNetImpl::decode_fused(const Encoded& e, const Tensor& plan, bool skip_absent, const Tensor& future_steps) {
  const int64_t B = e.decoder_init_hidden.size(0), N = e.decoder_init_hidden.size(1);
  const DecoderParams p = decoder_params(*this);
  const double dropout = is_training() ? config.dropout : 0.0;
  const std::uint32_t seed = dropout > 0.0 ? draw_seed() : 0;
  Tensor h0 = e.decoder_init_hidden.reshape({B * N, config.hidden});
  Tensor gate = config.use_interaction ? e.gate.reshape({B * N, 1}) : Tensor();
  Tensor s0 = e.current_state.narrow(-1, 0, 3).reshape({B * N, 3});
  if (!skip_absent) {
    const Tensor y = fused_decode(h0, gate, s0, plan.narrow(-1, 0, 3), dense_batch_index(B, N), p, dropout, seed);
    return y.reshape({B, N, config.future, 3});
  }
  // Only present agents are decoded; absent ones get zeros (they have no targets).
  const Tensor rows = e.current_state.select(-1, 0).ne(0).reshape({B * N}).nonzero().squeeze(1);
  h0 = h0.index_select(0, rows);
  if (gate.defined()) gate = gate.index_select(0, rows);
  s0 = s0.index_select(0, rows);
  const Tensor steps = future_steps.defined() ? future_steps.reshape({B * N}).to(torch::kLong).index_select(0, rows) : Tensor();
  const Tensor y = fused_decode(h0, gate, s0, plan.narrow(-1, 0, 3), rows.div(N, "floor"), p, dropout, seed, steps);
  return torch::zeros({B * N, config.future, 3}, y.options()).index_copy(0, rows, y).reshape({B, N, config.future, 3});
}

Tensor PredictorNetImpl::forward(const Tensor& ego_state, const Tensor& neighbors_state, const Tensor& ego_map,
                                 const Tensor& neighbors_map, const Tensor& plan) {
  const Encoded e = encode(ego_state, neighbors_state, ego_map, neighbors_map);
  return fused_ ? decode_fused(e, plan) : decode(e, plan);
}

void initialize(PredictorNetImpl& net, std::uint64_t seed) {
  torch::NoGradGuard ng;
  sim::Rng rng(seed);
  auto fill = [&](Tensor& t, double bound) {
    Tensor c = t.contiguous();
    float* p = c.data_ptr<float>();
    for (int64_t i = 0; i < c.numel(); ++i) p[i] = static_cast<float>(rng.uniform(-bound, bound));
    t.copy_(c);
  };
  for (const auto& m : net.modules(/*include_self=*/false)) {
    if (auto* lin = m->as<nn::LinearImpl>()) {
      const double bound = 1.0 / std::sqrt(static_cast<double>(lin->weight.size(1)));
      fill(lin->weight, bound);
      if (lin->bias.defined()) fill(lin->bias, bound);
    } else if (auto* ln = m->as<nn::LayerNormImpl>()) {
      ln->weight.fill_(1.0);
      ln->bias.fill_(0.0);
    } else if (auto* gru = m->as<nn::GRUCellImpl>()) {
      const double bound = 1.0 / std::sqrt(static_cast<double>(gru->options.hidden_size()));
      for (Tensor* t : {&gru->weight_ih, &gru->weight_hh, &gru->bias_ih, &gru->bias_hh}) fill(*t, bound);
    } else if (auto* mha = m->as<nn::MultiheadAttentionImpl>()) {
      const double e = static_cast<double>(mha->in_proj_weight.size(1));
      fill(mha->in_proj_weight, std::sqrt(6.0 / (e + 3.0 * e)));  // Xavier: fan_in e, fan_out 3e
      mha->in_proj_bias.fill_(0.0);
    }
  }
  // MultiheadAttention zeroes its output projection's bias after the Linear's own init.
  for (const auto& m : net.modules(/*include_self=*/false))
    if (auto* mha = m->as<nn::MultiheadAttentionImpl>()) mha->out_proj->bias.fill_(0.0);
}

void PredictorNetImpl::set_fused(bool on) {
  fused_ = on;
  for (const auto& m : modules(/*include_self=*/false)) {
    if (auto* a = m->as<AttentionBlockImpl>()) a->fused = on;
    if (auto* pe = m->as<PositionalEncodingImpl>()) pe->fused = on;
    if (auto* ae = m->as<AgentEncoderImpl>()) ae->fused = on;
  }
}

}  // namespace interplay::predictor
