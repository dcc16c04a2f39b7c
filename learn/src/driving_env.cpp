#include "interplay/learn/driving_env.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "interplay/planner/candidates.hpp"
#include "interplay/sim/scenario.hpp"

namespace interplay::learn {

namespace {

constexpr int kHistoryForComfort = 3;  // states before the segment: jerk needs four points

sim::Observation observe_now(const sim::Episode& ep, const DrivingEnvConfig& c) {
  return sim::observe(ep.log(), ep.log().frames.size() - 1, ep.scenario(), 120.0, c.planner.path_lanes == planner::PathLanes::kRoad);
}

const sim::AgentState* find_agent(const sim::EpisodeFrame& f, sim::AgentId id) {
  for (const sim::AgentState& a : f.agents)
    if (a.id == id) return &a;
  return nullptr;
}

const sim::AgentState* ego_of(const sim::EpisodeFrame& f) {
  for (const sim::AgentState& a : f.agents)
    if (a.is_ego) return &a;
  return nullptr;
}

sim::TrajectoryPoint point_of(const sim::AgentState& a) {
  sim::TrajectoryPoint q;
  q.x_m = a.pose.position.x;
  q.y_m = a.pose.position.y;
  q.yaw_rad = a.pose.heading_rad;
  q.speed_mps = a.speed_mps;
  return q;
}

}  // namespace

std::vector<float> driving_observation(const sim::Observation& o) {
  using L = DrivingObs;
  std::vector<float> v(static_cast<std::size_t>(L::kSize), 0.0f);
  const int per_agent = L::kHistory * L::kStateDim;
  std::copy(o.ego_state.begin(), o.ego_state.end(), v.begin() + L::kStatesOffset);
  std::copy(o.neighbors_state.begin(), o.neighbors_state.end(), v.begin() + L::kStatesOffset + per_agent);
  std::copy(o.ego_map.begin(), o.ego_map.end(), v.begin() + L::kMapOffset);
  for (int a = 0; a < L::kAgents; ++a)
    for (int t = 0; t < L::kHistory; ++t)
      v[static_cast<std::size_t>(L::kStateMaskOffset + a * L::kHistory + t)] =
          v[static_cast<std::size_t>(L::kStatesOffset + (a * L::kHistory + t) * L::kStateDim)] != 0.0f ? 1.0f : 0.0f;
  for (int p = 0; p < L::kPaths; ++p)
    for (int w = 0; w < L::kWaypoints; ++w)
      v[static_cast<std::size_t>(L::kMapMaskOffset + p * L::kWaypoints + w)] =
          v[static_cast<std::size_t>(L::kMapOffset + (p * L::kWaypoints + w) * L::kWaypointDim + 3)] != 0.0f ? 1.0f : 0.0f;
  return v;
}

DrivingAction decode_action(const std::vector<float>& action, int occupied, int paths, const DrivingEnvConfig& c) {
  if (action.size() != 2) throw std::invalid_argument("driving action: expected 2 values (target speed, lane offset), got " +
                                                      std::to_string(action.size()));
  if (paths < 1) throw std::invalid_argument("driving action: the ego has no reference path");
  DrivingAction d;
  const double a0 = std::clamp(static_cast<double>(action[0]), -1.0, 1.0), a1 = std::clamp(static_cast<double>(action[1]), -1.0, 1.0);
  d.target_speed_mps = 0.5 * (a0 + 1.0) * c.max_speed_mps;
  // Reference paths run right to left: a higher index is a lane to the left.
  d.lane_offset = a1 < -c.lane_threshold ? -1 : a1 > c.lane_threshold ? 1 : 0;
  d.path = std::clamp(std::clamp(occupied, 0, paths - 1) + d.lane_offset, 0, paths - 1);
  return d;
}

std::vector<float> observe_driving(const sim::Episode& ep, const DrivingEnvConfig& c) { return driving_observation(observe_now(ep, c)); }

SegmentOutcome execute_action(sim::Episode& ep, const std::vector<float>& action, const DrivingEnvConfig& c) {
  if (ep.done()) throw std::logic_error("execute_action: the episode has ended");
  const sim::Scenario& sc = ep.scenario();
  const sim::Observation obs = observe_now(ep, c);
  const sim::EgoState ego = ep.world().ego_state();
  SegmentOutcome out;
  out.action = decode_action(action, planner::occupied_path(obs, ego.pose.position), static_cast<int>(obs.reference_paths.size()), c);
  const planner::Candidate cand =
      planner::candidate_to_speed(obs, ego, sc.graph, c.planner.sampling, out.action.path, out.action.target_speed_mps);
  // The segment's states: a few before it (finite differences), then one per executed step.
  planner::ExecutedSegment seg;
  const std::vector<sim::EpisodeFrame>& frames = ep.log().frames;
  const std::size_t decision = frames.size() - 1;
  for (std::size_t k = decision + 1 - std::min<std::size_t>(kHistoryForComfort, decision + 1); k <= decision; ++k)
    if (const sim::AgentState* e = frames[k].ego_present ? ego_of(frames[k]) : nullptr) seg.states.push_back(point_of(*e));
  seg.history = static_cast<int>(seg.states.size());
  const sim::Trajectory& plan = cand.trajectory;
  for (int i = 0; i < c.decision_steps && !ep.done(); ++i) {
    sim::Trajectory rest;
    if (i < static_cast<int>(plan.points.size())) rest.points.assign(plan.points.begin() + i, plan.points.end());
    ep.step(rest);
    ++out.steps;
    const sim::EpisodeFrame& f = ep.log().frames.back();
    const sim::AgentState* e = ego_of(f);
    if (!e) throw std::logic_error("execute_action: the ego left the world mid-episode");
    seg.states.push_back(point_of(*e));
    std::vector<sim::Vec2> agents;
    for (sim::AgentId id : obs.neighbor_ids)
      if (id >= 0)
        if (const sim::AgentState* a = find_agent(f, id)) agents.push_back(a->pose.position);
    seg.agents.push_back(std::move(agents));
  }
  // The path the ego occupies now, among the decision's paths (their distances to the goal from
  // where the decision was taken, as the planner scores its candidates).
  const sim::Vec2 now{seg.states.back().x_m, seg.states.back().y_m};
  const int occupied = std::max(0, planner::occupied_path(obs, now));
  const sim::ReferencePath& path = obs.reference_paths[static_cast<std::size_t>(occupied)];
  for (std::size_t t = static_cast<std::size_t>(seg.history); t < seg.states.size(); ++t)
    seg.speed_limit_mps.push_back(path.speed_limit_at(sc.graph, path.line.project({seg.states[t].x_m, seg.states[t].y_m}).s_m));
  seg.collided = ep.log().outcome == sim::EpisodeEvent::kCollision;
  const std::vector<planner::PathGoal> goals = planner::path_goals(obs, sc.graph, sc.ego.goal_lane, sc.ego.goal, c.planner.cost.route_length_m);
  out.cost = planner::segment_cost(seg, path, goals[static_cast<std::size_t>(occupied)], c.planner.cost);
  out.reward = -out.cost.total;
  const sim::EpisodeEvent e = ep.log().outcome;
  out.terminated = ep.done() && e != sim::EpisodeEvent::kTimeout;
  out.truncated = ep.done() && e == sim::EpisodeEvent::kTimeout;
  out.obs = observe_driving(ep, c);
  return out;
}

DrivingEnv::DrivingEnv(std::vector<std::shared_ptr<const sim::Scenario>> scenarios, DrivingEnvConfig config)
    : scenarios_(std::move(scenarios)), config_(std::move(config)) {
  if (scenarios_.empty()) throw std::invalid_argument("DrivingEnv: no scenario");
}

rl::Space DrivingEnv::observation_space() const {
  rl::Space s;
  s.low.assign(static_cast<std::size_t>(DrivingObs::kSize), -1e6f);
  s.high.assign(static_cast<std::size_t>(DrivingObs::kSize), 1e6f);
  return s;
}

rl::Space DrivingEnv::action_space() const {
  rl::Space s;
  s.low = {-1.0f, -1.0f};
  s.high = {1.0f, 1.0f};
  return s;
}

void DrivingEnv::select_scenario(std::size_t index) {
  if (index >= scenarios_.size()) throw std::out_of_range("DrivingEnv: no scenario " + std::to_string(index));
  selected_ = index;
}

std::vector<float> DrivingEnv::reset(std::uint64_t seed) {
  episode_ = std::make_unique<sim::Episode>(scenarios_[selected_], config_.episode);
  episode_->reset(seed);
  last_ = {};
  return observe_driving(*episode_, config_);
}

rl::StepResult DrivingEnv::step(const std::vector<float>& action) {
  if (!episode_ || episode_->done()) throw std::logic_error("DrivingEnv::step: reset first");
  last_ = execute_action(*episode_, action, config_);
  rl::StepResult r;
  r.obs = last_.obs;
  r.reward = last_.reward;
  r.terminated = last_.terminated;
  r.truncated = last_.truncated;
  return r;
}

}  // namespace interplay::learn
