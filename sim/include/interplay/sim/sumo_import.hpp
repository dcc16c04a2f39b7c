#pragma once
// A SUMO network (.net.xml, what netconvert writes from OpenStreetMap, OpenDRIVE or plain XML) and
// optionally its flows (.rou.xml) as an interplay scenario file (`interplay import-sumo`,
// docs/import-sumo.md): every normal edge's car lanes a road (lane 0's shape a polyline segment,
// SUMO's widths and speed limits), priority and zipper junctions from the junction and connection
// records (the internal lanes' shapes as connectors, link state M for the major roads), lane-for-
// lane continuations as `next`, flows from <flow> elements. What interplay does not model
// (traffic lights, right-before-left, all-way stops, ...) is an error naming the junction and its
// kind; what is left out or approximated comes back as notes.

#include <string>
#include <vector>

namespace interplay::sim {

struct SumoImportOptions {
  std::string net_file;     ///< the network's path, for messages
  std::string routes_file;  ///< the routes' path, for messages ("" when there are none)
  std::string name;         ///< the scenario's name
  std::string ego_from;     ///< the ego's start lane: road/lane or SUMO's EDGE_INDEX
  std::string ego_to;       ///< its goal lane (the goal is the lane's end)
};

struct SumoImport {
  std::string yaml;                ///< the scenario file's text
  std::vector<std::string> notes;  ///< one line each: what was left out or approximated
  int roads = 0, junctions = 0, connections = 0, continuations = 0, flows = 0;
};

/// `net_text`: the .net.xml's content; `routes_text`: the routes file's, or nullptr. Throws
/// ConfigError naming the file, line and element for anything it cannot import, and when the ego's
/// lanes are not given (listing lanes where routes can begin and end).
SumoImport import_sumo(const std::string& net_text, const std::string* routes_text, const SumoImportOptions& options);

}  // namespace interplay::sim
