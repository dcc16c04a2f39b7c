#include "yaml_reader.hpp"

#include <cstdint>
#include <cstdio>

#include <cmath>
#include <sstream>

namespace interplay::sim {

namespace {

std::string fmt_number(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

std::string range_text(double lo, double hi) {
  std::ostringstream o;  // not string concatenation: GCC 12 warns falsely (-Wrestrict) on "[" + s
  o << "[" << lo << ", " << hi << "]";
  return o.str();
}

}  // namespace

ConfigError::ConfigError(SourceRef where, const std::string& message)
    : std::runtime_error([&] {
        std::string s = where.file.empty() ? std::string("<input>") : where.file;
        if (where.line > 0) s += ":" + std::to_string(where.line);
        s += ": ";
        if (!where.key_path.empty()) s += where.key_path + ": ";
        return s + message;
      }()),
      where_(std::move(where)),
      message_(message) {}

YamlReader::YamlReader(YAML::Node node, std::string path, std::shared_ptr<const std::string> file)
    : node_(std::move(node)), path_(std::move(path)), file_(std::move(file)) {}

namespace {

// YAML files are UTF-8 text (YAML 1.2, 5.2); yaml-cpp reads other bytes without a word, and
// they would reach every JSON output as invalid strings. The first invalid sequence is refused,
// with its line and column.
void require_utf8(const std::string& text, const std::string& file_label) {
  int line = 1;
  std::size_t line_start = 0;
  for (std::size_t i = 0; i < text.size();) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c == '\n') {
      ++line;
      line_start = i + 1;
    }
    std::size_t n = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    bool ok = n > 0 && i + n <= text.size();
    std::uint32_t cp = n == 1 ? c : n == 2 ? (c & 0x1Fu) : n == 3 ? (c & 0x0Fu) : (c & 0x07u);
    for (std::size_t k = 1; ok && k < n; ++k) {
      const auto d = static_cast<unsigned char>(text[i + k]);
      ok = (d >> 6) == 0x2;
      cp = (cp << 6) | (d & 0x3Fu);
    }
    // Overlong forms, UTF-16 surrogates and code points past U+10FFFF are not UTF-8 either.
    ok = ok && !(n == 2 && cp < 0x80) && !(n == 3 && (cp < 0x800 || (cp >= 0xD800 && cp <= 0xDFFF))) &&
         !(n == 4 && (cp < 0x10000 || cp > 0x10FFFF));
    if (!ok) {
      char b[8];
      std::snprintf(b, sizeof b, "0x%02X", c);
      throw ConfigError({file_label, line, ""}, "not UTF-8 text: byte " + std::string(b) + " at column " +
                                                    std::to_string(i - line_start + 1) + " (YAML files are UTF-8)");
    }
    i += n;
  }
}

}  // namespace

YamlReader YamlReader::parse(const std::string& text, const std::string& file_label) {
  require_utf8(text, file_label);
  auto file = std::make_shared<const std::string>(file_label);
  try {
    YAML::Node root = YAML::Load(text);
    if (!root.IsDefined() || root.IsNull())
      throw ConfigError({file_label, 1, ""}, "the file is empty: expected a YAML map of scenario sections");
    return YamlReader(root, "", file);
  } catch (const YAML::Exception& e) {
    throw ConfigError({file_label, e.mark.line >= 0 ? e.mark.line + 1 : 0, ""}, "YAML syntax error: " + e.msg);
  }
}

YamlReader YamlReader::parse_allow_empty(const std::string& text, const std::string& file_label) {
  require_utf8(text, file_label);
  auto file = std::make_shared<const std::string>(file_label);
  try {
    return YamlReader(YAML::Load(text), "", file);
  } catch (const YAML::Exception& e) {
    throw ConfigError({file_label, e.mark.line >= 0 ? e.mark.line + 1 : 0, ""}, "YAML syntax error: " + e.msg);
  }
}

YamlReader YamlReader::parse_value(const std::string& text, const std::string& origin, const std::string& key_path) {
  require_utf8(text, origin);
  auto file = std::make_shared<const std::string>(origin);
  try {
    YAML::Node n = YAML::Load(text);
    return YamlReader(n.IsDefined() ? n : YAML::Node(""), key_path, file);
  } catch (const YAML::Exception& e) {
    throw ConfigError({origin, 0, key_path}, "not a valid value (YAML syntax): " + e.msg);
  }
}

std::vector<std::pair<std::string, int>> YamlReader::keys_with_lines() const {
  std::vector<std::pair<std::string, int>> out;
  if (!node_.IsMap()) return out;
  for (const auto& kv : node_) out.emplace_back(kv.first.Scalar(), kv.first.Mark().line + 1);
  return out;
}

std::uint64_t YamlReader::as_unsigned(double lo, double hi) const {
  const std::string what = "expected an integer in " + range_text(lo, hi) + ", got ";
  if (!node_.IsScalar()) fail(what + describe_value());
  const std::string& t = node_.Scalar();
  // Digits only: no sign, no exponent, no wrap-around of a negative number.
  if (t.empty() || t.size() > 20 || t.find_first_not_of("0123456789") != std::string::npos) fail(what + describe_value());
  unsigned long long v = 0;
  try {
    v = std::stoull(t);
  } catch (const std::exception&) {
    fail(what + describe_value());
  }
  if (static_cast<double>(v) < lo || static_cast<double>(v) > hi) fail(what + t);
  return v;
}

std::string YamlReader::key_path(const std::string& key) const {
  if (path_.empty()) return key;
  if (!key.empty() && key.front() == '[') return path_ + key;
  return path_ + "." + key;
}

SourceRef YamlReader::where() const {
  const int line = node_.Mark().line >= 0 ? node_.Mark().line + 1 : 0;
  return {*file_, line, path_};
}

SourceRef YamlReader::where(const std::string& key) const {
  SourceRef w = where();
  w.key_path = key_path(key);
  if (node_.IsMap()) {
    const YAML::Node& n = node_;
    const YAML::Node c = n[key];
    if (c.IsDefined() && c.Mark().line >= 0) w.line = c.Mark().line + 1;
  }
  return w;
}

void YamlReader::fail(const std::string& message) const { throw ConfigError(where(), message); }
void YamlReader::fail(const std::string& key, const std::string& message) const {
  throw ConfigError(where(key), message);
}

std::string YamlReader::describe_value() const {
  if (node_.IsScalar()) {
    // Quote at most 40 printable characters: an error line must stay one readable line.
    std::string shown;
    for (unsigned char ch : node_.Scalar()) {
      if (shown.size() >= 40) {
        shown += "...";
        break;
      }
      if (ch >= 0x20 && ch < 0x7f) shown += static_cast<char>(ch);
      else shown += "?";
    }
    return "\"" + shown + "\"";
  }
  if (node_.IsSequence()) return "a list";
  if (node_.IsMap()) return "a map";
  return "nothing";
}

void YamlReader::expect_map() const {
  if (!node_.IsMap()) fail("expected a map of keys, got " + describe_value());
}

bool YamlReader::has(const std::string& key) const {
  if (!node_.IsMap()) return false;
  const YAML::Node& n = node_;
  const YAML::Node c = n[key];
  return c.IsDefined() && !c.IsNull();
}

YamlReader YamlReader::child(const std::string& key) const {
  expect_map();
  const YAML::Node& n = node_;
  const YAML::Node c = n[key];
  used_.insert(key);
  if (!c.IsDefined() || c.IsNull()) throw ConfigError({*file_, where().line, key_path(key)}, "missing required key");
  return YamlReader(c, key_path(key), file_);
}

std::optional<YamlReader> YamlReader::optional_child(const std::string& key) const {
  used_.insert(key);
  if (!has(key)) return std::nullopt;
  return child(key);
}

std::vector<YamlReader> YamlReader::items() const {
  if (!node_.IsSequence()) fail("expected a list, got " + describe_value());
  std::vector<YamlReader> out;
  for (std::size_t i = 0; i < node_.size(); ++i)
    out.emplace_back(node_[i], path_ + "[" + std::to_string(i) + "]", file_);
  return out;
}

std::vector<YamlReader> YamlReader::list(const std::string& key) const { return child(key).items(); }

std::string YamlReader::scalar_key(const YAML::Node& key) const {
  // A key that is itself a map or a list ("{x: 1}: 2") is valid YAML but never a key of ours.
  if (!key.IsScalar())
    throw ConfigError({*file_, key.Mark().line + 1, path_.empty() ? std::string("(top level)") : path_},
                      "expected a key name, got a " + std::string(key.IsMap() ? "map" : key.IsSequence() ? "list" : "null") +
                          " used as a key");
  return key.Scalar();
}

std::vector<std::string> YamlReader::keys() const {
  std::vector<std::string> out;
  if (!node_.IsMap()) return out;
  for (const auto& kv : node_) out.push_back(scalar_key(kv.first));
  return out;
}

double YamlReader::as_number(double lo, double hi) const {
  if (!node_.IsScalar()) fail("expected a number in " + range_text(lo, hi) + ", got " + describe_value());
  double v = 0.0;
  try {
    v = node_.as<double>();
  } catch (const YAML::Exception&) {
    fail("expected a number in " + range_text(lo, hi) + ", got " + describe_value());
  }
  if (!std::isfinite(v) || v < lo || v > hi)
    fail("expected a number in " + range_text(lo, hi) + ", got " + fmt_number(v));
  return v;
}

int YamlReader::as_integer(int lo, int hi) const {
  const std::string what = "expected an integer in " + range_text(lo, hi) + ", got ";
  if (!node_.IsScalar()) fail(what + describe_value());
  long long v = 0;
  try {
    v = node_.as<long long>();
  } catch (const YAML::Exception&) {
    fail(what + describe_value());
  }
  if (v < lo || v > hi) fail(what + std::to_string(v));
  return static_cast<int>(v);
}

std::string YamlReader::as_string() const {
  if (!node_.IsScalar()) fail("expected a string, got " + describe_value());
  return node_.Scalar();
}

bool YamlReader::as_bool() const {
  if (!node_.IsScalar()) fail("expected true or false, got " + describe_value());
  try {
    return node_.as<bool>();
  } catch (const YAML::Exception&) {
    fail("expected true or false, got " + describe_value());
  }
}

double YamlReader::number(const std::string& key, double lo, double hi) const { return child(key).as_number(lo, hi); }
double YamlReader::number(const std::string& key, double lo, double hi, double fallback) const {
  used_.insert(key);
  return has(key) ? number(key, lo, hi) : fallback;
}
int YamlReader::integer(const std::string& key, int lo, int hi) const { return child(key).as_integer(lo, hi); }
int YamlReader::integer(const std::string& key, int lo, int hi, int fallback) const {
  used_.insert(key);
  return has(key) ? integer(key, lo, hi) : fallback;
}
std::string YamlReader::string(const std::string& key) const {
  const std::string s = child(key).as_string();
  if (s.empty()) fail(key, "expected a non-empty string");
  return s;
}
std::string YamlReader::string(const std::string& key, const std::string& fallback) const {
  used_.insert(key);
  return has(key) ? string(key) : fallback;
}
bool YamlReader::boolean(const std::string& key, bool fallback) const {
  used_.insert(key);
  return has(key) ? child(key).as_bool() : fallback;
}

Vec2 YamlReader::point(const std::string& key, double limit) const {
  const YamlReader c = child(key);
  if (!c.is_map()) c.fail("expected a point {x: .., y: ..}, got " + c.describe_value());
  const Vec2 p{c.number("x", -limit, limit), c.number("y", -limit, limit)};
  c.finish();
  return p;
}

std::pair<double, double> YamlReader::range(const std::string& key, double lo_bound, double hi_bound,
                                            std::pair<double, double> fallback) const {
  used_.insert(key);
  if (!has(key)) return fallback;
  const YamlReader c = child(key);
  if (c.is_scalar()) {
    const double v = c.as_number(lo_bound, hi_bound);
    return {v, v};
  }
  const auto it = c.items();
  if (it.size() != 2) c.fail("expected a number or a range [lo, hi], got a list of " + std::to_string(it.size()));
  const double lo = it[0].as_number(lo_bound, hi_bound), hi = it[1].as_number(lo_bound, hi_bound);
  if (lo > hi) c.fail("expected [lo, hi] with lo <= hi, got [" + fmt_number(lo) + ", " + fmt_number(hi) + "]");
  return {lo, hi};
}

Distribution YamlReader::distribution(const std::string& key, double lo, double hi) const {
  return child(key).as_distribution(lo, hi);
}

Distribution YamlReader::as_distribution(double lo, double hi) const {
  const YamlReader& c = *this;
  if (c.is_scalar()) return Distribution::constant(c.as_number(lo, hi));
  if (!c.is_map() || c.keys().size() != 1)
    c.fail("expected a number, {uniform: [lo, hi]} or {normal: {mean, std, min, max}}");
  Distribution d;
  if (c.has("uniform")) {
    const auto r = c.range("uniform", lo, hi, {0, 0});
    d = Distribution::uniform(r.first, r.second);
  } else if (c.has("normal")) {
    const YamlReader n = c.child("normal");
    n.expect_map();
    const double mean = n.number("mean", lo, hi);
    const double std = n.number("std", 0.0, hi - lo);
    const double mn = n.number("min", lo, hi, lo);
    const double mx = n.number("max", lo, hi, hi);
    if (mn > mean || mx < mean) n.fail("expected min <= mean <= max");
    n.finish();
    d = Distribution::normal(mean, std, mn, mx);
  } else {
    c.fail("unknown distribution \"" + c.keys().front() + "\": expected uniform or normal");
  }
  c.finish();
  return d;
}

void YamlReader::finish() const {
  if (!node_.IsMap()) return;
  std::set<std::string> seen;
  for (const auto& kv : node_) {
    const std::string k = scalar_key(kv.first);
    if (!seen.insert(k).second)
      throw ConfigError({*file_, kv.first.Mark().line + 1, key_path(k)}, "duplicate key (each key may appear once)");
    if (!used_.count(k)) {
      SourceRef w{*file_, kv.first.Mark().line + 1, key_path(k)};
      std::string known;
      for (const auto& u : used_) known += (known.empty() ? "" : ", ") + u;
      throw ConfigError(w, "unknown key: expected one of " + (known.empty() ? std::string("(none)") : known));
    }
  }
}

}  // namespace interplay::sim
