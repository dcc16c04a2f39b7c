#pragma once
// A strict reader for the XML that SUMO writes (networks, routes): elements, attributes, comments
// and the prolog; no DTDs, no entities beyond the five predefined ones and character references.
// Every error is a ConfigError naming the file and line. Sizes are bounded (input, depth,
// elements, attributes) so a hostile file cannot exhaust memory or the stack.

#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "interplay/sim/config_error.hpp"

namespace interplay::sim {

struct XmlElement {
  std::string name;
  std::vector<std::pair<std::string, std::string>> attributes;
  std::vector<XmlElement> children;
  int line = 0;

  /// The attribute's value, or nullopt.
  std::optional<std::string> attr(const std::string& key) const;
};

struct XmlLimits {
  std::size_t max_bytes = std::size_t{512} << 20;  ///< 512 MiB
  int max_depth = 64;
  std::size_t max_elements = 5'000'000;
  std::size_t max_attributes = 256;  ///< per element
};

/// Parses `text` (the content of `file`, for messages) into its root element.
XmlElement parse_xml(const std::string& text, const std::string& file, const XmlLimits& limits = {});

}  // namespace interplay::sim
