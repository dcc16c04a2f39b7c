#include "interplay/learn/run_state.hpp"

#include <nlohmann/json.hpp>

#include <stdexcept>

#include "interplay/predictor/json_read.hpp"
#include "interplay/sim/config.hpp"
#include "interplay/sim/config_error.hpp"

namespace interplay::learn {

namespace {

constexpr const char* kTrainFormat = "interplay-train-1";
constexpr const char* kRlTrainFormat = "interplay-train-rl-1";
constexpr std::size_t kRecentWindow = 60;

// Reads a state file's fields with `key` naming the one being read, for messages.
template <class F>
void read_fields(const std::string& text, const std::string& file, F&& body) {
  const nlohmann::json s = predictor::parse_json_strict(text, file);
  std::string key;
  try {
    if (!s.is_object()) throw std::runtime_error("expected a JSON object");
    body(s, key);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(file + ": " + (key.empty() ? "" : key + ": ") + predictor::json_error_text(e));
  } catch (const sim::ConfigError&) {
    throw;  // the configuration names its own keys
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(file + ": " + (key.empty() ? "" : key + ": ") + e.what());
  }
}

// An integer in [lo, hi]: nlohmann's get<> would wrap negative or oversized values silently.
std::int64_t integer(const nlohmann::json& j, std::int64_t lo, std::int64_t hi) {
  const bool fits = j.is_number_integer() && !(j.is_number_unsigned() && j.get<std::uint64_t>() > static_cast<std::uint64_t>(hi));
  if (!fits || j.get<std::int64_t>() < lo || j.get<std::int64_t>() > hi)
    throw std::runtime_error("expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + j.dump());
  return j.get<std::int64_t>();
}
constexpr std::int64_t kMaxCount = std::int64_t{1} << 53;

std::vector<int> read_recent(const nlohmann::json& s, int next_episode) {
  const nlohmann::json& list = s.at("recent");
  if (!list.is_array()) throw std::runtime_error("expected a list of outcomes");
  std::vector<int> recent;
  for (const auto& x : list) recent.push_back(static_cast<int>(integer(x, 0, 1)));
  if (recent.size() > kRecentWindow || static_cast<int>(recent.size()) > next_episode)
    throw std::runtime_error("expected at most 60 and at most next_episode outcomes, got " + std::to_string(recent.size()));
  return recent;
}

std::map<std::string, std::uintmax_t> read_bytes(const nlohmann::json& s, std::initializer_list<const char*> files, std::string& key) {
  std::map<std::string, std::uintmax_t> out;
  for (const char* f : files) {
    key = std::string("bytes.") + f;
    out[f] = static_cast<std::uintmax_t>(integer(s.at("bytes").at(f), 0, kMaxCount));
  }
  return out;
}

}  // namespace

std::string train_state_text(const TrainState& st) {
  nlohmann::json s;
  s["format"] = kTrainFormat;
  TrainConfig c = st.config;
  s["config"] = nlohmann::json::parse(sim::to_json_text(sim::describe(c)));
  s["next_episode"] = st.next_episode;
  s["sample_rng"] = st.sample_rng;
  s["recent"] = st.recent;
  s["buffer_records"] = st.buffer_records;
  for (const auto& [f, n] : st.bytes) s["bytes"][f] = n;
  return s.dump(2) + "\n";
}

TrainState parse_train_state(const std::string& text, const std::string& file) {
  TrainState st;
  read_fields(text, file, [&](const nlohmann::json& s, std::string& key) {
    key = "format";
    if (s.at("format") != kTrainFormat) throw std::runtime_error("expected \"" + std::string(kTrainFormat) + "\" (not a training checkpoint)");
    key = "config";
    st.config.threads = 1;  // runs from before the key trained on one thread
    sim::from_json_text(sim::describe(st.config), s.at("config").dump(), file + " (config)");
    key = "next_episode";
    st.next_episode = static_cast<int>(integer(s.at("next_episode"), 0, st.config.episodes));
    key = "sample_rng";
    const nlohmann::json& rng = s.at("sample_rng");
    if (!rng.is_array() || rng.size() != 4) throw std::runtime_error("expected four state words");
    for (std::size_t i = 0; i < 4; ++i) {
      if (!rng[i].is_number_unsigned()) throw std::runtime_error("expected unsigned 64-bit state words, got " + rng[i].dump());
      st.sample_rng[i] = rng[i].get<std::uint64_t>();
    }
    if ((st.sample_rng[0] | st.sample_rng[1] | st.sample_rng[2] | st.sample_rng[3]) == 0) throw std::runtime_error("an all-zero state");
    key = "recent";
    st.recent = read_recent(s, st.next_episode);
    key = "buffer_records";
    // One record per episode; with counterfactual data, its branches after it (at most one set per
    // planning cycle, and an episode has fewer than 100000 steps).
    const long long per_episode = 1 + static_cast<long long>(st.config.counterfactual_branches) * 100000;
    st.buffer_records = static_cast<std::size_t>(integer(s.at("buffer_records"), 0, st.next_episode * per_episode));
    st.bytes = read_bytes(s, {"predictor_log.csv", "planner_log.csv", "buffer.bin"}, key);
    key.clear();
  });
  return st;
}

std::string rl_train_state_text(const RlTrainState& st) {
  nlohmann::json s;
  s["format"] = kRlTrainFormat;
  RlTrainConfig c = st.config;
  s["config"] = nlohmann::json::parse(sim::to_json_text(sim::describe(c)));
  s["next_episode"] = st.next_episode;
  s["sim_steps"] = st.sim_steps;
  s["recent"] = st.recent;
  for (const auto& [f, n] : st.bytes) s["bytes"][f] = n;
  return s.dump(2) + "\n";
}

RlTrainState parse_rl_train_state(const std::string& text, const std::string& file) {
  RlTrainState st;
  read_fields(text, file, [&](const nlohmann::json& s, std::string& key) {
    key = "format";
    if (s.at("format") != kRlTrainFormat) throw std::runtime_error("expected \"" + std::string(kRlTrainFormat) + "\" (not a train-rl checkpoint)");
    key = "config";
    sim::from_json_text(sim::describe(st.config), s.at("config").dump(), file + " (config)");
    key = "next_episode";
    st.next_episode = static_cast<int>(integer(s.at("next_episode"), 0, 100'000'000));
    key = "sim_steps";
    st.sim_steps = static_cast<long>(integer(s.at("sim_steps"), 0, kMaxCount));
    key = "recent";
    st.recent = read_recent(s, st.next_episode);
    st.bytes = read_bytes(s, {"planner_log.csv", "rl_log.csv"}, key);
    key.clear();
  });
  return st;
}

}  // namespace interplay::learn
