#pragma once
// Planner parameters (paper Section III-A; sampling after Werling et al. 2010). Nested like the
// YAML keys; defaults are the paper's.

#include <vector>

namespace interplay::planner {

struct SamplingParams {
  std::vector<double> accelerations_mps2{-5.0, -3.0, -1.0, 0.0, 1.0, 2.0, 4.0};  ///< target = v + a T
  double longitudinal_time_s = 3.0;   ///< the cubic speed profile reaches its target in this time
  double lateral_rate_mps = 1.5;      ///< lateral move time = clip(|d| / rate, min, max)
  double lateral_min_time_s = 0.1;
  double lateral_max_time_s = 3.0;
  double max_speed_mps = 13.89;       ///< target speeds are clipped to [0, min(this, lane limit)]
  double emergency_decel_mps2 = 8.0;  ///< the emergency braking trajectory
};

/// Weights of the seven features: target lane, speed, jerk, lateral acceleration (comfort and
/// efficiency), distance to agents, time to collision, collision (safety).
struct CostWeights {
  double target = 1.0;
  double speed = 0.5;
  double jerk = 0.1;
  double lateral_accel = 0.1;
  double distance_to_agents = 1.0;
  double time_to_collision = 5.0;
  double collision = 10.0;
};

struct CostParams {
  CostWeights weights;
  double lane_change_distance_m = 3.2;  ///< f_target: lateral metres per lane change still needed
  double unreachable_goal_m = 50.0;     ///< f_target of a path from which the goal cannot be reached (a wrong branch)
  double proximity_radius_m = 6.0;      ///< f_d2a: agents farther than this (centre to centre) cost 0
  double ttc_threshold_s = 3.0;         ///< f_ttc: times to collision below this cost (threshold - ttc)
  double ego_length_m = 3.68;
  double ego_width_m = 1.47;
  double agent_length_m = 5.0;          ///< predicted agents are boxes of this size (SUMO's cars)
  double agent_width_m = 2.0;
  double collision_margin_m = 0.2;      ///< added to the ego's box in the collision feature
};

struct PlannerParams {
  SamplingParams sampling;
  CostParams cost;
  double exploration_epsilon = 0.0;  ///< probability that the safety weights are zero in a cycle
};

}  // namespace interplay::planner
