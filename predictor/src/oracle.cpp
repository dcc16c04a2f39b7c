#include "interplay/predictor/oracle.hpp"

#include <cmath>
#include <stdexcept>

#include "interplay/sim/episode.hpp"

namespace interplay::predictor {

void OraclePredictor::see_episode(const sim::Episode& episode) {
  if (episode.external())
    throw std::invalid_argument(
        "the oracle predictor forks the interplay world; the SUMO world's traffic is another process and cannot be forked "
        "(use --world interplay)");
  episode_ = &episode;
}

std::vector<sim::Rollout> counterfactual_futures(const sim::Episode& episode, const sim::Observation& obs,
                                                 const std::vector<const sim::Trajectory*>& plans) {
  std::vector<sim::AgentId> follow;
  for (const sim::AgentId id : obs.neighbor_ids)
    if (id >= 0) follow.push_back(id);
  std::vector<sim::Rollout> out;
  out.reserve(plans.size());
  for (const sim::Trajectory* plan : plans)
    out.push_back(sim::roll_out(episode.world(), *plan, episode.params().execution, episode.scenario().simulation.step_s,
                                follow));
  return out;
}

void write_futures(const sim::Rollout& r, const sim::Observation& obs, float* block) {
  constexpr int T = sim::Prediction::kSteps, D = sim::Prediction::kDim;
  const double dt = sim::Trajectory::kDt;
  for (int slot = 0; slot < sim::Prediction::kAgents; ++slot) {
    float* out = block + static_cast<std::size_t>(slot) * T * D;
    const sim::AgentId id = obs.neighbor_ids[static_cast<std::size_t>(slot)];
    std::size_t i = 0;
    while (i < r.ids.size() && r.ids[i] != id) ++i;
    if (id < 0 || i == r.ids.size()) {
      for (int k = 0; k < T * D; ++k) out[k] = 0.0f;
      continue;
    }
    // Its last state seen (the present one if it leaves at once: the observation's).
    double x = 0, y = 0, h = 0, v = 0;
    bool seen = false;
    const std::size_t steps = r.tracks[i].size();
    for (int t = 0; t < T; ++t) {
      const auto& a = static_cast<std::size_t>(t) < steps ? r.tracks[i][static_cast<std::size_t>(t)] : std::nullopt;
      if (a) {
        const sim::Vec2 p = sim::to_ego_frame(obs.frame, a->pose.position);
        x = p.x;
        y = p.y;
        h = sim::wrap_angle(a->pose.heading_rad - obs.frame.heading_rad);
        v = a->speed_mps;
        seen = true;
      } else {
        if (!seen) {
          // Left within the first step: go on from the observation's present state.
          const float* now = obs.neighbors_state.data() +
                             (static_cast<std::size_t>(slot) * sim::Observation::kHistory + sim::Observation::kHistory - 1) *
                                 sim::Observation::kStateDim;
          x = now[0];
          y = now[1];
          h = now[2];
          v = std::hypot(now[3], now[4]);
          seen = true;
        }
        x += v * std::cos(h) * dt;
        y += v * std::sin(h) * dt;
      }
      out[3 * t + 0] = static_cast<float>(x);
      out[3 * t + 1] = static_cast<float>(y);
      out[3 * t + 2] = static_cast<float>(h);
    }
  }
}

sim::Prediction to_prediction(const std::vector<sim::Rollout>& rollouts, const sim::Observation& obs) {
  constexpr std::size_t block = static_cast<std::size_t>(sim::Prediction::kAgents) * sim::Prediction::kSteps * sim::Prediction::kDim;
  sim::Prediction p;
  p.candidates = static_cast<int>(rollouts.size());
  for (int i = 0; i < sim::Prediction::kAgents; ++i) p.valid[static_cast<std::size_t>(i)] = obs.neighbor_ids[static_cast<std::size_t>(i)] >= 0;
  p.data.assign(block * rollouts.size(), 0.0f);
  for (std::size_t k = 0; k < rollouts.size(); ++k) write_futures(rollouts[k], obs, p.data.data() + k * block);
  return p;
}

sim::Prediction OraclePredictor::predict(const sim::Observation& obs, const sim::PlanBatch& plans) {
  if (!episode_) throw std::logic_error("the oracle predictor needs the episode (see_episode) before predict()");
  if (static_cast<int>(plans.exact.size()) != plans.count)
    throw std::logic_error("the oracle predictor needs the candidates' exact trajectories (PlanBatch::exact)");
  rollouts_ = counterfactual_futures(*episode_, obs, plans.exact);
  return to_prediction(rollouts_, obs);
}

}  // namespace interplay::predictor
