#include "interplay/sim/ego_driver.hpp"

#include <algorithm>
#include <cmath>

#include "interplay/sim/polynomial.hpp"
#include "interplay/sim/reference_path.hpp"

namespace interplay::sim {

Trajectory rule_based_plan(World& world) {
  Trajectory plan;
  if (!world.has_ego()) return plan;
  const DriverDecision dec = world.ego_rule_decision();
  const EgoState ego = world.ego_state();
  const LaneGraph& g = world.scenario().graph;
  const auto self = [&] {
    for (const AgentState& a : world.agents())
      if (a.is_ego) return a;
    return AgentState{};
  }();
  if (self.lane == kNoLane || dec.target_lane == kNoLane) return plan;  // off the road: brake
  const std::vector<LaneId>& route = world.scenario().ego.route;
  const double centre_s = g.project_on_lane(dec.target_lane, ego.pose.position).s_m;
  const ReferencePath path = build_reference_path(g, dec.target_lane, centre_s, 5.0, 80.0, &route);
  const FrenetCoord here = path.line.project(ego.pose.position);
  // Lateral: a quintic from the current offset and lateral speed to the target lane's centre, so
  // that replanning every step continues the motion instead of restarting it from rest.
  const double d0 = here.d_m;
  const double heading_error = wrap_angle(ego.pose.heading_rad - path.line.heading(here.s_m));
  const double dd0 = ego.speed_mps * std::sin(heading_error);
  const double t_lat = std::clamp(std::abs(d0) / 1.1, 0.8, 3.0);
  const Polynomial1d lateral = Polynomial1d::quintic(d0, dd0, 0.0, 0.0, 0.0, 0.0, t_lat);
  double v = ego.speed_mps, s = here.s_m;
  const double dt = Trajectory::kDt;
  for (int k = 1; k <= Trajectory::kSteps; ++k) {
    const double limit = path.speed_limit_at(g, s);
    const double v_next = std::clamp(v + dec.accel_mps2 * dt, 0.0, std::max(limit, v));
    s += 0.5 * (v + v_next) * dt;
    v = v_next;
    const double tk = k * dt;
    const double d = tk < t_lat ? lateral.position(tk) : 0.0;
    const double d_rate = tk < t_lat ? lateral.velocity(tk) : 0.0;
    const Pose2 p = path.line.pose(s, d);
    TrajectoryPoint q;
    q.x_m = p.position.x;
    q.y_m = p.position.y;
    q.yaw_rad = wrap_angle(p.heading_rad + std::atan2(d_rate, std::max(v, 0.5)));
    q.speed_mps = v;
    q.lateral_speed_mps = d_rate;
    plan.points.push_back(q);
  }
  return plan;
}

}  // namespace interplay::sim
