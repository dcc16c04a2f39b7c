#include "interplay/planner/cost.hpp"

#include <algorithm>
#include <cmath>

#include "interplay/sim/collision.hpp"

namespace interplay::planner {

namespace {
constexpr int kSteps = sim::Trajectory::kSteps;
constexpr double kDt = sim::Trajectory::kDt;

double mean_abs(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += std::abs(x);
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

// Ego-frame prediction point to the world frame.
sim::Pose2 to_world(const sim::Pose2& frame, const float* xyh) {
  const double c = std::cos(frame.heading_rad), s = std::sin(frame.heading_rad);
  return {{frame.position.x + c * xyh[0] - s * xyh[1], frame.position.y + s * xyh[0] + c * xyh[1]},
          frame.heading_rad + xyh[2]};
}
}  // namespace

std::vector<PathGoal> path_goals(const sim::Observation& obs, const sim::LaneGraph& graph, sim::LaneId goal) {
  // From where the path leads (its last lane): the lane changes still needed to reach the goal
  // lane; -1 when it cannot be reached (a wrong branch through a junction).
  std::vector<PathGoal> out;
  for (const sim::ReferencePath& path : obs.reference_paths) {
    const auto route = graph.shortest_route(path.lanes.back(), goal);
    out.push_back({route.empty() ? -1 : graph.lane_changes(route), path.lanes.back() == goal});
  }
  return out;
}

CostBreakdown evaluate(const Candidate& c, int k, const sim::Prediction& pred, const sim::Pose2& frame, const PathGoal& goal,
                       const CostParams& p, bool safety) {
  CostBreakdown b;
  const auto& pts = c.trajectory.points;
  // Metres planned past the end of a path that does not end at the goal (a dead end).
  double beyond = 0.0;
  if (!goal.ends_at_goal)
    for (double x : c.beyond_path_m) beyond = std::max(beyond, x);
  b.target = (goal.lane_changes < 0 ? p.unreachable_goal_m : goal.lane_changes * p.lane_change_distance_m) + beyond;
  double spd = 0.0;
  for (std::size_t t = 0; t < pts.size(); ++t) spd += std::abs(pts[t].speed_mps - c.speed_limit_mps[t]);
  b.speed = pts.empty() ? 0.0 : spd / static_cast<double>(pts.size());
  b.jerk = mean_abs(c.jerk_mps3);
  b.lateral_accel = mean_abs(c.lateral_accel_mps2);

  const sim::OrientedBox ego_box{{}, p.ego_length_m + p.collision_margin_m, p.ego_width_m + p.collision_margin_m};
  const double reach = 0.5 * (std::hypot(ego_box.length_m, ego_box.width_m) + std::hypot(p.agent_length_m, p.agent_width_m));
  double proximity = 0.0, ttc_cost = 0.0;
  bool collides = false;
  for (int a = 0; a < sim::Prediction::kAgents; ++a) {
    if (!pred.valid[static_cast<std::size_t>(a)]) continue;
    const float* fut = pred.at(k, a);
    for (int t = 0; t < kSteps && t < static_cast<int>(pts.size()); ++t) {
      const sim::Pose2 agent = to_world(frame, fut + 3 * t);
      const sim::Vec2 ego_p{pts[static_cast<std::size_t>(t)].x_m, pts[static_cast<std::size_t>(t)].y_m};
      const double dist = sim::distance(agent.position, ego_p);
      proximity += std::max(0.0, 1.0 - dist / p.proximity_radius_m);
      // Collision: oriented boxes (a circle test first; most pairs are far apart).
      if (!collides && dist < reach) {
        sim::OrientedBox eb = ego_box;
        eb.pose = {ego_p, pts[static_cast<std::size_t>(t)].yaw_rad};
        collides = sim::boxes_overlap(eb, {agent, p.agent_length_m, p.agent_width_m});
      }
      // Time to collision with an agent ahead in the ego's corridor, closing in.
      const double yaw = pts[static_cast<std::size_t>(t)].yaw_rad;
      const sim::Vec2 fwd = sim::unit_from_heading(yaw);
      const sim::Vec2 rel = agent.position - ego_p;
      const double ahead = sim::dot(rel, fwd), side = sim::cross(fwd, rel);
      if (ahead <= 0.0 || std::abs(side) > 0.5 * (p.ego_width_m + p.agent_width_m) + 0.3) continue;
      const float* prev = t > 0 ? fut + 3 * (t - 1) : nullptr;
      double agent_speed_along = 0.0;
      if (prev) {
        const sim::Pose2 a0 = to_world(frame, prev);
        agent_speed_along = sim::dot(agent.position - a0.position, fwd) / kDt;
      } else if (kSteps > 1) {
        const sim::Pose2 a1 = to_world(frame, fut + 3);
        agent_speed_along = sim::dot(a1.position - agent.position, fwd) / kDt;
      }
      const double closing = pts[static_cast<std::size_t>(t)].speed_mps - agent_speed_along;
      const double gap = ahead - 0.5 * (p.ego_length_m + p.agent_length_m);
      if (closing <= 0.0) continue;
      const double ttc = std::max(gap, 0.0) / closing;
      ttc_cost = std::max(ttc_cost, std::max(0.0, p.ttc_threshold_s - ttc));
    }
  }
  b.distance_to_agents = pts.empty() ? 0.0 : proximity / static_cast<double>(pts.size());
  b.time_to_collision = ttc_cost;
  b.collision = collides ? 1.0 : 0.0;
  const CostWeights& w = p.weights;
  b.total = w.target * b.target + w.speed * b.speed + w.jerk * b.jerk + w.lateral_accel * b.lateral_accel;
  if (safety)
    b.total += w.distance_to_agents * b.distance_to_agents + w.time_to_collision * b.time_to_collision +
               w.collision * b.collision;
  return b;
}

}  // namespace interplay::planner
