#include "interplay/predictor/neural.hpp"

#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <string_view>
#include <sstream>
#include <stdexcept>

#include "fused_decoder.hpp"
#include "kernels.hpp"
#include "interplay/predictor/json_read.hpp"
#include "interplay/predictor/weights_format.hpp"
#include "interplay/sim/files.hpp"
#include "interplay/sim/hash.hpp"
#include "interplay/sim/rng.hpp"
#include "torch_model.hpp"

namespace interplay::predictor {

using torch::Tensor;
namespace fs = std::filesystem;

namespace {

constexpr double kParityTolerance = 1e-4;  // the reference README's bound on the prediction

[[noreturn]] void fail(const fs::path& file, const std::string& what) { throw std::runtime_error(file.string() + ": " + what); }

nlohmann::json read_json(const fs::path& file) { return read_json_file(file); }

std::vector<int64_t> shape_of(const nlohmann::json& j) { return json_integers<int64_t>(j); }

std::string shape_text(c10::IntArrayRef s) {
  std::ostringstream o;
  o << s;
  return o.str();
}


// Every parameter and buffer of the model by its state_dict name.
std::map<std::string, Tensor> state_of(PredictorNet& net) {
  std::map<std::string, Tensor> out;
  for (const auto& p : net->named_parameters()) out[p.key()] = p.value();
  for (const auto& b : net->named_buffers()) {
    // Our PositionalEncoding registers its dropout as a child, which has no buffers: only `pe`.
    out[b.key()] = b.value();
  }
  return out;
}

// Copies the named float32 tensors of a checked layout into the model; every model tensor must
// be given, with its exact shape, and nothing else.
void assign(PredictorNet& net, const WeightsLayout& layout, std::string_view data, const fs::path& file) {
  auto state = state_of(net);
  torch::NoGradGuard no_grad;
  std::set<std::string> given;
  for (const TensorSpan& t : layout.tensors) {
    const auto it = state.find(t.name);
    if (it == state.end()) fail(file, "tensor \"" + t.name + "\" is not part of this model (wrong variant or not a predictor checkpoint)");
    if (it->second.sizes() != c10::IntArrayRef(t.shape))
      fail(file, "tensor \"" + t.name + "\" has shape " + shape_text(t.shape) + ", the model expects " + shape_text(it->second.sizes()));
    std::vector<float> values = tensor_values(data, t, file.string());
    it->second.copy_(torch::from_blob(values.data(), t.shape, torch::kFloat));
    given.insert(t.name);
  }
  for (const auto& [name, t] : state)
    if (!given.count(name)) fail(file, "tensor \"" + name + "\" is missing");
}

// The model's sizes as the LibTorch side (ModelConfig) and a weights file (WeightsConfig) hold them.
template <class To, class From>
To sizes_as(const From& f) {
  To t;
  t.use_interaction = f.use_interaction;
  t.dim = f.dim;
  t.heads = f.heads;
  t.ffn_dim = f.ffn_dim;
  t.hidden = f.hidden;
  t.history = f.history;
  t.waypoints = f.waypoints;
  t.future = f.future;
  return t;
}

struct ReferenceWeights {
  ModelConfig config;
  std::string data;
  WeightsLayout layout;
};

ReferenceWeights read_reference(const fs::path& json_file) {
  const std::string index = read_file_bytes(json_file);
  // The data file's name is the one value needed before the layout can be checked.
  const nlohmann::json j = parse_json_strict(index, json_file.string());
  if (!j.is_object() || !j.contains("file") || !j["file"].is_string()) fail(json_file, "file: expected the weights file's name");
  const fs::path bin = json_file.parent_path() / j["file"].get<std::string>();
  ReferenceWeights w;
  w.data = read_file_bytes(bin);
  w.layout = parse_reference_index(index, json_file.string(), w.data, bin.string());
  w.config.use_interaction = w.layout.config.use_interaction;
  return w;
}

Tensor from_floats(const float* p, std::vector<int64_t> shape) {
  return torch::from_blob(const_cast<float*>(p), shape, torch::kFloat).clone();
}

}  // namespace

// ---------------------------------------------------------------- the predictor

std::string kernel_isa() { return kernels::isa_name(kernels::active_isa()); }

struct NeuralPredictor::Impl {
  ModelConfig config;
  PredictorNet net{nullptr};
  NeuralOptions options;

  void init(const ModelConfig& c, NeuralOptions o) {
    if (o.device != "cpu") {
      if (o.device == "cuda" && !torch::cuda::is_available())
        throw std::runtime_error("--device cuda: this LibTorch build has no CUDA (Debian's libtorch is CPU-only); use --device cpu");
      if (o.device != "cuda") throw std::runtime_error("--device " + o.device + ": expected cpu or cuda");
      throw std::runtime_error("--device cuda: the planning path runs on the CPU only in this version");
    }
    config = c;
    options = o;
    torch::set_num_threads(std::max(1, o.threads));
    net = PredictorNet(c);
    net->eval();
  }

  // The planning decoder (folded input layer, packed weights), built from the current weights on
  // first use and dropped whenever the weights may change (net_of).
  std::optional<DecoderInference> decoder;

  // Decodes K plans for the given agents of one encoded scene (B = 1): (K, n, 30, 3). Rows are
  // candidate-major (k * n + agent): the K candidates are the batch of one fused decode.
  Tensor fast_decode(const Encoded& e, const Tensor& idx, const Tensor& plans) {
    if (!decoder) decoder.emplace(decoder_params(*net));
    const int64_t K = plans.size(0), n = idx.size(0);
    const Tensor h0 = e.decoder_init_hidden[0].index_select(0, idx).repeat({K, 1});
    const Tensor s0 = e.current_state[0].index_select(0, idx).narrow(-1, 0, 3).repeat({K, 1});
    const Tensor gate = config.use_interaction ? e.gate[0].index_select(0, idx).repeat({K, 1}) : Tensor();
    return decoder->decode(h0, gate, s0, plans.narrow(-1, 0, 3), dense_batch_index(K, n), n).reshape({K, n, config.future, 3});
  }
};

NeuralPredictor::NeuralPredictor(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

PredictorNet& net_of(NeuralPredictor& p) {
  p.impl().decoder.reset();  // the caller may change the weights
  p.impl().net->clear_packed();
  return p.impl().net;
}
NeuralPredictor::~NeuralPredictor() = default;

std::unique_ptr<NeuralPredictor> NeuralPredictor::from_reference(const fs::path& weights_json, NeuralOptions options) {
  const ReferenceWeights w = read_reference(weights_json);
  auto impl = std::make_unique<Impl>();
  impl->init(w.config, options);
  assign(impl->net, w.layout, w.data, weights_json);
  return std::unique_ptr<NeuralPredictor>(new NeuralPredictor(std::move(impl)));
}

std::unique_ptr<NeuralPredictor> NeuralPredictor::create(bool use_interaction, std::uint64_t seed, NeuralOptions options) {
  torch::manual_seed(seed);  // the dropout masks' stream (draw_seed in model.cpp)
  ModelConfig c;
  c.use_interaction = use_interaction;
  auto impl = std::make_unique<Impl>();
  impl->init(c, options);
  initialize(*impl->net, sim::derive_seed(seed, 0x1417));
  return std::unique_ptr<NeuralPredictor>(new NeuralPredictor(std::move(impl)));
}

bool NeuralPredictor::use_interaction() const { return impl_->config.use_interaction; }
std::string NeuralPredictor::name() const { return impl_->config.use_interaction ? "neural" : "neural-nointeraction"; }

sim::Prediction NeuralPredictor::predict(const sim::Observation& obs, const sim::PlanBatch& plans) {
  c10::InferenceMode guard;
  sim::Prediction p;
  p.candidates = plans.count;
  constexpr int A = sim::Prediction::kAgents, T = sim::Prediction::kSteps;
  std::vector<int64_t> valid;
  for (int i = 0; i < A; ++i) {
    p.valid[static_cast<std::size_t>(i)] = obs.neighbors_state[static_cast<std::size_t>((i * 11 + 10) * 5)] != 0.0f;
    if (p.valid[static_cast<std::size_t>(i)]) valid.push_back(i);
  }
  const bool shared = !impl_->config.use_interaction || plans.count == 0;
  p.shared = shared;
  const int64_t K = shared ? 1 : plans.count;
  p.data.assign(static_cast<std::size_t>(K) * A * T * 3, 0.0f);
  if (valid.empty()) return p;
  const Encoded e = impl_->net->encode(from_floats(obs.ego_state.data(), {1, 11, 5}),
                                       from_floats(obs.neighbors_state.data(), {1, 5, 11, 5}),
                                       from_floats(obs.ego_map.data(), {1, 3, 51, 4}),
                                       from_floats(obs.neighbors_map.data(), {1, 5, 3, 51, 4}));
  const Tensor idx = torch::tensor(valid, torch::kLong);
  const Tensor plan_t = shared ? torch::zeros({1, T, 5}) : from_floats(plans.data.data(), {plans.count, T, 5});
  const Tensor out = impl_->fast_decode(e, idx, plan_t).contiguous();  // (K, n, T, 3)
  const float* src = out.data_ptr<float>();
  for (int64_t k = 0; k < K; ++k)
    for (std::size_t j = 0; j < valid.size(); ++j)
      std::memcpy(p.data.data() + (static_cast<std::size_t>(k) * A + static_cast<std::size_t>(valid[j])) * T * 3,
                  src + (static_cast<std::size_t>(k) * valid.size() + j) * T * 3, sizeof(float) * T * 3);
  return p;
}

void NeuralPredictor::save(const fs::path& file) const {
  std::string data;
  std::vector<TensorSpan> index;
  for (const auto& [name, t] : state_of(impl_->net)) {  // sorted by name, as the format wants
    const Tensor ct = t.detach().to(torch::kCPU).contiguous();
    index.push_back({name, ct.sizes().vec(), data.size(), static_cast<std::size_t>(ct.numel())});
    data.append(reinterpret_cast<const char*>(ct.data_ptr<float>()), static_cast<std::size_t>(ct.numel()) * sizeof(float));
  }
  sim::write_file_atomic(file, encode_ipred(sizes_as<WeightsConfig>(impl_->config), index, data));
}

std::unique_ptr<NeuralPredictor> NeuralPredictor::load(const fs::path& file, NeuralOptions options) {
  const std::string bytes = read_file_bytes(file);
  const WeightsLayout layout = parse_ipred(bytes, file.string());
  auto impl = std::make_unique<Impl>();
  impl->init(sizes_as<ModelConfig>(layout.config), options);
  assign(impl->net, layout, std::string_view(bytes).substr(layout.data_begin), file);
  return std::unique_ptr<NeuralPredictor>(new NeuralPredictor(std::move(impl)));
}

// ---------------------------------------------------------------- parity

ParityReport check_parity(const fs::path& weights_json, const fs::path& case_dir) {
  auto pred = NeuralPredictor::from_reference(weights_json);
  NeuralPredictor::Impl& m = pred->impl();
  const fs::path manifest = case_dir / "manifest.json";
  const nlohmann::json j = read_json(manifest);
  std::map<std::string, Tensor> t;
  try {
    for (const auto& e : j.at("tensors")) {
      const fs::path f = case_dir / e.at("file").get<std::string>();
      const std::string bytes = read_file_bytes(f);
      std::int64_t count = 1;
      const auto shape = shape_of(e.at("shape"));
      for (auto d : shape) {
        if (d < 1 || d > static_cast<std::int64_t>(bytes.size()) || count > static_cast<std::int64_t>(bytes.size()) / d)
          fail(f, "shape " + shape_text(shape) + " from the manifest does not fit the file's " + std::to_string(bytes.size()) + " bytes");
        count *= d;
      }
      if (bytes.size() != 4 * static_cast<std::size_t>(count))
        fail(f, "holds " + std::to_string(bytes.size()) + " bytes, expected " + std::to_string(4 * count) + " for shape " + shape_text(shape));
      const std::vector<float> values = tensor_values(bytes, {e.at("name"), shape, 0, static_cast<std::size_t>(count)}, f.string());
      t[e.at("name")] = from_floats(values.data(), shape);
    }
  } catch (const nlohmann::json::exception& e) {
    fail(manifest, std::string("unexpected manifest format: ") + e.what());
  }
  for (const char* need : {"ego_state", "neighbors_state", "ego_map", "neighbors_map", "plan", "prediction"})
    if (!t.count(need)) fail(manifest, std::string("the case has no tensor \"") + need + "\"");
  // The inputs' shapes are checked here, not by LibTorch deep inside the model.
  const int64_t B = t["plan"].dim() == 3 ? t["plan"].size(0) : -1;
  const std::map<std::string, std::vector<int64_t>> expected = {
      {"ego_state", {B, 11, 5}}, {"neighbors_state", {B, 5, 11, 5}}, {"ego_map", {B, 3, 51, 4}},
      {"neighbors_map", {B, 5, 3, 51, 4}}, {"plan", {B, 30, 5}}, {"prediction", {B, 5, 30, 3}}};
  for (const auto& [name, shape] : expected)
    if (B < 1 || t[name].sizes() != c10::IntArrayRef(shape))
      fail(manifest, "tensor \"" + name + "\" has shape " + shape_text(t[name].sizes()) + ", expected " + shape_text(shape) +
                         " (batch from \"plan\")");
  ParityReport r;
  r.case_dir = case_dir.string();
  r.batch = static_cast<int>(t["plan"].size(0));
  c10::InferenceMode guard;
  const Encoded e = m.net->encode(t["ego_state"], t["neighbors_state"], t["ego_map"], t["neighbors_map"]);
  const Tensor prediction = m.net->decode(e, t["plan"]);
  auto check = [&](const std::string& name, const Tensor& ours) {
    const auto it = t.find(name);
    if (it == t.end()) return;
    if (ours.sizes() != it->second.sizes())
      fail(case_dir, "tensor \"" + name + "\" has shape " + shape_text(it->second.sizes()) + ", ours " + shape_text(ours.sizes()));
    r.tensors.push_back({name, (ours - it->second).abs().max().item<double>(), kParityTolerance});
  };
  check("prediction", prediction);
  check("encoded_ego", e.encoded_ego);
  check("encoded_neighbors", e.encoded_neighbors);
  check("encoded_neighbor_map", e.encoded_neighbor_map);
  check("agent_agent", e.agent_agent);
  check("agent_map", e.agent_map);
  check("gate", e.gate);
  check("decoder_init_hidden", e.decoder_init_hidden);
  // The planning path (scene encoded once, decoder folded, one scene at a time) against the same reference.
  double fast_err = 0.0;
  for (int64_t b = 0; b < r.batch; ++b) {
    const Encoded eb = m.net->encode(t["ego_state"].narrow(0, b, 1), t["neighbors_state"].narrow(0, b, 1),
                                     t["ego_map"].narrow(0, b, 1), t["neighbors_map"].narrow(0, b, 1));
    const Tensor all = torch::arange(5, torch::kLong);
    const Tensor fast = m.fast_decode(eb, all, t["plan"].narrow(0, b, 1));  // (1, 5, 30, 3)
    fast_err = std::max(fast_err, (fast[0] - t["prediction"][b]).abs().max().item<double>());
  }
  r.tensors.push_back({"prediction (planning path)", fast_err, kParityTolerance});
  return r;
}

}  // namespace interplay::predictor
