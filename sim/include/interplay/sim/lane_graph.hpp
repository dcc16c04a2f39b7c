#pragma once
// The lane graph: lanes with centre lines, links, junction connectors, conflict zones, and the
// queries the simulator, planner and predictor ask of it.

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "interplay/sim/geometry.hpp"
#include "interplay/sim/polyline.hpp"

namespace interplay::sim {

using LaneId = std::int32_t;
inline constexpr LaneId kNoLane = -1;

enum class Turn { kNone, kStraight, kLeft, kRight };
const char* to_string(Turn t);

/// Priority of a movement at a junction: higher ranks go first.
/// major straight/right = 2, major-road left = 1, minor road = 0.
enum class PriorityRank : int { kMinor = 0, kMajorLeft = 1, kMajor = 2 };

struct Lane {
  LaneId id = kNoLane;
  std::string name;             ///< "road/index" or "junction:from>to"
  Polyline centre;              ///< centre line, s from its start
  double width_m = 3.2;
  double speed_limit_mps = 13.89;
  std::string road;             ///< owning road id (empty for a junction connector)
  int index_on_road = 0;        ///< 0 = rightmost
  std::string junction;         ///< owning junction id (connectors only)
  Turn turn = Turn::kNone;      ///< movement of a connector
  PriorityRank rank = PriorityRank::kMajor;  ///< of a connector's movement
  std::vector<LaneId> successors;
  std::vector<LaneId> predecessors;
  LaneId left = kNoLane;        ///< same-direction neighbour on the left
  LaneId right = kNoLane;
  bool change_left_allowed = false;
  bool change_right_allowed = false;

  double length_m() const { return centre.length_m(); }
  bool is_connector() const { return !junction.empty(); }
};

/// Two connector lanes of one junction that cannot be used at the same time.
struct Conflict {
  enum class Kind { kCrossing, kMerging, kAdjacentMerge };
  Kind kind = Kind::kCrossing;
  LaneId lane_a = kNoLane;
  LaneId lane_b = kNoLane;
  double a_begin_m = 0.0, a_end_m = 0.0;  ///< s range on lane_a where the lanes' vehicles overlap
  double b_begin_m = 0.0, b_end_m = 0.0;  ///< s range on lane_b
  LaneId priority = kNoLane;  ///< the lane whose vehicles go first (kNoLane: equal rank, first come)
};
const char* to_string(Conflict::Kind k);

/// A point expressed on one lane.
struct LanePoint {
  LaneId lane = kNoLane;
  double s_m = 0.0;
  double d_m = 0.0;          ///< to the left of the centre line
  bool inside = false;       ///< |d| within half the lane width (+ the query margin)
};

/// One waypoint of a local map (the paper's x, y, heading, speed limit).
struct MapWaypoint {
  Vec2 position;
  double heading_rad = 0.0;
  double speed_limit_mps = 0.0;
};

/// The paper's per-agent local map: up to 3 reference paths x 51 waypoints 1 m apart. Paths are the
/// lanes beside the agent in right-to-left order; `valid` counts the real waypoints of each path
/// (0 for an absent path), the rest are zero.
struct LocalMap {
  static constexpr int kPaths = 3;
  static constexpr int kWaypoints = 51;
  static constexpr double kSpacingM = 1.0;
  std::array<std::array<MapWaypoint, kWaypoints>, kPaths> paths{};
  std::array<int, kPaths> valid{};
  std::array<LaneId, kPaths> start_lane{kNoLane, kNoLane, kNoLane};
};

class SpatialIndex;

/// The built road network. A value type: copying it copies the lanes and rebuilds nothing.
class LaneGraph {
 public:
  LaneGraph();
  LaneGraph(std::vector<Lane> lanes, std::vector<Conflict> conflicts);
  LaneGraph(const LaneGraph& other);
  LaneGraph& operator=(const LaneGraph& other);
  LaneGraph(LaneGraph&&) noexcept;
  LaneGraph& operator=(LaneGraph&&) noexcept;
  ~LaneGraph();

  const std::vector<Lane>& lanes() const { return lanes_; }
  const Lane& lane(LaneId id) const { return lanes_.at(static_cast<std::size_t>(id)); }
  std::optional<LaneId> find_lane(const std::string& name) const;
  const std::vector<Conflict>& conflicts() const { return conflicts_; }
  /// Conflicts that involve `id` (indices into conflicts()).
  const std::vector<int>& conflicts_of(LaneId id) const { return conflicts_by_lane_.at(static_cast<std::size_t>(id)); }
  Aabb bounds() const;

  /// Best lane for a point: among lanes whose strip (half width + margin) contains p, the one with
  /// the smallest |d| (with a heading, lanes within 90 degrees of it are preferred). When no strip
  /// contains p, the nearest lane within `search_radius_m`, inside = false; empty beyond that.
  std::optional<LanePoint> project(Vec2 p, std::optional<double> heading_rad = std::nullopt,
                                   double margin_m = 0.0, double search_radius_m = 10.0) const;
  /// Every lane whose strip (half width + margin) contains p.
  std::vector<LanePoint> project_all(Vec2 p, double margin_m = 0.0) const;
  /// Projection on one given lane (extended beyond its ends when p lies past them).
  LanePoint project_on_lane(LaneId lane, Vec2 p) const;
  /// The same searching only near s_hint_m (for lanes beside a known position): O(window).
  LanePoint project_on_lane(LaneId lane, Vec2 p, double s_hint_m, double window_m = 10.0) const;
  /// Position and heading at (lane, s, d); the heading is the lane's.
  Pose2 pose_at(LaneId lane, double s_m, double d_m = 0.0) const;
  /// True when p lies inside some lane strip widened by margin_m (connectors included).
  bool on_road(Vec2 p, double margin_m) const;

  /// Shortest lane sequence from `from` to `to` (consecutive lanes are successors or lane-change
  /// neighbours); a lane change costs `lane_change_cost_m`. Empty when unreachable.
  std::vector<LaneId> shortest_route(LaneId from, LaneId to, double lane_change_cost_m = 10.0) const;
  /// Lane changes along a route (consecutive lanes that are neighbours rather than successors).
  int lane_changes(const std::vector<LaneId>& route) const;
  /// Distance driven along `route` from `from` (on its first lane) to `to` (on its last lane):
  /// successor steps add the rest of the lane, lane changes carry s across by projection.
  double route_distance_m(const std::vector<LaneId>& route, const LanePoint& from, const LanePoint& to) const;
  /// A drivable centre line along `route` from s = start_s_m on its first lane to end_s_m on its
  /// last: lanes end to end, each lane change as a smooth move over change_length_m.
  std::vector<Vec2> route_centre_line(const std::vector<LaneId>& route, double start_s_m, double end_s_m,
                                      double change_length_m = 20.0) const;
  /// The successor to follow after `lane` toward the end of `route` (or the straightest one when
  /// the route does not say); kNoLane at a dead end.
  LaneId next_lane(LaneId lane, const std::vector<LaneId>* route = nullptr) const;

  /// The paper's local map from a pose: the agent's lane and its neighbours (right to left, up to
  /// three, centred on the agent's lane), each sampled 1 m apart from the agent's projection along
  /// successors (route-guided when given). Empty paths when the pose is off every lane.
  LocalMap local_map(const Pose2& pose, const std::vector<LaneId>* route = nullptr) const;

 private:
  void index();

  std::vector<Lane> lanes_;
  std::vector<Conflict> conflicts_;
  std::vector<std::vector<int>> conflicts_by_lane_;
  std::unique_ptr<SpatialIndex> spatial_;
};

}  // namespace interplay::sim
