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

  template <class V>
  void visit(V& v) {
    v.list("accelerations_mps2", accelerations_mps2, -15.0, 15.0, "m/s^2", "longitudinal targets: v + a T per candidate path");
    v.field("longitudinal_time_s", longitudinal_time_s, 0.5, 10.0, "s", "the cubic speed profile reaches its target in this time");
    v.field("lateral_rate_mps", lateral_rate_mps, 0.1, 10.0, "m/s", "lateral move time = clip(|d| / rate, min, max)");
    v.field("lateral_min_time_s", lateral_min_time_s, 0.05, 10.0, "s", "shortest lateral move");
    v.field("lateral_max_time_s", lateral_max_time_s, 0.1, 10.0, "s", "longest lateral move");
    v.field("max_speed_mps", max_speed_mps, 1.0, 70.0, "m/s", "target speeds are clipped to [0, min(this, lane limit)]");
    v.field("emergency_decel_mps2", emergency_decel_mps2, 1.0, 15.0, "m/s^2", "the emergency braking trajectory");
  }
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

  template <class V>
  void visit(V& v) {
    v.field("target", target, 0.0, 1000.0, "", "distance of the path to the goal");
    v.field("speed", speed, 0.0, 1000.0, "", "speed deviation from the limit");
    v.field("jerk", jerk, 0.0, 1000.0, "", "longitudinal jerk");
    v.field("lateral_accel", lateral_accel, 0.0, 1000.0, "", "lateral acceleration");
    v.field("distance_to_agents", distance_to_agents, 0.0, 1000.0, "", "proximity to predicted agents (safety)");
    v.field("time_to_collision", time_to_collision, 0.0, 1000.0, "", "time to collision (safety)");
    v.field("collision", collision, 0.0, 1000.0, "", "predicted collision (safety)");
  }
};

struct CostParams {
  CostWeights weights;
  double lane_change_distance_m = 3.2;  ///< f_target: lateral metres per lane change still needed
  double unreachable_goal_m = 50.0;     ///< f_target of a path from which the goal cannot be reached (a wrong branch)
  double proximity_radius_m = 6.0;      ///< f_d2a: agents farther than this (centre to centre) cost 0
  double ttc_threshold_s = 3.0;         ///< f_ttc: times to collision below this cost (threshold - ttc)
  double ego_length_m = 3.68;          ///< the ego's box: plan() takes it from the scenario (not a configuration key)
  double ego_width_m = 1.47;
  double agent_length_m = 5.0;          ///< predicted agents are boxes of this size (SUMO's cars)
  double agent_width_m = 2.0;
  double collision_margin_m = 0.2;      ///< added to the ego's box in the collision feature

  template <class V>
  void visit(V& v) {
    v.section("weights", weights, "weights of the seven features (the paper's)");
    v.field("lane_change_distance_m", lane_change_distance_m, 0.0, 20.0, "m", "target feature: lateral metres per lane change still needed");
    v.field("unreachable_goal_m", unreachable_goal_m, 0.0, 1000.0, "m", "target feature of a path from which the goal cannot be reached");
    v.field("proximity_radius_m", proximity_radius_m, 0.5, 50.0, "m", "distance to agents: agents farther than this cost 0");
    v.field("ttc_threshold_s", ttc_threshold_s, 0.1, 20.0, "s", "times to collision below this cost (threshold - ttc)");
    v.field("agent_length_m", agent_length_m, 0.5, 20.0, "m", "predicted agents are boxes of this size");
    v.field("agent_width_m", agent_width_m, 0.5, 5.0, "m", "predicted agents' box width");
    v.field("collision_margin_m", collision_margin_m, 0.0, 5.0, "m", "added to the ego's box in the collision feature");
  }
};

struct PlannerParams {
  SamplingParams sampling;
  CostParams cost;
  double exploration_epsilon = 0.0;  ///< probability that the safety weights are zero in a cycle

  template <class V>
  void visit(V& v) {
    v.section("sampling", sampling, "candidate trajectories (Werling et al. 2010)");
    v.section("cost", cost, "the seven-feature cost");
    v.field("exploration_epsilon", exploration_epsilon, 0.0, 1.0, "", "probability that a planning cycle ignores the safety terms");
  }
};

}  // namespace interplay::planner
