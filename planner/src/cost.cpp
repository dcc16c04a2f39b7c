#include "interplay/planner/cost.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <optional>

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

// check_comfort's finite differences over consecutive points: |longitudinal jerk| (one per four
// points, the last of them at index t + 3) and |lateral acceleration| (one per three points).
struct ComfortTerms {
  std::vector<double> jerk, lateral;
};
ComfortTerms comfort_terms(const std::vector<sim::TrajectoryPoint>& pts) {
  ComfortTerms ct;
  const std::size_t n = pts.size();
  if (n < 4) return ct;
  std::vector<double> yaw(n);
  for (std::size_t t = 0; t + 1 < n; ++t) yaw[t] = std::atan2(pts[t + 1].y_m - pts[t].y_m, pts[t + 1].x_m - pts[t].x_m);
  yaw[n - 1] = yaw[n - 2];
  std::vector<double> lon(n - 1), lat(n - 1);
  for (std::size_t t = 0; t + 1 < n; ++t) {
    const double vx = (pts[t + 1].x_m - pts[t].x_m) / kDt, vy = (pts[t + 1].y_m - pts[t].y_m) / kDt;
    const double th = yaw[t + 1];
    lon[t] = vx * std::cos(th) + vy * std::sin(th);
    lat[t] = vy * std::cos(th) - vx * std::sin(th);
  }
  for (std::size_t t = 0; t + 3 < n; ++t) ct.jerk.push_back(std::abs(((lon[t + 2] - lon[t + 1]) - (lon[t + 1] - lon[t])) / (kDt * kDt)));
  for (std::size_t t = 0; t + 2 < n; ++t) ct.lateral.push_back(std::abs((lat[t + 1] - lat[t]) / kDt));
  return ct;
}

// Sum of v[from..] in order.
double sum(const std::vector<double>& v, std::size_t from) {
  double s = 0.0;
  for (std::size_t i = from; i < v.size(); ++i) s += v[i];
  return s;
}

// check_collision's loop: the first step with an agent inside the Frenet window, and the nearest
// agent in the lateral corridor up to it. `ego_at(t)`: the ego's point at step t, with its path
// coordinates ego_s[t], ego_d[t]; `agent_at(t, a)`: agent a at step t, if present.
struct FrenetCheck {
  bool collides = false;
  int step = -1;
  double nearest = 100.0;  // theirs: dist = [100] when no agent is in the corridor
};
template <class EgoAt, class AgentAt>
FrenetCheck frenet_check(int steps, EgoAt ego_at, const std::vector<double>& ego_s, const std::vector<double>& ego_d, int agents,
                         AgentAt agent_at, const sim::ReferencePath& path, double s_first, double s_last, const CostParams& p) {
  FrenetCheck r;
  for (int t = 0; t < steps && !r.collides; ++t) {
    const sim::Vec2 ego_p = ego_at(t);
    for (int a = 0; a < agents; ++a) {
      const std::optional<sim::Vec2> agent = agent_at(t, a);
      if (!agent) continue;
      const double dist = sim::distance(*agent, ego_p);
      if (dist > p.check_radius_m) continue;
      const sim::FrenetCoord f = path.line.project(*agent);
      if (f.s_m <= s_first || f.s_m >= s_last) continue;
      const double ds = std::abs(ego_s[static_cast<std::size_t>(t)] - f.s_m);
      const double dd = std::abs(ego_d[static_cast<std::size_t>(t)] - f.d_m);
      if (ds < p.collision_s_m && dd < p.collision_d_m) {
        r.collides = true;
        r.step = t;
      }
      if (dd < p.collision_d_m) r.nearest = std::min(r.nearest, dist);
    }
  }
  return r;
}
}  // namespace

std::vector<PathGoal> path_goals(const sim::Observation& obs, const sim::LaneGraph& graph, sim::LaneId goal,
                                 sim::Vec2 goal_point, double route_length_m) {
  std::vector<PathGoal> out;
  double best = std::numeric_limits<double>::infinity();
  for (const sim::ReferencePath& path : obs.reference_paths) {
    PathGoal g;
    // interplay: from where the path leads (its last lane), the lane changes still needed to
    // reach the goal lane; -1 when it cannot be reached (a wrong branch through a junction).
    const auto route = graph.shortest_route(path.lanes.back(), goal);
    g.lane_changes = route.empty() ? -1 : graph.lane_changes(route);
    g.ends_at_goal = path.lanes.back() == goal;
    // authors (check_dist_to_goal): the closest the path's first metres come to the goal, on the
    // 0.1 m spacing of their spline course; past the path's end it goes straight on.
    const double s0 = path.line.project(obs.frame.position).s_m;
    double closest = std::numeric_limits<double>::infinity();
    const int n = static_cast<int>(std::ceil(route_length_m / 0.1));
    for (int i = 0; i <= n; ++i)
      closest = std::min(closest, sim::distance(path.line.pose(s0 + 0.1 * i, 0.0, true).position, goal_point));
    g.goal_distance_m = closest;
    best = std::min(best, closest);
    out.push_back(g);
  }
  for (PathGoal& g : out) g.goal_distance_m -= best;
  return out;
}

namespace {

// interplay's earlier definitions (below; docs/planner-cost.md says how they differ).
CostBreakdown evaluate_interplay(const Candidate& c, int k, const sim::Prediction& pred, const sim::Pose2& frame,
                                 const PathGoal& goal, const CostParams& p);

// The authors' definitions (planner.py: calculate_cost and its checks).
CostBreakdown evaluate_authors(const Candidate& c, int k, const sim::Prediction& pred, const sim::Pose2& frame,
                               const sim::ReferencePath& path, const PathGoal& goal, const CostParams& p) {
  CostBreakdown b;
  const auto& pts = c.trajectory.points;
  const std::size_t n = pts.size();
  b.target = goal.goal_distance_m;
  // check_speed / speed_limit: one limit, the one where the ego is (theirs: the first waypoint's).
  const double limit = c.speed_limit_mps.empty() ? 0.0 : c.speed_limit_mps.front();
  if (n > 0 && limit > 0.0) {
    double spd = 0.0;
    for (const auto& q : pts) spd += std::abs(q.speed_mps - limit);
    b.speed = spd / static_cast<double>(n) / limit;
  }
  // check_comfort: finite differences of the plan's positions, headings from consecutive points
  // (the last repeated), as calculate_global_trajectory makes them.
  if (n >= 4) {
    const ComfortTerms ct = comfort_terms(pts);
    b.jerk = sum(ct.jerk, 0) / static_cast<double>(n - 3) / p.comfort_scale;
    b.lateral_accel = sum(ct.lateral, 0) / static_cast<double>(n - 2) / p.comfort_scale;
  }
  // check_collision: step by step until the first collision; agents within the check radius
  // whose projection falls inside the path's first metres (not at either end) are compared in
  // the path's Frenet frame.
  const double s_first = c.start_s_m, s_last = std::min(c.start_s_m + p.route_length_m, path.line.length_m());
  const FrenetCheck fc = frenet_check(
      std::min(kSteps, static_cast<int>(n)), [&](int t) { return sim::Vec2{pts[static_cast<std::size_t>(t)].x_m, pts[static_cast<std::size_t>(t)].y_m}; },
      c.path_s_m, c.path_d_m, sim::Prediction::kAgents,
      [&](int t, int a) -> std::optional<sim::Vec2> {
        if (!pred.valid[static_cast<std::size_t>(a)]) return std::nullopt;
        return to_world(frame, pred.at(k, a) + 3 * t).position;
      },
      path, s_first, s_last, p);
  const bool collides = fc.collides;
  const int collision_step = fc.step;
  const double nearest = fc.nearest;
  const double m = std::clamp(nearest - p.d2a_offset_m, 0.0, p.d2a_clip_m);
  b.distance_to_agents = std::exp(-p.d2a_scale * m * m);
  b.time_to_collision = collides ? 1.0 - (collision_step + 1) * kDt / 3.0 : 0.0;
  b.collision = collides ? 1.0 : 0.0;
  return b;
}

}  // namespace

CostBreakdown evaluate(const Candidate& c, int k, const sim::Prediction& pred, const sim::Pose2& frame,
                       const sim::ReferencePath& path, const PathGoal& goal, const CostParams& p, bool safety) {
  CostBreakdown b = p.features == CostFeatures::kAuthors ? evaluate_authors(c, k, pred, frame, path, goal, p)
                                                         : evaluate_interplay(c, k, pred, frame, goal, p);
  const CostWeights& w = p.weights;
  b.total = w.target * b.target + w.speed * b.speed + w.jerk * b.jerk + w.lateral_accel * b.lateral_accel;
  if (safety)
    b.total += w.distance_to_agents * b.distance_to_agents + w.time_to_collision * b.time_to_collision +
               w.collision * b.collision;
  return b;
}

namespace {

CostBreakdown evaluate_interplay(const Candidate& c, int k, const sim::Prediction& pred, const sim::Pose2& frame,
                                      const PathGoal& goal, const CostParams& p) {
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
  return b;
}

}  // namespace

CostBreakdown segment_cost(const ExecutedSegment& seg, const sim::ReferencePath& path, const PathGoal& goal, const CostParams& p) {
  if (seg.history < 1 || static_cast<int>(seg.states.size()) <= seg.history)
    throw std::invalid_argument("segment_cost: need at least one state before the segment and one executed step");
  const std::size_t h = static_cast<std::size_t>(seg.history);
  const std::size_t executed = seg.states.size() - h;
  if (seg.speed_limit_mps.size() != executed || seg.agents.size() != executed)
    throw std::invalid_argument("segment_cost: one speed limit and one agent list per executed step");
  CostBreakdown b;
  b.target = goal.goal_distance_m;
  double spd = 0.0;
  for (std::size_t t = 0; t < executed; ++t) {
    const double limit = seg.speed_limit_mps[t];
    if (limit > 0.0) spd += std::abs(seg.states[h + t].speed_mps - limit) / limit;
  }
  b.speed = spd / static_cast<double>(executed);
  // The terms whose last point is an executed state (the history supplies the earlier points).
  const ComfortTerms ct = comfort_terms(seg.states);
  const std::size_t jerk_from = h >= 3 ? h - 3 : 0, lat_from = h >= 2 ? h - 2 : 0;
  if (ct.jerk.size() > jerk_from) b.jerk = sum(ct.jerk, jerk_from) / static_cast<double>(ct.jerk.size() - jerk_from) / p.comfort_scale;
  if (ct.lateral.size() > lat_from)
    b.lateral_accel = sum(ct.lateral, lat_from) / static_cast<double>(ct.lateral.size() - lat_from) / p.comfort_scale;
  // The realised neighbours against the executed states, in the path's Frenet frame.
  std::vector<double> ego_s(executed), ego_d(executed);
  for (std::size_t t = 0; t < executed; ++t) {
    const sim::FrenetCoord f = path.line.project({seg.states[h + t].x_m, seg.states[h + t].y_m});
    ego_s[t] = f.s_m;
    ego_d[t] = f.d_m;
  }
  const double s_first = path.line.project({seg.states[h - 1].x_m, seg.states[h - 1].y_m}).s_m;
  const double s_last = std::min(s_first + p.route_length_m, path.line.length_m());
  int agents = 0;
  for (const auto& step : seg.agents) agents = std::max(agents, static_cast<int>(step.size()));
  const FrenetCheck fc = frenet_check(
      static_cast<int>(executed), [&](int t) { return sim::Vec2{seg.states[h + static_cast<std::size_t>(t)].x_m, seg.states[h + static_cast<std::size_t>(t)].y_m}; },
      ego_s, ego_d, agents,
      [&](int t, int a) -> std::optional<sim::Vec2> {
        const auto& step = seg.agents[static_cast<std::size_t>(t)];
        if (a >= static_cast<int>(step.size())) return std::nullopt;
        return step[static_cast<std::size_t>(a)];
      },
      path, s_first, s_last, p);
  const double m = std::clamp(fc.nearest - p.d2a_offset_m, 0.0, p.d2a_clip_m);
  b.distance_to_agents = std::exp(-p.d2a_scale * m * m);
  b.time_to_collision = fc.collides ? 1.0 - (fc.step + 1) * kDt / 3.0 : 0.0;
  b.collision = seg.collided ? 1.0 : 0.0;
  const CostWeights& w = p.weights;
  b.total = w.target * b.target + w.speed * b.speed + w.jerk * b.jerk + w.lateral_accel * b.lateral_accel +
            w.distance_to_agents * b.distance_to_agents + w.time_to_collision * b.time_to_collision + w.collision * b.collision;
  return b;
}

}  // namespace interplay::planner
