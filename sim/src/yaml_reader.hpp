#pragma once
// Private to sim/ (the scenario loader and config.cpp; yaml-cpp stays out of the public headers):
// a yaml-cpp node with its key path and file: typed reads that fail with file, line, key and the
// expectation, and a finish() that rejects keys nobody read (so typos are errors, not defaults).

#include <yaml-cpp/yaml.h>

#include <memory>
#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "interplay/sim/config_error.hpp"
#include "interplay/sim/distribution.hpp"
#include "interplay/sim/geometry.hpp"

namespace interplay::sim {

class YamlReader {
 public:
  YamlReader(YAML::Node node, std::string path, std::shared_ptr<const std::string> file);

  /// Parses text; a syntax error becomes a ConfigError at its line.
  static YamlReader parse(const std::string& text, const std::string& file_label);
  /// The same, but an empty document is allowed (defined() is then false).
  static YamlReader parse_allow_empty(const std::string& text, const std::string& file_label);
  /// One value given on the command line (e.g. `--set key=VALUE`): errors name `origin` and `key_path`.
  static YamlReader parse_value(const std::string& text, const std::string& origin, const std::string& key_path);
  bool defined() const { return node_.IsDefined() && !node_.IsNull(); }

  SourceRef where() const;
  SourceRef where(const std::string& key) const;
  [[noreturn]] void fail(const std::string& message) const;
  /// A map key as text; a key that is a map or a list is a ConfigError at its line.
  std::string scalar_key(const YAML::Node& key) const;
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;

  bool is_map() const { return node_.IsMap(); }
  bool is_sequence() const { return node_.IsSequence(); }
  bool is_scalar() const { return node_.IsScalar(); }
  void expect_map() const;

  bool has(const std::string& key) const;
  YamlReader child(const std::string& key) const;
  std::optional<YamlReader> optional_child(const std::string& key) const;
  std::vector<YamlReader> items() const;  ///< a sequence's elements
  std::vector<YamlReader> list(const std::string& key) const;
  std::vector<std::string> keys() const;
  /// A map's keys in file order with their lines (duplicates included).
  std::vector<std::pair<std::string, int>> keys_with_lines() const;

  // Scalars of this node.
  double as_number(double lo, double hi) const;
  int as_integer(int lo, int hi) const;
  std::string as_string() const;
  bool as_bool() const;
  std::uint64_t as_unsigned(double lo, double hi) const;
  /// a number, {uniform: [lo, hi]} or {normal: {mean, std, min, max}}
  Distribution as_distribution(double lo, double hi) const;

  // Keyed scalars: required, or defaulted when absent.
  double number(const std::string& key, double lo, double hi) const;
  double number(const std::string& key, double lo, double hi, double fallback) const;
  int integer(const std::string& key, int lo, int hi) const;
  int integer(const std::string& key, int lo, int hi, int fallback) const;
  std::string string(const std::string& key) const;
  std::string string(const std::string& key, const std::string& fallback) const;
  bool boolean(const std::string& key, bool fallback) const;
  /// {x: .., y: ..}
  Vec2 point(const std::string& key, double limit) const;
  /// a number or [lo, hi] (lo <= hi), each within [lo_bound, hi_bound]
  std::pair<double, double> range(const std::string& key, double lo_bound, double hi_bound,
                                  std::pair<double, double> fallback) const;
  /// a number, {uniform: [lo, hi]} or {normal: {mean, std, min, max}}
  Distribution distribution(const std::string& key, double lo, double hi) const;

  /// Every key of this map must have been read, and none may appear twice.
  void finish() const;

 private:
  std::string key_path(const std::string& key) const;
  std::string describe_value() const;

  YAML::Node node_;
  std::string path_;
  std::shared_ptr<const std::string> file_;
  mutable std::set<std::string> used_;
};

}  // namespace interplay::sim
