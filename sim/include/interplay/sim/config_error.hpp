#pragma once
// Errors at configuration boundaries: every message names file, line, key path and what was expected.

#include <stdexcept>
#include <string>

namespace interplay::sim {

/// Where a value came from in a configuration file (line 0 when unknown, e.g. a missing key).
struct SourceRef {
  std::string file;
  int line = 0;
  std::string key_path;  ///< e.g. "network.roads[2].lanes"
};

/// A configuration value is missing, of the wrong type, or impossible. what() is one line:
/// "FILE:LINE: KEY_PATH: MESSAGE".
class ConfigError : public std::runtime_error {
 public:
  ConfigError(SourceRef where, const std::string& message);
  const SourceRef& where() const { return where_; }
  const std::string& message() const { return message_; }

 private:
  SourceRef where_;
  std::string message_;
};

}  // namespace interplay::sim
