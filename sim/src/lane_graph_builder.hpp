#pragma once
// Building the lane graph from a scenario's road description.

#include "interplay/sim/lane_graph.hpp"
#include "interplay/sim/network_spec.hpp"

namespace interplay::sim {

/// Generates every lane's centre line (roads from straight/arc chains, junction connectors as
/// Bezier curves through the tangent intersection, as SUMO shapes internal lanes), links them, and
/// computes the conflict zones between connector lanes. Throws ConfigError (with the offending
/// element's file, line and key) for references to missing roads or lanes, roads whose ends do not
/// meet, and geometry that cannot be built.
LaneGraph build_lane_graph(const NetworkSpec& spec);

/// Resolves "road/lane" against a built graph; throws ConfigError at `where` when it does not exist.
LaneId resolve_lane(const LaneGraph& graph, const std::string& ref, const SourceRef& where);

}  // namespace interplay::sim
