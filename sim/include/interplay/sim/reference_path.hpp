#pragma once
// A drivable path along consecutive lanes (successor links, guided by a route): one polyline with
// exact Frenet conversion, plus which lane and speed limit hold at each s.

#include <vector>

#include "interplay/sim/lane_graph.hpp"

namespace interplay::sim {

struct ReferencePath {
  Polyline line;
  std::vector<LaneId> lanes;        ///< in driving order
  std::vector<double> lane_start_m; ///< s on `line` where each lane begins (first may be < 0 trimmed)
  double origin_s_m = 0.0;          ///< s on `line` of the point the path was built from

  LaneId lane_at(double s_m) const;
  double speed_limit_at(const LaneGraph& graph, double s_m) const;
};

/// From (start_lane, start_s) back `back_m` (within the start lane) and ahead `ahead_m` along
/// successors (route-guided when given; dead ends stop the path). Throws std::invalid_argument on a
/// lane too short to form a line.
ReferencePath build_reference_path(const LaneGraph& graph, LaneId start_lane, double start_s_m, double back_m,
                                   double ahead_m, const std::vector<LaneId>* route = nullptr);

}  // namespace interplay::sim
