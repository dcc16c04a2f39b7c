#pragma once
// What every command shares: printing (text, or one JSON document on stdout with --json) and the
// configuration options (--config FILE, --set key.path=value) applied onto a parameter struct.

#include <CLI/CLI.hpp>
#include <cstdint>
#include <functional>
#include <optional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "interplay/sim/config.hpp"

namespace interplay::app {

/// Text or JSON: a command builds its result once and hands both renderings here.
class Output {
 public:
  bool json = false;
  /// Prints `doc` as JSON, or runs `text` (which prints with printf/cout).
  void emit(const nlohmann::json& doc, const std::function<void()>& text) const;
};

/// A scenario argument (or a list of them): a path that does not exist from the working directory
/// is looked up among the shipped data (paths.hpp), so `interplay run scenarios/merge.yaml` works
/// from any folder and from an installed copy.
CLI::Option* shipped_data(CLI::Option* option);

/// --config FILE and --set KEY=VALUE (repeatable), plus command-specific flag aliases of keys.
class ConfigOptions {
 public:
  /// Adds --config and --set to `cmd`.
  void add_to(CLI::App* cmd);
  /// A flag that is shorthand for `--set key=VALUE` (its value is checked by the schema).
  void alias(CLI::App* cmd, const std::string& flag, const std::string& key, const std::string& help);
  /// A boolean flag that is shorthand for `--set key=value`.
  void alias_flag(CLI::App* cmd, const std::string& flag, const std::string& key, const std::string& value,
                  const std::string& help);
  /// Applies, in order, the file, the aliases given and the --set assignments; every problem is a
  /// ConfigError naming the file/flag and the key.
  void apply(const sim::Schema& schema) const;
  bool has_file() const { return !file_.empty(); }
  /// For commands that take traffic values too (bench): apply() leaves the --set traffic.*
  /// assignments to the command, which gets them from traffic_sets() (traffic_sets.hpp).
  void take_traffic_sets();
  std::vector<std::string> traffic_sets() const;

 private:
  struct Alias {
    std::string flag, key, fixed;
    std::string value;
    CLI::Option* option = nullptr;
  };
  std::string file_;
  std::vector<std::string> sets_;
  std::vector<std::unique_ptr<Alias>> aliases_;
  bool take_traffic_ = false;
  CLI::Option* set_option_ = nullptr;
};

/// A YAML flow list of double-quoted strings, e.g. ["a.yaml", "b \"c\".yaml"], for a
/// `--set key=[...]` assignment built from arguments.
std::string yaml_flow_list(const std::vector<std::string>& items);

/// Writes `text` to `file` atomically (temporary file + rename), making its folder; throws naming
/// the file.
void write_file(const std::string& file, const std::string& text);

/// The largest seed any command takes: the configuration's seed is a number, exact up to 2^53,
/// so every command stops at the same 9e15 (`train --seed` and `run --seed` agree on a run).
inline constexpr std::uint64_t kMaxSeed = 9'000'000'000'000'000ull;

/// A decimal integer in [0, max] written as digits only (no sign, exponent, spaces or
/// overflow): the value, else nullopt.
std::optional<std::uint64_t> parse_exact_uint(const std::string& text, std::uint64_t max);

/// CLI11 check for a --seed: digits only, at most kMaxSeed ("-1" is an error, not 2^64 - 1).
CLI::Validator seed_validator();

}  // namespace interplay::app
