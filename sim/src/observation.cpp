#include "interplay/sim/observation.hpp"

#include <algorithm>
#include <cmath>

namespace interplay::sim {

Vec2 to_ego_frame(const Pose2& frame, Vec2 p) {
  const Vec2 r = p - frame.position;
  const double c = std::cos(frame.heading_rad), s = std::sin(frame.heading_rad);
  return {c * r.x + s * r.y, -s * r.x + c * r.y};
}

namespace {

const AgentState* find_agent(const EpisodeFrame& f, AgentId id) {
  const auto it = std::lower_bound(f.agents.begin(), f.agents.end(), id,
                                   [](const AgentState& a, AgentId v) { return a.id < v; });
  return it != f.agents.end() && it->id == id ? &*it : nullptr;
}

float nudged(double v) {
  const auto f = static_cast<float>(v);
  return f == 0.0f ? Observation::kNudge : f;
}

void write_state(const Pose2& frame, const AgentState& a, float* row) {
  const Vec2 p = to_ego_frame(frame, a.pose.position);
  const double rel = wrap_angle(a.pose.heading_rad - frame.heading_rad);
  row[0] = nudged(p.x);  // x == 0 marks padding in the reference model
  row[1] = static_cast<float>(p.y);
  row[2] = static_cast<float>(rel);
  row[3] = static_cast<float>(a.speed_mps * std::cos(rel));
  row[4] = static_cast<float>(a.speed_mps * std::sin(rel));
}

void write_history(const EpisodeLog& log, std::size_t frame, const Pose2& ego_frame, AgentId id, float* out) {
  for (int t = 0; t < Observation::kHistory; ++t) {
    const long k = static_cast<long>(frame) - (Observation::kHistory - 1 - t);
    if (k < 0) continue;
    if (const AgentState* a = find_agent(log.frames[static_cast<std::size_t>(k)], id))
      write_state(ego_frame, *a, out + t * Observation::kStateDim);
  }
}

void write_map(const LocalMap& m, const Pose2& frame, float* out) {
  for (int k = 0; k < LocalMap::kPaths; ++k)
    for (int i = 0; i < m.valid[static_cast<std::size_t>(k)]; ++i) {
      const MapWaypoint& w = m.paths[static_cast<std::size_t>(k)][static_cast<std::size_t>(i)];
      const Vec2 p = to_ego_frame(frame, w.position);
      float* row = out + (k * LocalMap::kWaypoints + i) * Observation::kWaypointDim;
      row[0] = static_cast<float>(p.x);
      row[1] = static_cast<float>(p.y);
      row[2] = static_cast<float>(wrap_angle(w.heading_rad - frame.heading_rad));
      row[3] = nudged(w.speed_limit_mps);  // a limit of 0 marks padding
    }
}

}  // namespace

Observation observe(const EpisodeLog& log, std::size_t frame, const Scenario& sc, double reference_ahead_m, bool every_lane) {
  Observation obs;
  const EpisodeFrame& now = log.frames.at(frame);
  const auto ego_it = std::find_if(now.agents.begin(), now.agents.end(), [](const AgentState& a) { return a.is_ego; });
  if (ego_it == now.agents.end()) return obs;
  const AgentState& ego = *ego_it;
  obs.frame = ego.pose;
  write_history(log, frame, obs.frame, ego.id, obs.ego_state.data());

  // The five nearest other agents, nearest first (ties by id).
  std::vector<std::pair<double, const AgentState*>> others;
  for (const AgentState& a : now.agents)
    if (!a.is_ego) others.emplace_back(distance(a.pose.position, ego.pose.position), &a);
  std::sort(others.begin(), others.end(), [](const auto& a, const auto& b) {
    return a.first < b.first || (a.first == b.first && a.second->id < b.second->id);
  });
  const LaneGraph& g = sc.graph;
  constexpr int kMapSize = Observation::kPaths * Observation::kWaypoints * Observation::kWaypointDim;
  for (int i = 0; i < Observation::kNeighbors && i < static_cast<int>(others.size()); ++i) {
    const AgentState& a = *others[static_cast<std::size_t>(i)].second;
    obs.neighbor_ids[static_cast<std::size_t>(i)] = a.id;
    write_history(log, frame, obs.frame, a.id,
                  obs.neighbors_state.data() + i * Observation::kHistory * Observation::kStateDim);
    write_map(g.local_map(a.pose), obs.frame, obs.neighbors_map.data() + i * kMapSize);
  }
  write_map(g.local_map(ego.pose, &sc.ego.route), obs.frame, obs.ego_map.data());

  // Candidate reference paths: the ego's lane and its permitted neighbours, toward the goal.
  if (ego.lane != kNoLane) {
    const Lane& l = g.lane(ego.lane);
    std::vector<LaneId> lanes{ego.lane};
    for (LaneId r = ego.lane; g.lane(r).change_right_allowed && g.lane(r).right != kNoLane;) {
      r = g.lane(r).right;
      lanes.insert(lanes.begin(), r);
      if (!every_lane || lanes.size() > 16) break;  // 16: the loader's lane limit (a cycle cannot loop)
    }
    for (LaneId left = ego.lane; g.lane(left).change_left_allowed && g.lane(left).left != kNoLane;) {
      left = g.lane(left).left;
      lanes.push_back(left);
      if (!every_lane || lanes.size() > 16) break;
    }
    for (LaneId id : lanes) {
      const double s = g.project_on_lane(id, ego.pose.position).s_m;
      obs.reference_paths.push_back(build_reference_path(g, id, s, 5.0, reference_ahead_m, &sc.ego.route));
    }
    // Approaching a junction: the other branches through it are candidates too.
    const double s_own = g.project_on_lane(ego.lane, ego.pose.position).s_m;
    if (l.successors.size() > 1 && l.length_m() - s_own < reference_ahead_m) {
      const LaneId taken = obs.reference_paths[static_cast<std::size_t>(std::find(lanes.begin(), lanes.end(), ego.lane) - lanes.begin())]
                               .lanes.size() > 1
                               ? obs.reference_paths[static_cast<std::size_t>(std::find(lanes.begin(), lanes.end(), ego.lane) - lanes.begin())].lanes[1]
                               : kNoLane;
      for (LaneId branch : l.successors) {
        if (branch == taken) continue;
        const std::vector<LaneId> via{ego.lane, branch};
        obs.reference_paths.push_back(build_reference_path(g, ego.lane, s_own, 5.0, reference_ahead_m, &via));
      }
    }
  }
  return obs;
}

}  // namespace interplay::sim
