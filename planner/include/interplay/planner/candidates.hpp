#pragma once
// Candidate trajectories: per reference path and longitudinal target, a cubic speed profile and a
// quintic lateral move in the path's Frenet frame, converted to 30 Cartesian points at 0.1 s.

#include <vector>

#include "interplay/planner/params.hpp"
#include "interplay/sim/ego_model.hpp"
#include "interplay/sim/lane_graph.hpp"
#include "interplay/sim/observation.hpp"
#include "interplay/sim/prediction.hpp"
#include "interplay/sim/trajectory.hpp"

namespace interplay::planner {

struct Candidate {
  sim::Trajectory trajectory;      ///< world frame
  int path = -1;                   ///< index into the observation's reference paths
  double accel_option_mps2 = 0.0;  ///< the sampled acceleration (0 for emergency braking)
  double target_speed_mps = 0.0;
  bool emergency = false;
  // Per step, for the cost: longitudinal jerk, lateral acceleration, speed limit, and how far past
  // the end of its reference path the point lies (0 while on it).
  std::vector<double> jerk_mps3, lateral_accel_mps2, speed_limit_mps, beyond_path_m;
  // Per step, the point's Frenet coordinates on its path (s on the path's line, d left +), and
  // the ego's s on that path when the candidate was made.
  std::vector<double> path_s_m, path_d_m;
  double start_s_m = 0.0;
};

/// Every candidate of one planning cycle (the emergency braking trajectory last).
std::vector<Candidate> generate_candidates(const sim::Observation& observation, const sim::EgoState& ego,
                                           const sim::LaneGraph& graph, const SamplingParams& params);

/// The reference path the ego at `position` is on: the one with the smallest |d| (-1: none).
int occupied_path(const sim::Observation& observation, sim::Vec2 position);

/// The generator's trajectory on reference path `path` to the target speed `target_mps` (at least
/// 0): the cubic speed profile over longitudinal_time_s and the quintic lateral move to the path,
/// as generate_candidates makes them (without its clipping to max_speed_mps). The RL baselines'
/// actions (learn/driving_env.hpp); every unclipped planner candidate is one of them.
Candidate candidate_to_speed(const sim::Observation& observation, const sim::EgoState& ego, const sim::LaneGraph& graph,
                             const SamplingParams& params, int path, double target_mps);

/// The candidates' plans in the ego frame (the predictor's input), K x 30 x 5.
sim::PlanBatch to_plan_batch(const std::vector<Candidate>& candidates, const sim::Pose2& ego_frame);

}  // namespace interplay::planner
