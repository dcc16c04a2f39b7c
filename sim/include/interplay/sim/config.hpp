#pragma once
// One configuration system for every parameter struct. A struct lists each of its keys once, in
// visit(), with name, range, unit and doc (its default is the member initialiser); describe() turns
// that list into a Schema of pointers into one instance, and everything else works on the schema:
// loading YAML (all errors at once), `--set key.path=value`, YAML and JSON dumps, the reference
// table in docs/. The visitor a struct's visit() receives offers:
//
//   field(key, double&, lo, hi, unit, doc)      field(key, int&, lo, hi, unit, doc)
//   field(key, std::uint64_t&, lo, hi, doc)     field(key, bool&, doc)
//   field(key, Distribution&, lo, hi, unit, doc)
//   list(key, std::vector<double>&, lo, hi, unit, doc)   list(key, std::vector<std::string>&, doc)
//   choice(key, Enum&, {{"name", Enum::kX}, ...}, doc)
//   section(key, Struct&, doc)

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "interplay/sim/config_error.hpp"
#include "interplay/sim/distribution.hpp"

namespace interplay::sim {

/// One key of a schema, pointing into the described instance.
struct ParamInfo {
  enum class Kind { kNumber, kInteger, kUnsigned, kBool, kDistribution, kNumberList, kIntegerList, kStringList, kChoice, kString };
  std::string path;  ///< "planner.cost.weights.speed"
  Kind kind = Kind::kNumber;
  double lo = 0.0, hi = 0.0;  ///< allowed range (numbers, integers, distributions, list elements)
  std::string unit, doc;
  void* target = nullptr;     ///< double*, int*, std::uint64_t*, bool*, Distribution*, std::vector<double>*, std::vector<std::string>*
  std::vector<std::string> choices;              ///< kChoice: the names, in enum order of `choice_values`
  std::function<int()> get_choice;               ///< kChoice: index into `choices` of the current value
  std::function<void(int)> set_choice;
};

/// A section heading with its doc (for dumps and the reference table).
struct SectionInfo {
  std::string path;
  std::string doc;
};

/// Every key of one instance, in visit() order.
class Schema {
 public:
  std::vector<ParamInfo> params;
  std::vector<SectionInfo> sections;
  const ParamInfo* find(const std::string& path) const;
};

namespace detail {

struct SchemaBuilder {
  Schema& schema;
  std::string prefix;

  std::string path(const char* key) const { return prefix.empty() ? std::string(key) : prefix + "." + key; }
  void add(const char* key, ParamInfo::Kind kind, void* target, double lo, double hi, const char* unit, const char* doc) {
    ParamInfo p;
    p.path = path(key);
    p.kind = kind;
    p.target = target;
    p.lo = lo;
    p.hi = hi;
    // Built, then moved in: GCC 12 warns falsely (-Wrestrict, its bug 105329) when a string is
    // assigned from a literal here.
    p.unit = std::string(unit ? unit : "");
    p.doc = std::string(doc ? doc : "");
    schema.params.push_back(std::move(p));
  }
  void field(const char* key, double& v, double lo, double hi, const char* unit, const char* doc) {
    add(key, ParamInfo::Kind::kNumber, &v, lo, hi, unit, doc);
  }
  void field(const char* key, int& v, int lo, int hi, const char* unit, const char* doc) {
    add(key, ParamInfo::Kind::kInteger, &v, lo, hi, unit, doc);
  }
  void field(const char* key, std::uint64_t& v, double lo, double hi, const char* doc) {
    add(key, ParamInfo::Kind::kUnsigned, &v, lo, hi, "", doc);
  }
  void field(const char* key, bool& v, const char* doc) { add(key, ParamInfo::Kind::kBool, &v, 0, 1, "", doc); }
  void field(const char* key, Distribution& v, double lo, double hi, const char* unit, const char* doc) {
    add(key, ParamInfo::Kind::kDistribution, &v, lo, hi, unit, doc);
  }
  void list(const char* key, std::vector<double>& v, double lo, double hi, const char* unit, const char* doc) {
    add(key, ParamInfo::Kind::kNumberList, &v, lo, hi, unit, doc);
  }
  void list(const char* key, std::vector<int>& v, int lo, int hi, const char* unit, const char* doc) {
    add(key, ParamInfo::Kind::kIntegerList, &v, lo, hi, unit, doc);
  }
  void field(const char* key, std::string& v, const char* doc) { add(key, ParamInfo::Kind::kString, &v, 0, 0, "", doc); }
  void list(const char* key, std::vector<std::string>& v, const char* doc) {
    add(key, ParamInfo::Kind::kStringList, &v, 0, 0, "", doc);
  }
  template <class E>
  void choice(const char* key, E& v, std::vector<std::pair<const char*, E>> options, const char* doc) {
    ParamInfo p;
    p.path = path(key);
    p.kind = ParamInfo::Kind::kChoice;
    p.doc = doc ? doc : "";
    for (const auto& o : options) p.choices.push_back(o.first);
    p.get_choice = [&v, options] {
      for (std::size_t i = 0; i < options.size(); ++i)
        if (options[i].second == v) return static_cast<int>(i);
      return 0;
    };
    p.set_choice = [&v, options](int i) { v = options[static_cast<std::size_t>(i)].second; };
    schema.params.push_back(std::move(p));
  }
  template <class S>
  void section(const char* key, S& s, const char* doc) {
    schema.sections.push_back({path(key), doc ? doc : ""});
    SchemaBuilder sub{schema, path(key)};
    s.visit(sub);
  }
};

}  // namespace detail

/// The schema of `s` (pointers into it: keep `s` alive and in place while the schema is used).
template <class S>
Schema describe(S& s) {
  Schema out;
  detail::SchemaBuilder b{out, ""};
  s.visit(b);
  return out;
}

/// The text of an input file; one that cannot be read is a ConfigError naming the file, why, and
/// `role` ("the scenario file").
std::string read_input_file(const std::filesystem::path& file, const std::string& role);

/// Applies a YAML file's keys (every key optional; absent keys keep their values). Unknown keys,
/// wrong types and out-of-range values are all reported at once: one ConfigError whose what() has
/// one line per problem, each "FILE:LINE: KEY.PATH: expected ...". Duplicate keys are errors.
void load_yaml_file(const Schema& schema, const std::filesystem::path& file);
/// The same from text; `label` names the source in messages.
void load_yaml_text(const Schema& schema, const std::string& text, const std::string& label);

/// `key.path=value` (value in YAML syntax: 3, true, [1, 2], {uniform: [1, 2]}, ballistic); errors
/// name `origin` (e.g. "--set") and the key, and list the known keys' nearest names.
void apply_assignment(const Schema& schema, const std::string& assignment, const std::string& origin = "--set");

/// The values as YAML (nested like the keys), with `# unit: doc` comments when `docs`.
std::string dump_yaml(const Schema& schema, bool docs);
/// The values as one JSON object (nested like the keys).
std::string to_json_text(const Schema& schema);
/// Reads values from to_json_text's output; keys absent from `json` keep their values (older
/// files), unknown keys are errors naming `label`.
void from_json_text(const Schema& schema, const std::string& json, const std::string& label);
/// A Markdown table of every key: key, default (the current value), range, unit, doc.
std::string markdown_table(const Schema& schema);

}  // namespace interplay::sim
