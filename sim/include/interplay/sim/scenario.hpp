#pragma once
// A scenario file: road network, traffic flows, ego mission and parameter overrides.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "interplay/sim/lane_graph.hpp"
#include "interplay/sim/network_spec.hpp"
#include "interplay/sim/params.hpp"

namespace interplay::sim {

/// One traffic flow: vehicles entering at `from` and driving a route to `to`.
struct FlowSpec {
  enum class Spacing { kEven, kRandom };
  std::string id;
  std::string from;              ///< "road/lane" where vehicles enter (at s = 0)
  std::string to;                ///< "road/lane" where they leave (at its end)
  double rate_min_vph = 300.0;   ///< the episode draws a rate uniformly in [min, max]
  double rate_max_vph = 600.0;
  Spacing spacing = Spacing::kEven;  ///< even headways, or a Bernoulli insertion each second
  double begin_min_s = 0.0;      ///< first insertion drawn uniformly in [min, max]
  double begin_max_s = 0.0;
  std::optional<double> speed_cap_mps;  ///< desired speed never above this
  bool lane_changes = true;      ///< false: the flow keeps its lane (discretionary changes off)
  DriverParams driver;           ///< the scenario's driver defaults with this flow's overrides
  std::vector<LaneId> route;     ///< resolved lane sequence from `from` to `to`
  SourceRef where;
};

/// How an episode picks its flows: a subset of size in [min, max], every subset equally likely.
struct FlowSelection {
  int min_flows = 1;
  int max_flows = 1;
};

struct TrafficSpec {
  VehicleParams vehicle;
  DriverParams driver;  ///< defaults for every flow
  FlowSelection selection;
  std::vector<FlowSpec> flows;
};

/// The ego's mission.
struct EgoSpec {
  Pose2 start;                  ///< where it appears
  double start_time_s = 0.0;    ///< traffic runs alone this long before the ego appears
  double start_speed_mps = 13.89;
  Vec2 goal;                    ///< centre point at the end of the goal lane
  double goal_radius_m = 2.0;
  double length_m = 3.68;
  double width_m = 1.47;
  double takeover_min_m = 5.0;  ///< a traffic car in [min, max] of the start lane is taken over
  double takeover_max_m = 10.0;
  LaneId start_lane = kNoLane;  ///< resolved at load
  LaneId goal_lane = kNoLane;
  std::vector<LaneId> route;    ///< shortest lane sequence from start to goal
  SourceRef where;
};

struct Scenario {
  std::string name;
  std::string description;
  std::filesystem::path source_file;
  SimulationParams simulation;
  NetworkSpec network;
  LaneGraph graph;  ///< built from `network` at load
  TrafficSpec traffic;
  EgoSpec ego;
};

/// Reads, validates and builds a scenario. Throws ConfigError naming file, line, key and
/// expectation for unknown keys, missing keys, wrong types and impossible values.
Scenario load_scenario(const std::filesystem::path& file);
/// The same from text; `file_label` names the source in error messages.
Scenario parse_scenario(const std::string& yaml_text, const std::string& file_label);

/// The merged configuration (defaults + overrides) as YAML, for saving beside a run's outputs.
std::string dump_parameters(const Scenario& scenario);

}  // namespace interplay::sim
