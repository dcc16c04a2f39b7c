#pragma once
// The road description of a scenario file, as parsed (before the lane graph is built).

#include <string>
#include <vector>

#include "interplay/sim/config_error.hpp"
#include "interplay/sim/geometry.hpp"

namespace interplay::sim {

/// One piece of a road's reference line (the centre of its lane 0).
struct SegmentSpec {
  enum class Kind { kStraight, kArc, kPolyline };
  Kind kind = Kind::kStraight;
  double length_m = 0.0;   ///< straight: length (> 0)
  double radius_m = 0.0;   ///< arc: radius of the reference line (> 0)
  double angle_rad = 0.0;  ///< arc: heading change, > 0 turns left (counter-clockwise)
  /// polyline: the vertices that follow the chain's current end, in world coordinates (a SUMO
  /// lane shape); lanes beside it are offset with mitred corners, as SUMO offsets an edge's lanes
  std::vector<Vec2> points;
  SourceRef where;
};

/// A one-way road: lanes side by side, lane 0 rightmost, all driving along the reference line.
struct RoadSpec {
  std::string id;
  Vec2 start;                          ///< centre of lane 0 at the road's start (m)
  double heading_rad = 0.0;            ///< direction of travel at the start
  std::vector<double> lane_widths_m;   ///< per lane, index 0 = rightmost
  std::vector<double> speed_limits_mps;  ///< per lane
  std::vector<SegmentSpec> segments;
  std::string next;                    ///< road continuing this one lane-for-lane, or empty
  SourceRef next_where;
  bool lane_change_allowed = true;     ///< between this road's own lanes
  SourceRef where;
};

/// A movement through a junction: a connector lane from the end of one lane to the start of another.
struct ConnectionSpec {
  std::string from;  ///< "road/lane"
  std::string to;    ///< "road/lane"
  /// The connector's centre line from the end of `from` to the start of `to` (a SUMO internal
  /// lane's shape); empty: interplay's own Bezier connector. Its ends are moved onto the lanes'.
  std::vector<Vec2> shape;
  SourceRef where;
};

/// An unsignalized priority junction.
struct JunctionSpec {
  std::string id;
  std::vector<std::string> major_roads;  ///< approach roads whose straight/right movements have priority
  double straight_speed_mps = 13.89;
  double left_speed_mps = 8.67;
  double right_speed_mps = 6.51;
  double turn_threshold_rad = 0.5236;  ///< heading change beyond which a movement is a turn (30 deg)
  std::vector<ConnectionSpec> connections;
  SourceRef where;
};

/// A lane-change link between lanes of different roads that run side by side (acceleration lanes).
struct LaneLinkSpec {
  std::string lane;   ///< "road/lane"
  std::string left;   ///< the lane on its left, "road/lane"
  bool change_allowed = true;  ///< in both directions
  SourceRef where;
};

struct NetworkSpec {
  std::vector<RoadSpec> roads;
  std::vector<JunctionSpec> junctions;
  std::vector<LaneLinkSpec> lane_links;
  double sample_spacing_m = 0.5;  ///< max vertex spacing of generated centre lines
  double sagitta_tolerance_m = 5e-4;  ///< max chord deviation of curved centre lines
  SourceRef where;
};

}  // namespace interplay::sim
