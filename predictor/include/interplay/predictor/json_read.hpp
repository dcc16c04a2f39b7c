#pragma once
// Reading JSON that came from a file: duplicate keys are errors (nlohmann keeps the last one
// silently), and every error is one line that starts with the file's name.

#include <nlohmann/json.hpp>

#include "interplay/sim/files.hpp"

#include <cstdint>
#include <filesystem>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace interplay::predictor {

/// An nlohmann exception's message without its "[json.exception.type_error.302] " tag.
inline std::string json_error_text(const nlohmann::json::exception& e) {
  const std::string what = e.what();
  const auto p = what.find("] ");
  return p == std::string::npos ? what : what.substr(p + 2);
}

/// Parses `text`; throws std::runtime_error("label: ...") on a syntax error or a key that appears
/// twice in one object.
inline nlohmann::json parse_json_strict(const std::string& text, const std::string& label) {
  std::vector<std::set<std::string>> keys;  // one set per open object
  std::string duplicate;
  const auto callback = [&](int, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
    using E = nlohmann::json::parse_event_t;
    if (event == E::object_start) keys.emplace_back();
    if (event == E::object_end && !keys.empty()) keys.pop_back();
    if (event == E::key && !keys.empty() && !keys.back().insert(parsed.get<std::string>()).second && duplicate.empty())
      duplicate = parsed.get<std::string>();
    return true;
  };
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text, callback);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(label + ": not valid JSON: " + json_error_text(e));
  }
  if (!duplicate.empty()) throw std::runtime_error(label + ": duplicate key \"" + duplicate + "\": expected each key once per object");
  return j;
}

/// An integer field as T, range-checked: nlohmann's get<T>() converts a float such as 1e20 with
/// undefined behaviour and wraps out-of-range integers silently. Throws std::runtime_error.
template <class T>
T json_integer(const nlohmann::json& j) {
  static_assert(std::is_integral_v<T>);
  const bool ok = j.is_number_unsigned()
                      ? j.get<std::uint64_t>() <= static_cast<std::uint64_t>(std::numeric_limits<T>::max())
                      : j.is_number_integer() && j.get<std::int64_t>() >= static_cast<std::int64_t>(std::numeric_limits<T>::min()) &&
                            (std::is_unsigned_v<T> || j.get<std::int64_t>() <= static_cast<std::int64_t>(std::numeric_limits<T>::max()));
  if (!ok) throw std::runtime_error("expected an integer in [" + std::to_string(std::numeric_limits<T>::min()) + ", " +
                                    std::to_string(std::numeric_limits<T>::max()) + "], got " + j.dump());
  return j.is_number_unsigned() ? static_cast<T>(j.get<std::uint64_t>()) : static_cast<T>(j.get<std::int64_t>());
}

template <class T>
std::vector<T> json_integers(const nlohmann::json& j) {
  if (!j.is_array()) throw std::runtime_error("expected a list of integers, got " + j.dump().substr(0, 40));
  std::vector<T> out;
  for (const auto& x : j) out.push_back(json_integer<T>(x));
  return out;
}

/// The bytes of a file; a missing file or a folder is an error naming it.
inline std::string read_file_bytes(const std::filesystem::path& file) { return sim::read_file(file); }

inline nlohmann::json read_json_file(const std::filesystem::path& file) {
  return parse_json_strict(read_file_bytes(file), file.string());
}

}  // namespace interplay::predictor
