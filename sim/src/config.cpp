#include "interplay/sim/files.hpp"
#include "interplay/sim/config.hpp"

#include <algorithm>
#include <charconv>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "config_yaml.hpp"

namespace interplay::sim {

const ParamInfo* Schema::find(const std::string& path) const {
  for (const ParamInfo& p : params)
    if (p.path == path) return &p;
  return nullptr;
}

namespace {

std::string number_text(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);  // shortest text that reads back the same double
  return std::string(buf, r.ptr);
}

std::string range_text(double lo, double hi) {
  std::string o = "[";  // appended, not "[" + s: GCC 12 warns falsely (-Wrestrict) on that
  o += number_text(lo);
  o += ", ";
  o += number_text(hi);
  o += "]";
  return o;
}

std::string quoted(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    if (c == '\n') {
      o += "\\n";
      continue;
    }
    o += c;
  }
  return o + "\"";
}

std::string last_component(const std::string& path) {
  const auto dot = path.rfind('.');
  return dot == std::string::npos ? path : path.substr(dot + 1);
}

std::string parent_of(const std::string& path) {
  const auto dot = path.rfind('.');
  return dot == std::string::npos ? std::string() : path.substr(0, dot);
}

bool is_section(const Schema& s, const std::string& path) {
  return std::any_of(s.sections.begin(), s.sections.end(), [&](const SectionInfo& x) { return x.path == path; });
}

// The value of a parameter in YAML flow syntax (also valid JSON for everything but choices and
// string lists, which the JSON writer quotes itself).
std::string value_text(const ParamInfo& p, bool json) {
  switch (p.kind) {
    case ParamInfo::Kind::kNumber: return number_text(*static_cast<const double*>(p.target));
    case ParamInfo::Kind::kInteger: return std::to_string(*static_cast<const int*>(p.target));
    case ParamInfo::Kind::kUnsigned: return std::to_string(*static_cast<const std::uint64_t*>(p.target));
    case ParamInfo::Kind::kBool: return *static_cast<const bool*>(p.target) ? "true" : "false";
    case ParamInfo::Kind::kDistribution: {
      const auto& d = *static_cast<const Distribution*>(p.target);
      switch (d.kind) {
        case Distribution::Kind::kConstant: return number_text(d.a);
        case Distribution::Kind::kUniform:
          return json ? "{\"uniform\": [" + number_text(d.a) + ", " + number_text(d.b) + "]}"
                      : "{uniform: [" + number_text(d.a) + ", " + number_text(d.b) + "]}";
        case Distribution::Kind::kNormal:
          return json ? "{\"normal\": {\"mean\": " + number_text(d.a) + ", \"std\": " + number_text(d.b) +
                            ", \"min\": " + number_text(d.min) + ", \"max\": " + number_text(d.max) + "}}"
                      : "{normal: {mean: " + number_text(d.a) + ", std: " + number_text(d.b) + ", min: " + number_text(d.min) +
                            ", max: " + number_text(d.max) + "}}";
      }
      return "";
    }
    case ParamInfo::Kind::kNumberList: {
      std::string o = "[";
      for (double v : *static_cast<const std::vector<double>*>(p.target)) o += (o.size() > 1 ? ", " : "") + number_text(v);
      return o + "]";
    }
    case ParamInfo::Kind::kIntegerList: {
      std::string o = "[";
      for (int v : *static_cast<const std::vector<int>*>(p.target)) o += (o.size() > 1 ? ", " : "") + std::to_string(v);
      return o + "]";
    }
    case ParamInfo::Kind::kStringList: {
      std::string o = "[";
      for (const auto& v : *static_cast<const std::vector<std::string>*>(p.target)) o += (o.size() > 1 ? ", " : "") + quoted(v);
      return o + "]";
    }
    case ParamInfo::Kind::kChoice: {
      const std::string name = p.choices[static_cast<std::size_t>(p.get_choice())];
      return json ? quoted(name) : name;
    }
    case ParamInfo::Kind::kString: return quoted(*static_cast<const std::string*>(p.target));
  }
  return "";
}

std::string expected_text(const ParamInfo& p) {
  switch (p.kind) {
    case ParamInfo::Kind::kNumber: return "a number in " + range_text(p.lo, p.hi);
    case ParamInfo::Kind::kInteger:
    case ParamInfo::Kind::kUnsigned: return "an integer in " + range_text(p.lo, p.hi);
    case ParamInfo::Kind::kBool: return "true or false";
    case ParamInfo::Kind::kDistribution: return "a number, {uniform: [lo, hi]} or {normal: {mean, std, min, max}} in " + range_text(p.lo, p.hi);
    case ParamInfo::Kind::kNumberList: return "a list of numbers in " + range_text(p.lo, p.hi);
    case ParamInfo::Kind::kIntegerList: return "a list of integers in " + range_text(p.lo, p.hi);
    case ParamInfo::Kind::kStringList: return "a list of strings";
    case ParamInfo::Kind::kString: return "a string";
    case ParamInfo::Kind::kChoice: {
      std::string o = "one of ";
      for (std::size_t i = 0; i < p.choices.size(); ++i) o += (i ? ", " : "") + p.choices[i];
      return o;
    }
  }
  return "";
}

void parse_into(const ParamInfo& p, const YamlReader& r) {
  switch (p.kind) {
    case ParamInfo::Kind::kNumber: *static_cast<double*>(p.target) = r.as_number(p.lo, p.hi); return;
    case ParamInfo::Kind::kInteger:
      *static_cast<int*>(p.target) = r.as_integer(static_cast<int>(p.lo), static_cast<int>(p.hi));
      return;
    case ParamInfo::Kind::kUnsigned: *static_cast<std::uint64_t*>(p.target) = r.as_unsigned(p.lo, p.hi); return;
    case ParamInfo::Kind::kBool: *static_cast<bool*>(p.target) = r.as_bool(); return;
    case ParamInfo::Kind::kDistribution: *static_cast<Distribution*>(p.target) = r.as_distribution(p.lo, p.hi); return;
    case ParamInfo::Kind::kNumberList: {
      std::vector<double> v;
      for (const auto& x : r.items()) v.push_back(x.as_number(p.lo, p.hi));
      if (v.empty()) r.fail("expected at least one value");
      *static_cast<std::vector<double>*>(p.target) = v;
      return;
    }
    case ParamInfo::Kind::kIntegerList: {
      std::vector<int> v;
      for (const auto& x : r.items()) v.push_back(x.as_integer(static_cast<int>(p.lo), static_cast<int>(p.hi)));
      if (v.empty()) r.fail("expected at least one value");
      *static_cast<std::vector<int>*>(p.target) = v;
      return;
    }
    case ParamInfo::Kind::kStringList: {
      std::vector<std::string> v;
      for (const auto& x : r.items()) v.push_back(x.as_string());
      if (v.empty()) r.fail("expected at least one value");
      *static_cast<std::vector<std::string>*>(p.target) = v;
      return;
    }
    case ParamInfo::Kind::kString:
      if (!r.is_scalar()) r.fail("expected a string");
      *static_cast<std::string*>(p.target) = r.as_string();
      return;
    case ParamInfo::Kind::kChoice: {
      if (!r.is_scalar()) r.fail("expected " + expected_text(p));
      const std::string s = r.as_string();
      const auto it = std::find(p.choices.begin(), p.choices.end(), s);
      if (it == p.choices.end()) r.fail("expected " + expected_text(p) + ", got \"" + s + "\"");
      p.set_choice(static_cast<int>(it - p.choices.begin()));
      return;
    }
  }
}

// The keys directly under `section` ("" = the top level).
std::vector<std::string> keys_under(const Schema& s, const std::string& section) {
  std::vector<std::string> out;
  auto add = [&](const std::string& path) {
    if (parent_of(path) == section) {
      const std::string k = last_component(path);
      if (std::find(out.begin(), out.end(), k) == out.end()) out.push_back(k);
    }
  };
  for (const auto& p : s.params) add(p.path);
  for (const auto& x : s.sections) add(x.path);
  return out;
}

void load_map(const Schema& s, const YamlReader& r, const std::string& section, std::vector<ConfigError>& errors) {
  try {
    r.expect_map();
  } catch (const ConfigError& e) {
    errors.push_back(e);
    return;
  }
  std::set<std::string> seen;
  for (const auto& [key, line] : r.keys_with_lines()) {
    const std::string path = section.empty() ? key : section + "." + key;
    SourceRef at = r.where(key);  // the key's full path in the file
    at.line = line;
    if (!seen.insert(key).second) {
      errors.emplace_back(at, "duplicate key (each key may appear once)");
      continue;
    }
    try {
      if (is_section(s, path)) {
        load_map(s, r.child(key), path, errors);
      } else if (const ParamInfo* p = s.find(path)) {
        parse_into(*p, r.child(key));
      } else {
        std::string known;
        for (const auto& k : keys_under(s, section)) known += (known.empty() ? "" : ", ") + k;
        errors.emplace_back(at, "unknown key: expected one of " + known);
      }
    } catch (const ConfigError& e) {
      errors.push_back(e);
    }
  }
}

[[noreturn]] void throw_all(const std::vector<ConfigError>& errors) {
  std::string rest;
  for (std::size_t i = 1; i < errors.size(); ++i) rest += std::string("\n") + errors[i].what();
  throw ConfigError(errors.front().where(), errors.front().message() + rest);
}

}  // namespace

void load_schema(const Schema& schema, const YamlReader& map) {
  std::vector<ConfigError> errors;
  load_map(schema, map, "", errors);
  if (!errors.empty()) throw_all(errors);
}

void load_yaml_text(const Schema& schema, const std::string& text, const std::string& label) {
  const YamlReader r = YamlReader::parse_allow_empty(text, label);
  if (!r.defined()) return;  // an empty file changes nothing
  load_schema(schema, r);
}

std::string read_input_file(const std::filesystem::path& file, const std::string& role) {
  try {
    return read_file(file);
  } catch (const std::runtime_error& e) {
    // read_file says "FILE: why"; the ConfigError names the file itself.
    const std::string what = e.what();
    throw ConfigError({file.string(), 0, ""}, what.substr(std::min(what.size(), file.string().size() + 2)) + " (" + role + ")");
  }
}

void load_yaml_file(const Schema& schema, const std::filesystem::path& file) {
  load_yaml_text(schema, read_input_file(file, "the configuration file"), file.string());
}

void apply_assignment(const Schema& schema, const std::string& assignment, const std::string& origin) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError({origin, 0, ""}, "expected KEY.PATH=VALUE, got \"" + assignment + "\"");
  const std::string path = assignment.substr(0, eq), value = assignment.substr(eq + 1);
  const ParamInfo* p = schema.find(path);
  if (!p) {
    if (is_section(schema, path)) throw ConfigError({origin, 0, path}, "is a section: set one of its keys (see interplay config --dump)");
    std::string near;
    const std::string leaf = last_component(path);
    for (const auto& q : schema.params)
      if (last_component(q.path) == leaf || q.path.find(leaf) != std::string::npos) near += (near.empty() ? "" : ", ") + q.path;
    throw ConfigError({origin, 0, path}, "unknown key" + (near.empty() ? std::string(" (see interplay config --dump)") : "; did you mean " + near + "?"));
  }
  const YamlReader r = YamlReader::parse_value(value, origin, path);
  try {
    parse_into(*p, r);
  } catch (const ConfigError& e) {
    throw ConfigError({origin, 0, path}, e.message());  // a command-line value has no line
  }
}

namespace {

// Walks the parameters in order, opening and closing the sections around them.
template <class Open, class Close, class Item>
void walk(const Schema& s, Open&& open, Close&& close, Item&& item) {
  std::vector<std::string> stack;  // open section paths
  for (const ParamInfo& p : s.params) {
    const std::string sec = parent_of(p.path);
    while (!stack.empty() && !(sec == stack.back() || sec.rfind(stack.back() + ".", 0) == 0)) {
      close(stack.back(), stack.size());
      stack.pop_back();
    }
    // Open every section between the innermost open one and this parameter's.
    std::vector<std::string> chain;
    for (std::string x = sec; !x.empty() && (stack.empty() || x != stack.back()); x = parent_of(x)) chain.push_back(x);
    for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
      open(*it, stack.size());
      stack.push_back(*it);
    }
    item(p, stack.size());
  }
  while (!stack.empty()) {
    close(stack.back(), stack.size());
    stack.pop_back();
  }
}

std::string section_doc(const Schema& s, const std::string& path) {
  for (const auto& x : s.sections)
    if (x.path == path) return x.doc;
  return "";
}

}  // namespace

std::string dump_yaml(const Schema& schema, bool docs) {
  std::ostringstream o;
  auto pad = [](std::size_t depth) { return std::string(2 * depth, ' '); };
  walk(
      schema,
      [&](const std::string& sec, std::size_t depth) {
        o << pad(depth) << last_component(sec) << ":";
        const std::string d = section_doc(schema, sec);
        if (docs && !d.empty()) o << "  # " << d;
        o << "\n";
      },
      [](const std::string&, std::size_t) {},
      [&](const ParamInfo& p, std::size_t depth) {
        o << pad(depth) << last_component(p.path) << ": " << value_text(p, false);
        if (docs && (!p.unit.empty() || !p.doc.empty()))
          o << "  # " << (p.unit.empty() ? "" : "[" + p.unit + "] ") << p.doc;
        o << "\n";
      });
  return o.str();
}

std::string to_json_text(const Schema& schema) {
  std::ostringstream o;
  std::vector<bool> first{true};
  auto comma = [&] {
    if (!first.back()) o << ", ";
    first.back() = false;
  };
  o << "{";
  walk(
      schema,
      [&](const std::string& sec, std::size_t) {
        comma();
        o << quoted(last_component(sec)) << ": {";
        first.push_back(true);
      },
      [&](const std::string&, std::size_t) {
        o << "}";
        first.pop_back();
      },
      [&](const ParamInfo& p, std::size_t) {
        comma();
        o << quoted(last_component(p.path)) << ": " << value_text(p, true);
      });
  o << "}";
  return o.str();
}

void from_json_text(const Schema& schema, const std::string& json, const std::string& label) {
  load_yaml_text(schema, json, label);  // JSON is YAML's flow syntax
}

std::string markdown_table(const Schema& schema) {
  std::ostringstream o;
  o << "| key | default | range | unit | meaning |\n|---|---|---|---|---|\n";
  for (const ParamInfo& p : schema.params) {
    std::string range;
    switch (p.kind) {
      case ParamInfo::Kind::kNumber:
      case ParamInfo::Kind::kInteger:
      case ParamInfo::Kind::kUnsigned:
      case ParamInfo::Kind::kDistribution:
      case ParamInfo::Kind::kNumberList:
      case ParamInfo::Kind::kIntegerList: range = range_text(p.lo, p.hi); break;
      case ParamInfo::Kind::kChoice: range = expected_text(p).substr(7); break;
      case ParamInfo::Kind::kBool: range = "true, false"; break;
      case ParamInfo::Kind::kStringList: range = "list"; break;
      case ParamInfo::Kind::kString: range = "text"; break;
    }
    std::string doc = p.doc;
    std::replace(doc.begin(), doc.end(), '|', '/');
    o << "| `" << p.path << "` | `" << value_text(p, false) << "` | " << range << " | " << p.unit << " | " << doc << " |\n";
  }
  return o.str();
}

}  // namespace interplay::sim
