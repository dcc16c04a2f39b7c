#include "interplay/planner/candidates.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "interplay/sim/polynomial.hpp"
#include "interplay/sim/prediction.hpp"

namespace interplay::planner {

namespace {

constexpr int kSteps = sim::Trajectory::kSteps;
constexpr double kDt = sim::Trajectory::kDt;

// Samples one candidate on `path` from the Frenet start state: longitudinal speed profile `lon`
// (a polynomial in time whose derivative is the speed), lateral profile `lat` until t_lat.
Candidate sample(const sim::ReferencePath& path, const sim::LaneGraph& graph, double s0,
                 const sim::Polynomial1d& lon, const sim::Polynomial1d& lat, double t_lat, bool clamp_stop) {
  Candidate c;
  c.trajectory.points.reserve(kSteps);
  c.jerk_mps3.reserve(kSteps);
  double s = s0, v_prev = std::max(0.0, lon.velocity(0.0));
  for (int k = 1; k <= kSteps; ++k) {
    const double t = k * kDt;
    double v = lon.velocity(t);
    if (clamp_stop) v = std::max(v, 0.0);
    s += 0.5 * (v_prev + v) * kDt;  // trapezoid of the (clamped) speed: exact for the cubic within 1e-4 m
    v_prev = v;
    const double d = t < t_lat ? lat.position(t) : lat.position(t_lat);
    const double dd = t < t_lat ? lat.velocity(t) : 0.0;
    const double ddd = t < t_lat ? lat.acceleration(t) : 0.0;
    const sim::Pose2 p = path.line.pose(s, d, true);
    sim::TrajectoryPoint q;
    q.x_m = p.position.x;
    q.y_m = p.position.y;
    q.yaw_rad = sim::wrap_angle(p.heading_rad + std::atan2(dd, std::max(v, 0.5)));
    q.speed_mps = v;
    q.lateral_speed_mps = dd;
    c.trajectory.points.push_back(q);
    c.jerk_mps3.push_back(t <= lon.duration() ? lon.jerk(t) : 0.0);
    c.lateral_accel_mps2.push_back(v * v * path.line.curvature(s) + ddd);
    c.speed_limit_mps.push_back(path.speed_limit_at(graph, s));
    c.beyond_path_m.push_back(std::max(0.0, s - path.line.length_m()));
    c.path_s_m.push_back(s);
    c.path_d_m.push_back(d);
  }
  c.start_s_m = s0;
  return c;
}

}  // namespace

namespace {

// Where the ego starts on one path: its Frenet coordinates, speed along and across the path, the
// speed cap and the quintic lateral move to the path centre.
struct PathStart {
  sim::FrenetCoord f;
  double v0 = 0.0, v_max = 0.0, t_lat = 0.0;
  sim::Polynomial1d lat;
};

PathStart start_on(const sim::ReferencePath& path, const sim::EgoState& ego, const sim::LaneGraph& graph, const SamplingParams& p) {
  PathStart st;
  st.f = path.line.project(ego.pose.position);
  const double dpsi = sim::wrap_angle(ego.pose.heading_rad - path.line.heading(st.f.s_m));
  st.v0 = ego.speed_mps * std::cos(dpsi);
  const double dd0 = ego.speed_mps * std::sin(dpsi);
  st.v_max = p.cap_at_lane_limit ? std::min(p.max_speed_mps, path.speed_limit_at(graph, st.f.s_m)) : p.max_speed_mps;
  // Quintic lateral move to the path centre: x(0) = d, x'(0) = d', x''(0) = 0, zero at T.
  st.t_lat = std::clamp(std::abs(st.f.d_m) / p.lateral_rate_mps, p.lateral_min_time_s, p.lateral_max_time_s);
  st.lat = sim::Polynomial1d::quintic(st.f.d_m, dd0, 0.0, 0.0, 0.0, 0.0, st.t_lat);
  return st;
}

// Cubic speed: v(0) = v0, v'(0) = a0, v(T) = target, v'(T) = 0; then constant.
Candidate to_target(const sim::ReferencePath& path, const sim::LaneGraph& graph, const PathStart& st, const sim::EgoState& ego,
                    double target, double t_lon, int path_index) {
  const sim::Polynomial1d lon = sim::Polynomial1d::cubic_speed(0.0, st.v0, ego.accel_mps2, target, t_lon);
  Candidate c = sample(path, graph, st.f.s_m, lon, st.lat, st.t_lat, true);
  c.path = path_index;
  c.target_speed_mps = target;
  return c;
}

}  // namespace

int occupied_path(const sim::Observation& obs, sim::Vec2 position) {
  int own = -1;
  double own_abs_d = 1e9;
  for (int k = 0; k < static_cast<int>(obs.reference_paths.size()); ++k) {
    const double d = std::abs(obs.reference_paths[static_cast<std::size_t>(k)].line.project(position).d_m);
    if (d < own_abs_d) {
      own_abs_d = d;
      own = k;
    }
  }
  return own;
}

Candidate candidate_to_speed(const sim::Observation& obs, const sim::EgoState& ego, const sim::LaneGraph& graph,
                             const SamplingParams& p, int path, double target_mps) {
  if (path < 0 || path >= static_cast<int>(obs.reference_paths.size()))
    throw std::out_of_range("candidate_to_speed: no reference path " + std::to_string(path));
  const sim::ReferencePath& ref = obs.reference_paths[static_cast<std::size_t>(path)];
  return to_target(ref, graph, start_on(ref, ego, graph, p), ego, std::max(0.0, target_mps), p.longitudinal_time_s, path);
}

std::vector<Candidate> generate_candidates(const sim::Observation& obs, const sim::EgoState& ego,
                                           const sim::LaneGraph& graph, const SamplingParams& p) {
  std::vector<Candidate> out;
  const int own_path = std::max(0, occupied_path(obs, ego.pose.position));
  for (int k = 0; k < static_cast<int>(obs.reference_paths.size()); ++k) {
    const sim::ReferencePath& path = obs.reference_paths[static_cast<std::size_t>(k)];
    const PathStart st = start_on(path, ego, graph, p);
    for (double a : p.accelerations_mps2) {
      const double target = std::clamp(st.v0 + a * p.longitudinal_time_s, 0.0, std::max(st.v_max, 0.0));
      // The authors reach the target in (target - v) / a (rounded to 1 ms as they do), at least
      // 0.1 s: braking to a stop from 10 m/s at -5 m/s^2 takes 2 s, not 3.
      double t_lon = p.longitudinal_time_s;
      if (p.speed_timing == SpeedTiming::kReach && a != 0.0)
        t_lon = std::clamp(std::round((target - st.v0) / a * 1000.0) / 1000.0, 0.1, p.longitudinal_time_s);
      Candidate c = to_target(path, graph, st, ego, target, t_lon, k);
      c.accel_option_mps2 = a;
      out.push_back(std::move(c));
    }
  }
  // Emergency braking on the lane the ego is in, holding its offset.
  if (!obs.reference_paths.empty()) {
    const sim::ReferencePath& path = obs.reference_paths[static_cast<std::size_t>(own_path)];
    const sim::FrenetCoord f = path.line.project(ego.pose.position);
    const double v0 = std::max(0.0, ego.speed_mps);
    const double t_stop = v0 / p.emergency_decel_mps2;
    // v(t) = v0 - b t until it stops: the quartic with constant deceleration (zero jerk).
    const sim::Polynomial1d lon = sim::Polynomial1d::quartic_velocity(0.0, v0, -p.emergency_decel_mps2, 0.0,
                                                                      -p.emergency_decel_mps2, std::max(t_stop, 1e-3));
    const sim::Polynomial1d lat = sim::Polynomial1d::quintic(f.d_m, 0.0, 0.0, f.d_m, 0.0, 0.0, 1.0);
    Candidate c = sample(path, graph, f.s_m, lon, lat, 1.0, true);
    c.path = own_path;
    c.emergency = true;
    out.push_back(std::move(c));
  }
  return out;
}

sim::PlanBatch to_plan_batch(const std::vector<Candidate>& candidates, const sim::Pose2& frame) {
  sim::PlanBatch b;
  b.count = static_cast<int>(candidates.size());
  b.data.assign(static_cast<std::size_t>(b.count) * sim::PlanBatch::kSteps * sim::PlanBatch::kDim, 0.0f);
  for (int k = 0; k < b.count; ++k) {
    b.exact.push_back(&candidates[static_cast<std::size_t>(k)].trajectory);
    float* out = b.plan(k);
    const auto& pts = candidates[static_cast<std::size_t>(k)].trajectory.points;
    for (int t = 0; t < sim::PlanBatch::kSteps && t < static_cast<int>(pts.size()); ++t) {
      const sim::Vec2 p = sim::to_ego_frame(frame, {pts[static_cast<std::size_t>(t)].x_m, pts[static_cast<std::size_t>(t)].y_m});
      out[t * 5 + 0] = static_cast<float>(p.x);
      out[t * 5 + 1] = static_cast<float>(p.y);
      out[t * 5 + 2] = static_cast<float>(sim::wrap_angle(pts[static_cast<std::size_t>(t)].yaw_rad - frame.heading_rad));
      out[t * 5 + 3] = static_cast<float>(pts[static_cast<std::size_t>(t)].speed_mps);
      out[t * 5 + 4] = static_cast<float>(pts[static_cast<std::size_t>(t)].lateral_speed_mps);
    }
  }
  return b;
}

}  // namespace interplay::planner
