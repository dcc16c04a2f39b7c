#pragma once
// Planner parameters (paper Section III-A; sampling after Werling et al. 2010). Nested like the
// YAML keys; defaults are the paper's.

#include <vector>

namespace interplay::planner {

/// How long the cubic speed profile takes to reach its target.
enum class SpeedTiming {
  kReach,  ///< (target - v) / a, clipped to [0.1 s, longitudinal_time_s]: the authors' generate_lon_profile
  kFixed,  ///< always longitudinal_time_s
};

struct SamplingParams {
  std::vector<double> accelerations_mps2{-5.0, -3.0, -1.0, 0.0, 1.0, 2.0, 4.0};  ///< target = v + a T
  double longitudinal_time_s = 3.0;   ///< T: targets are v + a T; the profile takes at most this long
  SpeedTiming speed_timing = SpeedTiming::kReach;
  double lateral_rate_mps = 1.5;      ///< lateral move time = clip(|d| / rate, min, max)
  double lateral_min_time_s = 0.1;
  double lateral_max_time_s = 3.0;
  double max_speed_mps = 16.0;        ///< target speeds are clipped to [0, this] (the authors: 16)
  bool cap_at_lane_limit = false;     ///< also clip targets to the lane's speed limit (the authors do not)
  double emergency_decel_mps2 = 10.0; ///< the emergency braking trajectory (the authors: 10)

  template <class V>
  void visit(V& v) {
    v.list("accelerations_mps2", accelerations_mps2, -15.0, 15.0, "m/s^2", "longitudinal targets: v + a T per candidate path");
    v.field("longitudinal_time_s", longitudinal_time_s, 0.5, 10.0, "s", "T: targets are v + a T; the speed profile takes at most this long");
    v.choice("speed_timing", speed_timing, {{"reach", SpeedTiming::kReach}, {"fixed", SpeedTiming::kFixed}},
             "reach: the profile takes (target - v) / a, clipped to [0.1, T] (the authors); fixed: always T");
    v.field("lateral_rate_mps", lateral_rate_mps, 0.1, 10.0, "m/s", "lateral move time = clip(|d| / rate, min, max)");
    v.field("lateral_min_time_s", lateral_min_time_s, 0.05, 10.0, "s", "shortest lateral move");
    v.field("lateral_max_time_s", lateral_max_time_s, 0.1, 10.0, "s", "longest lateral move");
    v.field("max_speed_mps", max_speed_mps, 1.0, 70.0, "m/s", "target speeds are clipped to [0, this] (the authors: 16)");
    v.field("cap_at_lane_limit", cap_at_lane_limit, "also clip target speeds to the lane's speed limit (the authors do not)");
    v.field("emergency_decel_mps2", emergency_decel_mps2, 1.0, 15.0, "m/s^2", "the emergency braking trajectory (the authors: 10)");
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

/// Which definitions of the seven features (docs/planner-cost.md).
enum class CostFeatures {
  kAuthors,    ///< as the authors' planner.py computes them (the default)
  kInterplay,  ///< interplay's earlier definitions (lane changes still needed, box overlap, ...)
};

struct CostParams {
  CostWeights weights;
  CostFeatures features = CostFeatures::kAuthors;
  // The authors' definitions.
  double route_length_m = 50.0;         ///< d2g and the Frenet checks use each path's first 50 m (SMARTS Waypoints(lookahead=50))
  double check_radius_m = 5.0;          ///< collision, ttc, d2a: agents farther from the plan point (Euclidean) are skipped
  double collision_s_m = 5.0;           ///< collision: |delta s| below this ...
  double collision_d_m = 2.5;           ///< ... and |delta d| below this in the path's Frenet frame; d2a's corridor
  double d2a_offset_m = 3.0;            ///< d2a = exp(-scale * clip(min distance - offset, 0, clip)^2)
  double d2a_clip_m = 20.0;
  double d2a_scale = 0.3;
  double comfort_scale = 10.0;          ///< jerk and lateral acceleration are divided by this
  // interplay's definitions.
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
    v.choice("features", features, {{"authors", CostFeatures::kAuthors}, {"interplay", CostFeatures::kInterplay}},
             "definitions of the features: authors (planner.py of the paper's code) or interplay (the earlier ones)");
    v.field("route_length_m", route_length_m, 1.0, 500.0, "m", "authors: d2g and the Frenet checks use each path's first metres (SMARTS lookahead)");
    v.field("check_radius_m", check_radius_m, 0.5, 50.0, "m", "authors: agents farther than this from the plan point are not checked");
    v.field("collision_s_m", collision_s_m, 0.1, 50.0, "m", "authors: a collision is |delta s| below this and |delta d| below collision_d_m");
    v.field("collision_d_m", collision_d_m, 0.1, 10.0, "m", "authors: lateral collision window; also d2a's corridor");
    v.field("d2a_offset_m", d2a_offset_m, 0.0, 50.0, "m", "authors: d2a = exp(-scale clip(dist - offset, 0, clip)^2)");
    v.field("d2a_clip_m", d2a_clip_m, 0.1, 1000.0, "m", "authors: upper clip of d2a's distance");
    v.field("d2a_scale", d2a_scale, 0.0, 100.0, "1/m^2", "authors: d2a's exponent scale");
    v.field("comfort_scale", comfort_scale, 0.1, 1000.0, "", "authors: jerk and lateral acceleration are divided by this");
    v.field("lane_change_distance_m", lane_change_distance_m, 0.0, 20.0, "m", "target feature: lateral metres per lane change still needed");
    v.field("unreachable_goal_m", unreachable_goal_m, 0.0, 1000.0, "m", "target feature of a path from which the goal cannot be reached");
    v.field("proximity_radius_m", proximity_radius_m, 0.5, 50.0, "m", "distance to agents: agents farther than this cost 0");
    v.field("ttc_threshold_s", ttc_threshold_s, 0.1, 20.0, "s", "times to collision below this cost (threshold - ttc)");
    v.field("agent_length_m", agent_length_m, 0.5, 20.0, "m", "predicted agents are boxes of this size");
    v.field("agent_width_m", agent_width_m, 0.5, 5.0, "m", "predicted agents' box width");
    v.field("collision_margin_m", collision_margin_m, 0.0, 5.0, "m", "added to the ego's box in the collision feature");
  }
};

/// Which lanes get candidate paths.
enum class PathLanes {
  kRoad,        ///< every lane of the ego's road reachable by permitted changes (SMARTS waypoint paths: all lanes of the road)
  kNeighbours,  ///< the ego's lane and the lanes right beside it
};

struct PlannerParams {
  SamplingParams sampling;
  CostParams cost;
  PathLanes path_lanes = PathLanes::kRoad;
  double exploration_epsilon = 0.0;  ///< probability that the safety weights are zero in a cycle

  template <class V>
  void visit(V& v) {
    v.section("sampling", sampling, "candidate trajectories (Werling et al. 2010)");
    v.section("cost", cost, "the seven-feature cost");
    v.choice("path_lanes", path_lanes, {{"road", PathLanes::kRoad}, {"neighbours", PathLanes::kNeighbours}},
             "lanes with candidate paths: road (every lane of the ego's road, as SMARTS's waypoint paths) or neighbours");
    v.field("exploration_epsilon", exploration_epsilon, 0.0, 1.0, "", "probability that a planning cycle ignores the safety terms");
  }
};

}  // namespace interplay::planner
