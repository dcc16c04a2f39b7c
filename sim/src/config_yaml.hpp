#pragma once
// Loading a schema from a node of a file the sim module is already reading (scenario files).

#include "interplay/sim/config.hpp"
#include "yaml_reader.hpp"

namespace interplay::sim {

/// Applies a YAML map to the schema, reporting every problem at once (see load_yaml_file).
void load_schema(const Schema& schema, const YamlReader& map);

}  // namespace interplay::sim
