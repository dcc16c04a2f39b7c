#pragma once
// The paper's cost: a weighted sum of seven features, each reported separately.

#include <vector>

#include "interplay/planner/candidates.hpp"
#include "interplay/sim/prediction.hpp"

namespace interplay::planner {

/// The seven features of one candidate, unweighted, and the weighted total. Their definitions
/// depend on CostParams::features (docs/planner-cost.md); "authors" first, "interplay" second.
struct CostBreakdown {
  double target = 0.0;              ///< m: min distance of the path's first 50 m to the goal, minus the best path's | lateral metres still to cover (+ metres past a path's end)
  double speed = 0.0;               ///< mean |v - limit| / limit | m/s: mean |v - limit|
  double jerk = 0.0;                ///< mean |longitudinal jerk| / 10 (finite differences) | m/s^3: mean |jerk|
  double lateral_accel = 0.0;       ///< mean |lateral acceleration| / 10 | m/s^2: mean |lateral acceleration|
  double distance_to_agents = 0.0;  ///< exp(-0.3 clip(d - 3, 0, 20)^2), d the nearest agent in the corridor | mean of sum max(0, 1 - d / radius)
  double time_to_collision = 0.0;   ///< 1 - t_c / 3, t_c the first collision's time | s: worst (threshold - ttc)
  double collision = 0.0;           ///< 1 if a predicted agent is within |ds| < 5, |dd| < 2.5 | 1 if the boxes overlap
  double total = 0.0;               ///< weighted sum
};


/// What the target feature needs to know about a candidate's reference path.
struct PathGoal {
  int lane_changes = 0;       ///< interplay: still needed from this path to the goal lane (-1: unreachable)
  bool ends_at_goal = false;  ///< interplay: the path's last lane is the goal lane (driving to its end is the mission)
  double goal_distance_m = 0.0;  ///< authors: min distance of the path's first route_length_m to the goal, minus the best path's
};
/// Per reference path of the observation. `goal_point`: the mission's goal; `route_length_m`:
/// how much of each path, from the ego, counts for the authors' distance to the goal (a path
/// shorter than that is extended straight ahead, as the authors extend SMARTS waypoint paths).
std::vector<PathGoal> path_goals(const sim::Observation& observation, const sim::LaneGraph& graph, sim::LaneId goal_lane,
                                 sim::Vec2 goal_point, double route_length_m);

/// Features of one candidate against predicted futures (ego-frame predictions, turned into the
/// world frame). `path` is the candidate's reference path. `safety` false zeroes the three safety
/// weights (exploration).
CostBreakdown evaluate(const Candidate& candidate, int candidate_index, const sim::Prediction& prediction,
                       const sim::Pose2& ego_frame, const sim::ReferencePath& path, const PathGoal& goal,
                       const CostParams& params, bool safety = true);

/// What the ego did over one executed segment (the RL baselines' reward, RL_BASELINES.md §5).
struct ExecutedSegment {
  /// The ego's states: `history` before the segment (for the finite differences), then one per
  /// executed step.
  std::vector<sim::TrajectoryPoint> states;
  int history = 0;
  std::vector<double> speed_limit_mps;          ///< per executed step, where the ego was
  std::vector<std::vector<sim::Vec2>> agents;   ///< per executed step, the neighbours' realised positions
  bool collided = false;                        ///< the simulator reported a collision
};

/// The seven features of an executed segment with the authors' definitions, as `evaluate` computes
/// them for a plan: the path's distance to the goal (`goal`: the path the ego occupies), mean
/// |v - limit| / limit over the executed steps, jerk and lateral acceleration from the finite
/// differences ending on executed states, d2a and ttc from the realised neighbours in `path`'s
/// Frenet frame, and collision as the simulator reported it. `total` carries every weight.
CostBreakdown segment_cost(const ExecutedSegment& segment, const sim::ReferencePath& path, const PathGoal& goal,
                           const CostParams& params);

}  // namespace interplay::planner
