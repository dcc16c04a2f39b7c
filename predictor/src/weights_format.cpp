#include "interplay/predictor/weights_format.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>

#include "interplay/predictor/json_read.hpp"
#include "interplay/sim/hash.hpp"
#include "interplay/sim/observation.hpp"
#include "interplay/sim/prediction.hpp"

namespace interplay::predictor {

namespace {

constexpr char kMagic[8] = {'I', 'P', 'L', 'Y', 'P', 'R', 'E', 'D'};
constexpr std::size_t kFixed = sizeof kMagic + sizeof(std::uint32_t) + sizeof(std::uint64_t);
constexpr std::size_t kMaxTensors = 10000;
constexpr std::int64_t kMaxDim = std::int64_t{1} << 31;

[[noreturn]] void fail(const std::string& file, const std::string& what) { throw std::runtime_error(file + ": " + what); }

std::string shape_text(const std::vector<std::int64_t>& s) {
  std::ostringstream o;
  o << "[";
  for (std::size_t i = 0; i < s.size(); ++i) o << (i ? ", " : "") << s[i];
  o << "]";
  return o.str();
}

// An integer field, range-checked before it is used (JSON numbers may be negative, fractional or huge).
std::int64_t integer(const nlohmann::json& j, const char* key, std::int64_t lo, std::int64_t hi, const std::string& file,
                     const std::string& where) {
  const auto it = j.find(key);
  if (it == j.end()) fail(file, where + key + ": missing");
  if (!it->is_number_integer() || (it->is_number_unsigned() && it->get<std::uint64_t>() > static_cast<std::uint64_t>(hi)))
    fail(file, where + key + ": expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + it->dump());
  const std::int64_t v = it->get<std::int64_t>();
  if (v < lo || v > hi)
    fail(file, where + key + ": expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + it->dump());
  return v;
}

std::string text(const nlohmann::json& j, const char* key, const std::string& file, const std::string& where) {
  const auto it = j.find(key);
  if (it == j.end() || !it->is_string()) fail(file, where + key + ": expected a string");
  return it->get<std::string>();
}

// A shape whose element count fits in `max_count` (checked factor by factor: no overflow).
std::pair<std::vector<std::int64_t>, std::size_t> checked_shape(const nlohmann::json& j, std::size_t max_count,
                                                               const std::string& file, const std::string& where) {
  const auto it = j.find("shape");
  if (it == j.end() || !it->is_array() || it->size() > 8) fail(file, where + "shape: expected a list of at most 8 sizes");
  std::vector<std::int64_t> shape;
  std::size_t count = 1;
  for (const auto& d : *it) {
    if (!d.is_number_integer() || d.get<std::int64_t>() < 1 || d.get<std::int64_t>() > kMaxDim)
      fail(file, where + "shape: expected sizes >= 1, got " + it->dump());
    const auto n = static_cast<std::size_t>(d.get<std::int64_t>());
    if (count > max_count / n) fail(file, where + "shape " + it->dump() + " holds more values than the file's data");
    count *= n;
    shape.push_back(d.get<std::int64_t>());
  }
  return {shape, count};
}

// Tensors back to back from offset 0, in the given order, covering the data exactly.
void check_back_to_back(const std::vector<TensorSpan>& ts, std::size_t data_size, const std::string& file) {
  std::size_t at = 0;
  std::set<std::string> names;
  for (const TensorSpan& t : ts) {
    if (!names.insert(t.name).second) fail(file, "tensor \"" + t.name + "\" is listed twice");
    if (t.offset != at)
      fail(file, "tensor \"" + t.name + "\" starts at data byte " + std::to_string(t.offset) + ": expected " + std::to_string(at) +
                     " (tensors back to back, in order)");
    if (t.count > (data_size - at) / 4) fail(file, "tensor \"" + t.name + "\" " + shape_text(t.shape) + " runs past the end of the data");
    at += 4 * t.count;
  }
  if (at != data_size)
    fail(file, "the tensors cover " + std::to_string(at) + " of the " + std::to_string(data_size) + " data bytes (truncated or padded?)");
}

WeightsConfig read_config(const nlohmann::json& jc, const std::string& file) {
  if (!jc.is_object()) fail(file, "header config: expected an object");
  WeightsConfig c;
  const auto ui = jc.find("use_interaction");
  if (ui == jc.end() || !ui->is_boolean()) fail(file, "header config.use_interaction: expected true or false");
  c.use_interaction = ui->get<bool>();
  // Sizes interplay builds: the observation's are fixed by the simulator, the network's bounded so
  // that a header cannot ask for an enormous model before its tensors are checked.
  const std::string w = "header config.";
  c.dim = integer(jc, "dim", 8, 1024, file, w);
  c.heads = integer(jc, "heads", 1, 64, file, w);
  if (c.dim % c.heads != 0) fail(file, w + "heads: " + std::to_string(c.heads) + " does not divide dim " + std::to_string(c.dim));
  c.ffn_dim = integer(jc, "ffn_dim", 1, 8192, file, w);
  c.hidden = integer(jc, "hidden", 1, 4096, file, w);
  c.history = integer(jc, "history", sim::Observation::kHistory, sim::Observation::kHistory, file, w);
  c.waypoints = integer(jc, "waypoints", sim::Observation::kWaypoints, sim::Observation::kWaypoints, file, w);
  c.future = integer(jc, "future", sim::Prediction::kSteps, sim::Prediction::kSteps, file, w);
  return c;
}

template <class T>
T read_le(std::string_view bytes, std::size_t at) {
  T v{};
  std::memcpy(&v, bytes.data() + at, sizeof v);
  return v;
}

}  // namespace

WeightsLayout parse_ipred(std::string_view bytes, const std::string& file) {
  if (bytes.size() < kFixed || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    fail(file, "not an interplay predictor checkpoint (bad magic)");
  const auto version = read_le<std::uint32_t>(bytes, sizeof kMagic);
  const auto hlen = read_le<std::uint64_t>(bytes, sizeof kMagic + sizeof version);
  if (version != 1 && version != kIpredVersion)
    fail(file, "checkpoint format version " + std::to_string(version) + ", this build reads versions 1 and " + std::to_string(kIpredVersion));
  const std::size_t sum_bytes = version >= 2 ? sizeof(std::uint64_t) : 0;
  if (hlen > bytes.size() - kFixed || sum_bytes > bytes.size() - kFixed - hlen)
    fail(file, "truncated header (it says " + std::to_string(hlen) + " bytes, the file has " + std::to_string(bytes.size()) + ")");
  if (version >= 2 && read_le<std::uint64_t>(bytes, kFixed + hlen) != sim::fnv1a64(bytes.data(), kFixed + hlen))
    fail(file, "header checksum mismatch at byte " + std::to_string(kFixed + hlen) + " (corrupt or edited header)");
  WeightsLayout w;
  w.data_begin = kFixed + hlen + sum_bytes;
  w.data_size = bytes.size() - w.data_begin;
  const nlohmann::json header = parse_json_strict(std::string(bytes.substr(kFixed, hlen)), file + ": header");
  if (!header.is_object()) fail(file, "header: expected a JSON object");
  const auto data_bytes = header.find("data_bytes");
  if (data_bytes == header.end() || !data_bytes->is_number_unsigned() || data_bytes->get<std::uint64_t>() != w.data_size)
    fail(file, "holds " + std::to_string(w.data_size) + " data bytes, the header says " +
                   (data_bytes == header.end() ? std::string("nothing") : data_bytes->dump()) + " (truncated?)");
  const auto sum = header.find("data_fnv64");
  if (sum == header.end() || !sum->is_number_unsigned() ||
      sum->get<std::uint64_t>() != sim::fnv1a64(bytes.data() + w.data_begin, w.data_size))
    fail(file, "data checksum mismatch (corrupt file)");
  const auto config = header.find("config");
  if (config == header.end()) fail(file, "header: config missing");
  w.config = read_config(*config, file);
  const auto tensors = header.find("tensors");
  if (tensors == header.end() || !tensors->is_array() || tensors->size() > kMaxTensors)
    fail(file, "header tensors: expected a list of at most " + std::to_string(kMaxTensors));
  for (std::size_t k = 0; k < tensors->size(); ++k) {
    const nlohmann::json& t = (*tensors)[k];
    const std::string where = "header tensors[" + std::to_string(k) + "].";
    if (!t.is_object()) fail(file, where.substr(0, where.size() - 1) + ": expected an object");
    TensorSpan s;
    s.name = text(t, "name", file, where);
    std::tie(s.shape, s.count) = checked_shape(t, w.data_size / 4, file, where);
    s.offset = static_cast<std::size_t>(integer(t, "offset", 0, std::numeric_limits<std::int64_t>::max(), file, where));
    w.tensors.push_back(std::move(s));
  }
  // `save` writes the tensors sorted by name, back to back: anything else is an edited header.
  for (std::size_t k = 1; k < w.tensors.size(); ++k)
    if (!(w.tensors[k - 1].name < w.tensors[k].name))
      fail(file, "header tensors are not in the order interplay writes them (\"" + w.tensors[k - 1].name + "\" before \"" +
                     w.tensors[k].name + "\"): edited header?");
  check_back_to_back(w.tensors, w.data_size, file);
  return w;
}

std::string encode_ipred(const WeightsConfig& c, const std::vector<TensorSpan>& tensors, std::string_view data) {
  std::vector<const TensorSpan*> sorted;
  for (const TensorSpan& t : tensors) sorted.push_back(&t);
  std::sort(sorted.begin(), sorted.end(), [](const TensorSpan* a, const TensorSpan* b) { return a->name < b->name; });
  nlohmann::json header;
  header["config"] = {{"use_interaction", c.use_interaction}, {"dim", c.dim}, {"heads", c.heads}, {"ffn_dim", c.ffn_dim},
                      {"hidden", c.hidden}, {"history", c.history}, {"waypoints", c.waypoints}, {"future", c.future}};
  nlohmann::json index = nlohmann::json::array();
  std::size_t at = 0;
  for (const TensorSpan* t : sorted) {
    index.push_back({{"name", t->name}, {"shape", t->shape}, {"offset", at}});
    at += 4 * t->count;
  }
  if (at != data.size()) throw std::logic_error("encode_ipred: the tensors do not cover the data");
  header["tensors"] = index;
  header["data_bytes"] = data.size();
  header["data_fnv64"] = sim::fnv1a64(data.data(), data.size());
  const std::string h = header.dump();
  std::string out(kMagic, sizeof kMagic);
  const std::uint32_t version = kIpredVersion;
  const std::uint64_t hlen = h.size();
  out.append(reinterpret_cast<const char*>(&version), sizeof version);
  out.append(reinterpret_cast<const char*>(&hlen), sizeof hlen);
  out += h;
  const std::uint64_t hsum = sim::fnv1a64(out.data(), out.size());
  out.append(reinterpret_cast<const char*>(&hsum), sizeof hsum);
  out.append(data);
  return out;
}

WeightsLayout parse_reference_index(const std::string& json_text, const std::string& index_file, std::string_view bin,
                                    const std::string& bin_file) {
  const nlohmann::json j = parse_json_strict(json_text, index_file);
  if (!j.is_object()) fail(index_file, "expected a JSON object");
  if (text(j, "dtype", index_file, "") != "float32" || text(j, "byte_order", index_file, "") != "little")
    fail(index_file, "expected little-endian float32 weights");
  WeightsLayout w;
  w.data_size = bin.size();
  const std::int64_t total = integer(j, "total_bytes", 0, std::numeric_limits<std::int64_t>::max(), index_file, "");
  if (static_cast<std::uint64_t>(total) != bin.size())
    fail(bin_file, "holds " + std::to_string(bin.size()) + " bytes, the index says " + std::to_string(total) + " (truncated?)");
  const auto tensors = j.find("tensors");
  if (tensors == j.end() || !tensors->is_array() || tensors->size() > kMaxTensors)
    fail(index_file, "tensors: expected a list of at most " + std::to_string(kMaxTensors));
  if (j.contains("num_tensors") &&
      integer(j, "num_tensors", 0, static_cast<std::int64_t>(kMaxTensors), index_file, "") != static_cast<std::int64_t>(tensors->size()))
    fail(index_file, "num_tensors: " + j["num_tensors"].dump() + " but " + std::to_string(tensors->size()) + " tensors are listed");
  bool has_plan_input = false;
  for (std::size_t k = 0; k < tensors->size(); ++k) {
    const nlohmann::json& t = (*tensors)[k];
    const std::string where = "tensors[" + std::to_string(k) + "].";
    if (!t.is_object()) fail(index_file, where.substr(0, where.size() - 1) + ": expected an object");
    TensorSpan s;
    s.name = text(t, "name", index_file, where);
    std::tie(s.shape, s.count) = checked_shape(t, bin.size() / 4, index_file, where);
    s.offset = static_cast<std::size_t>(integer(t, "offset", 0, std::numeric_limits<std::int64_t>::max(), index_file, where));
    const std::int64_t nbytes = integer(t, "nbytes", 0, std::numeric_limits<std::int64_t>::max(), index_file, where);
    if (static_cast<std::uint64_t>(nbytes) != 4 * s.count)
      fail(index_file, where + "nbytes: " + std::to_string(nbytes) + " for shape " + shape_text(s.shape) + ", expected " + std::to_string(4 * s.count));
    const auto expected = t.find("sum");
    if (expected == t.end() || !expected->is_number()) fail(index_file, where + "sum: expected a number");
    has_plan_input |= s.name == "decoder.plan_input.weight";
    w.tensors.push_back(std::move(s));
  }
  // "tensors concatenated in state_dict order, no padding": offsets are checked before any read.
  check_back_to_back(w.tensors, bin.size(), index_file);
  for (std::size_t k = 0; k < w.tensors.size(); ++k) {
    // The index's float64 sum is a cheap check that the bytes are the ones exported.
    const std::vector<float> v = tensor_values(bin, w.tensors[k], bin_file);
    double sum = 0.0;
    for (float x : v) sum += x;
    const double expected = (*tensors)[k]["sum"].get<double>();
    if (!(std::abs(sum - expected) <= 1e-6 * std::max(1.0, std::abs(expected)) + 1e-5))
      fail(bin_file, "tensor \"" + w.tensors[k].name + "\" (bytes " + std::to_string(w.tensors[k].offset) +
                         "..) does not match its checksum (corrupt file?)");
  }
  w.config.use_interaction = has_plan_input;
  return w;
}

std::vector<float> tensor_values(std::string_view data, const TensorSpan& t, const std::string& file) {
  if (t.offset > data.size() || t.count > (data.size() - t.offset) / 4) fail(file, "tensor \"" + t.name + "\" lies outside the data");
  std::vector<float> v(t.count);
  if (t.count) std::memcpy(v.data(), data.data() + t.offset, 4 * t.count);
  for (float x : v)
    if (!std::isfinite(x)) fail(file, "tensor \"" + t.name + "\" holds a value that is not finite (NaN or infinite)");
  return v;
}

}  // namespace interplay::predictor
