#include "interplay/sim/config_error.hpp"
#include "interplay/sim/files.hpp"
#include "core/output.hpp"
#include "traffic/traffic_sets.hpp"


#include <charconv>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <stdexcept>

#include "core/paths.hpp"

namespace interplay::app {

CLI::Option* shipped_data(CLI::Option* option) {
  return option->transform([](std::string path) { return data_file(path).string(); }, "", "shipped data");
}

void Output::emit(const nlohmann::json& doc, const std::function<void()>& text) const {
  // Always valid UTF-8: a byte that is not (a file name given on the command line, say) becomes U+FFFD.
  if (json) std::cout << doc.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
  else text();
}


void ConfigOptions::add_to(CLI::App* cmd) {
  cmd->add_option("--config", file_, "YAML file of configuration keys (interplay config --dump lists them)");
  set_option_ = cmd->add_option("--set", sets_, "KEY.PATH=VALUE, applied after --config and the flags (repeatable)")
                    ->allow_extra_args(false);  // one KEY=VALUE per --set: what follows may be the scenario file
}

void ConfigOptions::take_traffic_sets() {
  take_traffic_ = true;
  if (set_option_)
    set_option_->description("KEY.PATH=VALUE, applied after --config and the flags (repeatable); traffic.driver.KEY=VALUE or "
                             "traffic.vehicle.KEY=VALUE: a traffic value for every scenario and its flows, after the files "
                             "(interplay validate SCENARIO --params lists them)");
}

void ConfigOptions::alias(CLI::App* cmd, const std::string& flag, const std::string& key, const std::string& help) {
  auto a = std::make_unique<Alias>();
  a->flag = flag;
  a->key = key;
  a->option = cmd->add_option(flag, a->value, help + " (= --set " + key + "=VALUE)");
  aliases_.push_back(std::move(a));
}

void ConfigOptions::alias_flag(CLI::App* cmd, const std::string& flag, const std::string& key, const std::string& value,
                               const std::string& help) {
  auto a = std::make_unique<Alias>();
  a->flag = flag;
  a->key = key;
  a->fixed = value;
  a->option = cmd->add_flag(flag)->description(help + " (= --set " + key + "=" + value + ")");
  aliases_.push_back(std::move(a));
}

void ConfigOptions::apply(const sim::Schema& schema) const {
  if (!file_.empty()) sim::load_yaml_file(schema, file_);
  for (const auto& a : aliases_)
    if (a->option->count() > 0) sim::apply_assignment(schema, a->key + "=" + (a->fixed.empty() ? a->value : a->fixed), a->flag);
  for (const auto& s : sets_) {
    if (is_traffic_assignment(s)) {
      if (take_traffic_) continue;  // the command's own (traffic_sets())
      throw sim::ConfigError({"--set", 0, s.substr(0, s.find('='))},
                             "this command takes no traffic values (bench and calibrate do; or write it in the scenario file's traffic section)");
    }
    sim::apply_assignment(schema, s, "--set");
  }
}

std::vector<std::string> ConfigOptions::traffic_sets() const {
  std::vector<std::string> out;
  if (take_traffic_)
    for (const auto& s : sets_)
      if (is_traffic_assignment(s)) out.push_back(s);
  return out;
}

void write_file(const std::string& file, const std::string& text) {
  if (const auto parent = std::filesystem::path(file).parent_path(); !parent.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(parent, ec);
    if (ec) throw std::runtime_error(parent.string() + ": cannot create the folder: " + ec.message());
  }
  sim::write_file_atomic(file, text);
}

std::optional<std::uint64_t> parse_exact_uint(const std::string& text, std::uint64_t max) {
  if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos) return std::nullopt;
  std::uint64_t v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || v > max) return std::nullopt;
  return v;
}

CLI::Validator seed_validator() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        if (parse_exact_uint(s, kMaxSeed)) return {};
        return "expected a seed: an integer in [0, " + std::to_string(kMaxSeed) + "], got \"" + s + "\"";
      },
      "SEED", "seed");
}

std::string yaml_flow_list(const std::vector<std::string>& items) {
  std::string o = "[";
  for (const auto& s : items) {
    o += o.size() > 1 ? ", \"" : "\"";
    for (char ch : s) o += (ch == '"' || ch == '\\') ? std::string("\\") + ch : std::string(1, ch);
    o += "\"";
  }
  return o + "]";
}

}  // namespace interplay::app
