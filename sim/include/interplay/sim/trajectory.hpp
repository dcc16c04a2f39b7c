#pragma once
// Ego plans: 30 states at 0.1 s (the paper's 3 s horizon).

#include <vector>

#include "interplay/sim/geometry.hpp"

namespace interplay::sim {

/// One planned state (world frame).
struct TrajectoryPoint {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
  double speed_mps = 0.0;
  double lateral_speed_mps = 0.0;  ///< in the reference path's frame
};

/// Planned states at t = dt, 2 dt, ... (the current state is not included).
struct Trajectory {
  static constexpr int kSteps = 30;
  static constexpr double kDt = 0.1;
  std::vector<TrajectoryPoint> points;
};

}  // namespace interplay::sim
