#include "interplay/sim/counterfactual.hpp"

#include <stdexcept>

namespace interplay::sim {

Rollout roll_out(const World& world, const Trajectory& plan, const EgoExecutionParams& execution, double dt_s,
                 const std::vector<AgentId>& follow, int steps) {
  if (!world.has_ego()) throw std::logic_error("roll_out: the world has no ego to execute the plan");
  World fork = world.fork();
  Rollout r;
  r.ids = follow;
  r.tracks.assign(follow.size(), std::vector<std::optional<AgentState>>(static_cast<std::size_t>(steps)));
  r.ego.reserve(static_cast<std::size_t>(steps));
  Trajectory rest;
  for (int t = 0; t < steps; ++t) {
    // As drive_episode: at step t the ego executes the plan from its point t on.
    rest.points.clear();
    if (t < static_cast<int>(plan.points.size())) rest.points.assign(plan.points.begin() + t, plan.points.end());
    const EgoState before = fork.ego_state();
    fork.step();
    fork.set_ego(execute_plan(before, rest, execution, dt_s));
    r.ego.push_back(fork.ego_state());
    for (std::size_t i = 0; i < follow.size(); ++i) r.tracks[i][static_cast<std::size_t>(t)] = fork.agent(follow[i]);
    if (r.first_contact < 0) {
      std::vector<AgentId> c = fork.ego_contacts();
      if (!c.empty()) {
        r.first_contact = t;
        r.contacts = std::move(c);
      }
    }
  }
  return r;
}

EpisodeLog branch_log(const Episode& episode, const Trajectory& plan, int steps, std::size_t history) {
  if (episode.done()) throw std::logic_error("branch_log: the episode has ended");
  Episode b = episode.fork(history);
  const auto branch_frame = static_cast<long>(b.log().frames.size()) - 1;
  Trajectory rest;
  for (int t = 0; t < steps && !b.done(); ++t) {
    rest.points.clear();
    if (t < static_cast<int>(plan.points.size())) rest.points.assign(plan.points.begin() + t, plan.points.end());
    b.step(rest);
  }
  EpisodeLog log = b.log();
  log.ego_first_frame = branch_frame;
  return log;
}

}  // namespace interplay::sim
