#include "interplay/sim/ego_model.hpp"

#include <algorithm>
#include <cmath>

namespace interplay::sim {

namespace {

EgoState brake(const EgoState& ego, const EgoExecutionParams& p, double dt) {
  EgoState out = ego;
  const double a = -std::min(p.max_decel_mps2, ego.speed_mps / dt);
  const double v = std::max(0.0, ego.speed_mps + a * dt);
  const double ds = 0.5 * (ego.speed_mps + v) * dt;
  out.pose.position = ego.pose.position + unit_from_heading(ego.pose.heading_rad) * ds;
  out.speed_mps = v;
  out.accel_mps2 = a;
  out.yaw_rate_rps = 0.0;
  return out;
}

EgoState target_pose(const EgoState& ego, const Trajectory& plan, const EgoExecutionParams& p, double dt) {
  const TrajectoryPoint& t = plan.points.front();
  EgoState out = ego;
  Vec2 step = Vec2{t.x_m, t.y_m} - ego.pose.position;
  const double len = norm(step);
  if (len > p.max_step_m) step = step * (p.max_step_m / len);
  out.pose.position = ego.pose.position + step;
  out.pose.heading_rad = t.yaw_rad;
  out.speed_mps = std::max(0.0, t.speed_mps);
  out.accel_mps2 = (out.speed_mps - ego.speed_mps) / dt;
  out.yaw_rate_rps = wrap_angle(t.yaw_rad - ego.pose.heading_rad) / dt;
  return out;
}

EgoState bicycle(const EgoState& ego, const Trajectory& plan, const EgoExecutionParams& p, double dt) {
  // Speed: reach the plan's next speed if the actuators allow.
  const double v_target = std::max(0.0, plan.points.front().speed_mps);
  const double a = std::clamp((v_target - ego.speed_mps) / dt, -p.max_decel_mps2, p.max_accel_mps2);

  // Steering: pure pursuit (Coulter 1992) from the rear axle to the plan point one lookahead away.
  const Vec2 heading = unit_from_heading(ego.pose.heading_rad);
  const Vec2 rear = ego.pose.position - heading * (0.5 * p.wheelbase_m);
  const double lookahead = std::clamp(0.8 * std::max(ego.speed_mps, v_target), 2.5, 20.0) + 0.5 * p.wheelbase_m;
  Vec2 goal{plan.points.back().x_m, plan.points.back().y_m};
  for (const TrajectoryPoint& q : plan.points) {
    const Vec2 c{q.x_m, q.y_m};
    if (distance(c, rear) >= lookahead) {
      goal = c;
      break;
    }
  }
  const Vec2 to_goal = goal - rear;
  const double ld = std::max(norm(to_goal), 1e-3);
  const double alpha = std::atan2(cross(heading, to_goal), dot(heading, to_goal));
  double steer_cmd = std::atan2(2.0 * p.wheelbase_m * std::sin(alpha), ld);
  if (ld < 0.5) steer_cmd = ego.steer_rad;  // nothing ahead to pursue
  steer_cmd = std::clamp(steer_cmd, -p.max_steer_rad, p.max_steer_rad);
  const double max_delta = p.max_steer_rate_rps * dt;
  const double steer = std::clamp(steer_cmd, ego.steer_rad - max_delta, ego.steer_rad + max_delta);

  // Rear-axle kinematic bicycle, integrated at the mean speed of the step.
  const double v_end = std::max(0.0, ego.speed_mps + a * dt);
  const double v_mean = 0.5 * (ego.speed_mps + v_end);
  const double yaw_rate = v_mean * std::tan(steer) / p.wheelbase_m;
  const double yaw_mid = ego.pose.heading_rad + 0.5 * yaw_rate * dt;
  const Vec2 rear_end = rear + unit_from_heading(yaw_mid) * (v_mean * dt);
  EgoState out;
  out.pose.heading_rad = wrap_angle(ego.pose.heading_rad + yaw_rate * dt);
  out.pose.position = rear_end + unit_from_heading(out.pose.heading_rad) * (0.5 * p.wheelbase_m);
  out.speed_mps = v_end;
  out.accel_mps2 = (v_end - ego.speed_mps) / dt;
  out.steer_rad = steer;
  out.yaw_rate_rps = yaw_rate;
  return out;
}

}  // namespace

EgoState execute_plan(const EgoState& ego, const Trajectory& plan, const EgoExecutionParams& params, double dt) {
  if (plan.points.empty()) return brake(ego, params, dt);
  if (params.mode == EgoExecutionParams::Mode::kTargetPose) return target_pose(ego, plan, params, dt);
  return bicycle(ego, plan, params, dt);
}

}  // namespace interplay::sim
