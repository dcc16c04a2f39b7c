#include "interplay/predictor/neural.hpp"

#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "fused_decoder.hpp"
#include "kernels.hpp"
#include "interplay/sim/hash.hpp"
#include "torch_model.hpp"

namespace interplay::predictor {

using torch::Tensor;
namespace fs = std::filesystem;

namespace {

constexpr char kMagic[8] = {'I', 'P', 'L', 'Y', 'P', 'R', 'E', 'D'};
constexpr std::uint32_t kFormatVersion = 1;
constexpr double kParityTolerance = 1e-4;  // the reference README's bound on the prediction

[[noreturn]] void fail(const fs::path& file, const std::string& what) { throw std::runtime_error(file.string() + ": " + what); }

nlohmann::json read_json(const fs::path& file) {
  std::ifstream in(file);
  if (!in) fail(file, "cannot open");
  try {
    nlohmann::json j;
    in >> j;
    return j;
  } catch (const nlohmann::json::exception& e) {
    fail(file, std::string("not valid JSON: ") + e.what());
  }
}

std::vector<char> read_bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) fail(file, "cannot open");
  return std::vector<char>(std::istreambuf_iterator<char>(in), {});
}

std::vector<int64_t> shape_of(const nlohmann::json& j) { return j.get<std::vector<int64_t>>(); }

std::string shape_text(c10::IntArrayRef s) {
  std::ostringstream o;
  o << s;
  return o.str();
}

std::uint64_t fnv64(const char* p, std::size_t n) { return sim::fnv1a64(p, n); }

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

// Copies named float32 tensors from a buffer into the model; every model tensor must be given,
// with its exact shape, and nothing else.
void assign(PredictorNet& net, const std::vector<std::pair<std::string, std::pair<std::vector<int64_t>, const float*>>>& tensors,
            const fs::path& file) {
  auto state = state_of(net);
  torch::NoGradGuard no_grad;
  std::size_t used = 0;
  for (const auto& [name, shape_data] : tensors) {
    const auto it = state.find(name);
    if (it == state.end()) fail(file, "tensor \"" + name + "\" is not part of this model (wrong variant or not a predictor checkpoint)");
    const auto& [shape, data] = shape_data;
    if (it->second.sizes() != c10::IntArrayRef(shape))
      fail(file, "tensor \"" + name + "\" has shape " + shape_text(shape) + ", the model expects " + shape_text(it->second.sizes()));
    it->second.copy_(torch::from_blob(const_cast<float*>(data), shape, torch::kFloat));
    ++used;
  }
  if (used != state.size()) {
    for (const auto& [name, t] : state) {
      bool found = false;
      for (const auto& x : tensors) found |= x.first == name;
      if (!found) fail(file, "tensor \"" + name + "\" is missing");
    }
  }
}

struct ReferenceWeights {
  ModelConfig config;
  std::vector<char> data;
  std::vector<std::pair<std::string, std::pair<std::vector<int64_t>, const float*>>> tensors;
};

ReferenceWeights read_reference(const fs::path& json_file) {
  const nlohmann::json j = read_json(json_file);
  ReferenceWeights w;
  try {
    if (j.at("dtype") != "float32" || j.at("byte_order") != "little") fail(json_file, "expected little-endian float32 weights");
    const fs::path bin = json_file.parent_path() / j.at("file").get<std::string>();
    w.data = read_bytes(bin);
    const auto total = j.at("total_bytes").get<std::size_t>();
    if (w.data.size() != total)
      fail(bin, "holds " + std::to_string(w.data.size()) + " bytes, the index says " + std::to_string(total) + " (truncated?)");
    bool has_plan_input = false;
    for (const auto& t : j.at("tensors")) {
      const std::string name = t.at("name");
      const auto shape = shape_of(t.at("shape"));
      const auto offset = t.at("offset").get<std::size_t>(), nbytes = t.at("nbytes").get<std::size_t>();
      std::size_t count = 1;
      for (auto d : shape) count *= static_cast<std::size_t>(d);
      if (nbytes != 4 * count || offset + nbytes > w.data.size()) fail(json_file, "tensor \"" + name + "\" lies outside the weights file");
      const auto* p = reinterpret_cast<const float*>(w.data.data() + offset);
      // The index's float64 sum is a cheap check that the bytes are the ones exported.
      double sum = 0.0;
      for (std::size_t i = 0; i < count; ++i) sum += p[i];
      const double expected = t.at("sum").get<double>();
      if (std::abs(sum - expected) > 1e-6 * std::max(1.0, std::abs(expected)) + 1e-5)
        fail(bin, "tensor \"" + name + "\" does not match its checksum (corrupt file?)");
      has_plan_input |= name == "decoder.plan_input.weight";
      w.tensors.push_back({name, {shape, p}});
    }
    w.config.use_interaction = has_plan_input;
  } catch (const nlohmann::json::exception& e) {
    fail(json_file, std::string("unexpected index format: ") + e.what());
  }
  return w;
}

Tensor from_floats(const float* p, std::vector<int64_t> shape) {
  return torch::from_blob(const_cast<float*>(p), shape, torch::kFloat).clone();
}

}  // namespace

// ---------------------------------------------------------------- the predictor

std::string kernel_isa() { return kernels::active_isa() == kernels::Isa::kAvx512 ? "avx512" : "portable"; }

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
    return decoder->decode(h0, gate, s0, plans.narrow(-1, 0, 3), dense_batch_index(K, n)).reshape({K, n, config.future, 3});
  }
};

NeuralPredictor::NeuralPredictor(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

PredictorNet& net_of(NeuralPredictor& p) {
  p.impl().decoder.reset();  // the caller may change the weights
  return p.impl().net;
}
NeuralPredictor::~NeuralPredictor() = default;

std::unique_ptr<NeuralPredictor> NeuralPredictor::from_reference(const fs::path& weights_json, NeuralOptions options) {
  const ReferenceWeights w = read_reference(weights_json);
  auto impl = std::make_unique<Impl>();
  impl->init(w.config, options);
  assign(impl->net, w.tensors, weights_json);
  return std::unique_ptr<NeuralPredictor>(new NeuralPredictor(std::move(impl)));
}

std::unique_ptr<NeuralPredictor> NeuralPredictor::create(bool use_interaction, std::uint64_t seed, NeuralOptions options) {
  torch::manual_seed(seed);
  ModelConfig c;
  c.use_interaction = use_interaction;
  auto impl = std::make_unique<Impl>();
  impl->init(c, options);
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
  nlohmann::json header;
  const ModelConfig& c = impl_->config;
  header["config"] = {{"use_interaction", c.use_interaction}, {"dim", c.dim}, {"heads", c.heads}, {"ffn_dim", c.ffn_dim},
                      {"hidden", c.hidden}, {"history", c.history}, {"waypoints", c.waypoints}, {"future", c.future}};
  std::string data;
  nlohmann::json index = nlohmann::json::array();
  for (const auto& [name, t] : state_of(impl_->net)) {
    const Tensor ct = t.detach().to(torch::kCPU).contiguous();
    index.push_back({{"name", name}, {"shape", ct.sizes().vec()}, {"offset", data.size()}});
    data.append(reinterpret_cast<const char*>(ct.data_ptr<float>()), static_cast<std::size_t>(ct.numel()) * sizeof(float));
  }
  header["tensors"] = index;
  header["data_bytes"] = data.size();
  header["data_fnv64"] = fnv64(data.data(), data.size());
  const std::string h = header.dump();
  const fs::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) fail(tmp, "cannot write");
    const std::uint64_t hlen = h.size();
    out.write(kMagic, sizeof kMagic);
    out.write(reinterpret_cast<const char*>(&kFormatVersion), sizeof kFormatVersion);
    out.write(reinterpret_cast<const char*>(&hlen), sizeof hlen);
    out.write(h.data(), static_cast<std::streamsize>(h.size()));
    out.write(data.data(), static_cast<std::streamsize>(data.size()));
    if (!out) fail(tmp, "write failed (disk full?)");
  }
  fs::rename(tmp, file);
}

std::unique_ptr<NeuralPredictor> NeuralPredictor::load(const fs::path& file, NeuralOptions options) {
  const std::vector<char> bytes = read_bytes(file);
  const std::size_t fixed = sizeof kMagic + sizeof(std::uint32_t) + sizeof(std::uint64_t);
  if (bytes.size() < fixed || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    fail(file, "not an interplay predictor checkpoint (bad magic)");
  std::uint32_t version = 0;
  std::uint64_t hlen = 0;
  std::memcpy(&version, bytes.data() + sizeof kMagic, sizeof version);
  std::memcpy(&hlen, bytes.data() + sizeof kMagic + sizeof version, sizeof hlen);
  if (version != kFormatVersion)
    fail(file, "checkpoint format version " + std::to_string(version) + ", this build reads version " + std::to_string(kFormatVersion));
  if (hlen > bytes.size() - fixed) fail(file, "truncated header");
  nlohmann::json header;
  try {
    header = nlohmann::json::parse(std::string(bytes.data() + fixed, hlen));
  } catch (const nlohmann::json::exception& e) {
    fail(file, std::string("corrupt header: ") + e.what());
  }
  const char* data = bytes.data() + fixed + hlen;
  const std::size_t data_size = bytes.size() - fixed - hlen;
  auto impl = std::make_unique<Impl>();
  try {
    if (header.at("data_bytes").get<std::size_t>() != data_size)
      fail(file, "holds " + std::to_string(data_size) + " data bytes, the header says " +
                     std::to_string(header.at("data_bytes").get<std::size_t>()) + " (truncated?)");
    if (header.at("data_fnv64").get<std::uint64_t>() != fnv64(data, data_size)) fail(file, "checksum mismatch (corrupt file)");
    ModelConfig c;
    const auto& jc = header.at("config");
    c.use_interaction = jc.at("use_interaction");
    c.dim = jc.at("dim");
    c.heads = jc.at("heads");
    c.ffn_dim = jc.at("ffn_dim");
    c.hidden = jc.at("hidden");
    c.history = jc.at("history");
    c.waypoints = jc.at("waypoints");
    c.future = jc.at("future");
    impl->init(c, options);
    std::vector<std::pair<std::string, std::pair<std::vector<int64_t>, const float*>>> tensors;
    for (const auto& t : header.at("tensors")) {
      const auto shape = shape_of(t.at("shape"));
      std::size_t count = 1;
      for (auto d : shape) count *= static_cast<std::size_t>(d);
      const auto offset = t.at("offset").get<std::size_t>();
      if (offset + 4 * count > data_size) fail(file, "tensor \"" + t.at("name").get<std::string>() + "\" lies outside the file");
      tensors.push_back({t.at("name"), {shape, reinterpret_cast<const float*>(data + offset)}});
    }
    assign(impl->net, tensors, file);
  } catch (const nlohmann::json::exception& e) {
    fail(file, std::string("corrupt header: ") + e.what());
  }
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
      const std::vector<char> bytes = read_bytes(f);
      const auto shape = shape_of(e.at("shape"));
      std::size_t count = 1;
      for (auto d : shape) count *= static_cast<std::size_t>(d);
      if (bytes.size() != 4 * count)
        fail(f, "holds " + std::to_string(bytes.size()) + " bytes, expected " + std::to_string(4 * count) + " for shape " + shape_text(shape));
      t[e.at("name")] = from_floats(reinterpret_cast<const float*>(bytes.data()), shape);
    }
  } catch (const nlohmann::json::exception& e) {
    fail(manifest, std::string("unexpected manifest format: ") + e.what());
  }
  for (const char* need : {"ego_state", "neighbors_state", "ego_map", "neighbors_map", "plan", "prediction"})
    if (!t.count(need)) fail(manifest, std::string("the case has no tensor \"") + need + "\"");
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
