#pragma once
// How the ego executes a trajectory: a kinematic bicycle with a tracking controller and actuator
// limits (default), or the paper's simulator's exact target pose (SMARTS).

#include "interplay/sim/geometry.hpp"
#include "interplay/sim/trajectory.hpp"

namespace interplay::sim {

struct EgoState {
  Pose2 pose;               ///< centre of the ego's box
  double speed_mps = 0.0;
  double accel_mps2 = 0.0;
  double steer_rad = 0.0;   ///< front wheel angle (bicycle mode)
  double yaw_rate_rps = 0.0;
};

struct EgoExecutionParams {
  enum class Mode { kBicycle, kTargetPose };
  Mode mode = Mode::kBicycle;
  double wheelbase_m = 2.5;          ///< bicycle: axle distance, 1.5..4
  double max_accel_mps2 = 4.0;       ///< actuator limit, 0.5..10
  double max_decel_mps2 = 9.0;       ///< actuator limit, 0.5..12
  double max_steer_rad = 0.6;        ///< front wheel limit, 0.1..1.2
  double max_steer_rate_rps = 1.2;   ///< steering rate limit, 0.1..10
  double max_step_m = 2.8;           ///< target-pose mode: move cap per step (28 m/s at 0.1 s)

  template <class V>
  void visit(V& v) {
    v.choice("mode", mode, {{"bicycle", Mode::kBicycle}, {"target-pose", Mode::kTargetPose}},
             "bicycle: kinematic bicycle with pure pursuit; target-pose: SMARTS's exact next pose");
    v.field("wheelbase_m", wheelbase_m, 1.5, 4.0, "m", "bicycle: axle distance");
    v.field("max_accel_mps2", max_accel_mps2, 0.5, 10.0, "m/s^2", "bicycle: actuator limit");
    v.field("max_decel_mps2", max_decel_mps2, 0.5, 12.0, "m/s^2", "bicycle: actuator limit");
    v.field("max_steer_rad", max_steer_rad, 0.1, 1.2, "rad", "bicycle: front wheel angle limit");
    v.field("max_steer_rate_rps", max_steer_rate_rps, 0.1, 10.0, "rad/s", "bicycle: steering rate limit");
    v.field("max_step_m", max_step_m, 0.1, 10.0, "m", "target-pose: move cap per step (28 m/s at 0.1 s)");
  }
};

/// Advances the ego by dt following `plan` (its first point is the target at t + dt).
/// Bicycle: speed tracks the plan's next speed within the acceleration limits; steering is pure
/// pursuit on the plan's path within the steering and rate limits (rear-axle kinematics). Target
/// pose: the next pose exactly, its move capped at max_step_m. An empty plan brakes to a stop.
EgoState execute_plan(const EgoState& ego, const Trajectory& plan, const EgoExecutionParams& params, double dt_s);

}  // namespace interplay::sim
