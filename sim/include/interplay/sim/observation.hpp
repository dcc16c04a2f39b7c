#pragma once
// What the planner and predictor see, in the paper's shapes and the ego frame (ego at the origin
// heading +x): the ego and its 5 nearest neighbours with 11 history states (1 s), each agent's
// 3 x 51 local map, and the ego's candidate reference paths. Absent agents, history steps and
// waypoints are exact zeros; a real agent's x or a real waypoint's speed limit is never exactly 0
// (the reference model reads exact zeros as padding), so a real 0.0 is nudged to 1e-6.

#include <array>
#include <cstddef>
#include <vector>

#include "interplay/sim/episode.hpp"
#include "interplay/sim/reference_path.hpp"

namespace interplay::sim {

struct Observation {
  static constexpr int kNeighbors = 5;
  static constexpr int kHistory = 11;
  static constexpr int kStateDim = 5;     ///< x, y, heading, vx, vy
  static constexpr int kPaths = LocalMap::kPaths;
  static constexpr int kWaypoints = LocalMap::kWaypoints;
  static constexpr int kWaypointDim = 4;  ///< x, y, heading, speed limit
  static constexpr float kNudge = 1e-6f;

  Pose2 frame;  ///< the ego's pose: origin and x axis of the ego frame (world)
  std::array<float, kHistory * kStateDim> ego_state{};                                 ///< (11, 5)
  std::array<float, kNeighbors * kHistory * kStateDim> neighbors_state{};              ///< (5, 11, 5)
  std::array<float, kPaths * kWaypoints * kWaypointDim> ego_map{};                     ///< (3, 51, 4)
  std::array<float, kNeighbors * kPaths * kWaypoints * kWaypointDim> neighbors_map{};  ///< (5, 3, 51, 4)
  std::array<AgentId, kNeighbors> neighbor_ids{-1, -1, -1, -1, -1};  ///< -1: empty slot
  /// The ego's candidate paths, right to left: its lane and the lanes beside it (or, with
  /// `every_lane`, every lane reachable sideways by permitted changes), each continued along the
  /// route (world frame, exact Frenet); approaching a junction, its other branches too.
  std::vector<ReferencePath> reference_paths;

  float& ego(int t, int f) { return ego_state[static_cast<std::size_t>(t * kStateDim + f)]; }
  float& neighbor(int i, int t, int f) { return neighbors_state[static_cast<std::size_t>((i * kHistory + t) * kStateDim + f)]; }
};

/// The observation at `frame` of an episode log (the ego must be present in that frame).
/// `every_lane`: candidate paths on every lane of the ego's road (SMARTS's waypoint paths cover
/// all lanes of the road), not only the ones beside it.
Observation observe(const EpisodeLog& log, std::size_t frame, const Scenario& scenario,
                    double reference_ahead_m = 120.0, bool every_lane = false);

/// World point and heading to the ego frame of `frame`.
Vec2 to_ego_frame(const Pose2& frame, Vec2 p);

}  // namespace interplay::sim
