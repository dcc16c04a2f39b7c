#include "interplay/planner/planner.hpp"

#include <limits>

namespace interplay::planner {

PlanResult score_candidates(const sim::Observation& obs, const sim::Scenario& sc, std::vector<Candidate> candidates,
                            sim::Prediction prediction, const PlannerParams& params, bool explored) {
  // The safety features see the ego the scenario drives, whatever size that is.
  CostParams cost = params.cost;
  cost.ego_length_m = sc.ego.length_m;
  cost.ego_width_m = sc.ego.width_m;
  PlanResult r;
  r.candidates = std::move(candidates);
  r.prediction = std::move(prediction);
  r.explored = explored;
  if (r.candidates.empty()) return r;
  const std::vector<PathGoal> goals = path_goals(obs, sc.graph, sc.ego.goal_lane, sc.ego.goal, cost.route_length_m);
  double best = std::numeric_limits<double>::infinity();
  bool all_collide = true;
  const int n = static_cast<int>(r.candidates.size());
  r.costs.resize(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    const Candidate& c = r.candidates[static_cast<std::size_t>(k)];
    r.costs[static_cast<std::size_t>(k)] =
        evaluate(c, k, r.prediction, obs.frame, obs.reference_paths[static_cast<std::size_t>(c.path)],
                 goals[static_cast<std::size_t>(c.path)], cost, !r.explored);
    if (c.emergency) continue;  // chosen only when everything else collides
    all_collide &= r.costs[static_cast<std::size_t>(k)].collision > 0.0;
    if (r.costs[static_cast<std::size_t>(k)].total < best) {
      best = r.costs[static_cast<std::size_t>(k)].total;
      r.chosen = k;
    }
  }
  if ((all_collide && !r.explored) || r.chosen < 0) {
    r.chosen = n - 1;
    r.emergency = true;
  }
  return r;
}

PlanResult plan(const sim::Observation& obs, const sim::EgoState& ego, const sim::Scenario& sc,
                sim::Predictor& predictor, const PlannerParams& params, sim::Rng& rng) {
  std::vector<Candidate> candidates = generate_candidates(obs, ego, sc.graph, params.sampling);
  if (candidates.empty()) return {};
  // One predictor call for every candidate of the cycle.
  sim::Prediction prediction = predictor.predict(obs, to_plan_batch(candidates, obs.frame));
  const bool explored = params.exploration_epsilon > 0.0 && rng.bernoulli(params.exploration_epsilon);
  return score_candidates(obs, sc, std::move(candidates), std::move(prediction), params, explored);
}

}  // namespace interplay::planner
