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

/// Lane changes needed from each reference path's lane to reach the goal lane (route-based).
std::vector<int> lane_changes_to_goal(const sim::Observation& observation, const sim::LaneGraph& graph,
                                      sim::LaneId goal_lane);

/// Features of one candidate against predicted futures (world frame boxes from ego-frame
/// predictions). `safety` false zeroes the three safety weights (exploration).
CostBreakdown evaluate(const Candidate& candidate, int candidate_index, const sim::Prediction& prediction,
                       const sim::Pose2& ego_frame, int lane_changes, const CostParams& params, bool safety = true);

}  // namespace interplay::planner
