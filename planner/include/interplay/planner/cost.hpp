#pragma once
// The paper's cost: a weighted sum of seven features, each reported separately.

#include <vector>

#include "interplay/planner/candidates.hpp"
#include "interplay/sim/prediction.hpp"

namespace interplay::planner {

struct CostBreakdown {
  double target = 0.0;              ///< m: lateral distance still to cover to reach the goal lane (+ metres past a path's end)
  double speed = 0.0;               ///< m/s: mean |v - limit|
  double jerk = 0.0;                ///< m/s^3: mean |longitudinal jerk|
  double lateral_accel = 0.0;       ///< m/s^2: mean |lateral acceleration|
  double distance_to_agents = 0.0;  ///< mean over steps of sum over agents of max(0, 1 - d / radius)
  double time_to_collision = 0.0;   ///< s: worst (threshold - ttc) over steps and agents ahead
  double collision = 0.0;           ///< 1 if the plan's box overlaps a predicted agent's box
  double total = 0.0;               ///< weighted sum
};


/// What the target feature needs to know about a candidate's reference path.
struct PathGoal {
  int lane_changes = 0;       ///< still needed from this path to the goal lane (-1: unreachable)
  bool ends_at_goal = false;  ///< the path's last lane is the goal lane (driving to its end is the mission)
};
std::vector<PathGoal> path_goals(const sim::Observation& observation, const sim::LaneGraph& graph, sim::LaneId goal_lane);

/// Features of one candidate against predicted futures (world frame boxes from ego-frame
/// predictions). `safety` false zeroes the three safety weights (exploration).
CostBreakdown evaluate(const Candidate& candidate, int candidate_index, const sim::Prediction& prediction,
                       const sim::Pose2& ego_frame, const PathGoal& goal, const CostParams& params, bool safety = true);

}  // namespace interplay::planner
