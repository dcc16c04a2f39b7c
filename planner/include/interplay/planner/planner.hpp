#pragma once
// One planning cycle: candidates, one batched prediction, cost, choice.

#include <vector>

#include "interplay/planner/cost.hpp"
#include "interplay/sim/rng.hpp"

namespace interplay::planner {

struct PlanResult {
  std::vector<Candidate> candidates;
  std::vector<CostBreakdown> costs;  ///< per candidate
  sim::Prediction prediction;        ///< what the predictor said (ego frame)
  int chosen = -1;                   ///< index into candidates
  bool explored = false;             ///< the safety terms were off in this cycle
  bool emergency = false;            ///< every candidate collided: emergency braking
  const sim::Trajectory& plan() const { return candidates[static_cast<std::size_t>(chosen)].trajectory; }
};

/// plan()'s choice among given candidates under given futures: every candidate's cost, the
/// cheapest non-emergency one, emergency braking when all of them collide (unless `explored`, which
/// also zeroes the safety weights). `interplay evaluate` scores the same candidates under each
/// predictor's futures and under the true ones.
PlanResult score_candidates(const sim::Observation& observation, const sim::Scenario& scenario,
                            std::vector<Candidate> candidates, sim::Prediction prediction, const PlannerParams& params,
                            bool explored);

/// Plans from an observation. `rng` draws the exploration switch (used only when epsilon > 0).
PlanResult plan(const sim::Observation& observation, const sim::EgoState& ego, const sim::Scenario& scenario,
                sim::Predictor& predictor, const PlannerParams& params, sim::Rng& rng);

}  // namespace interplay::planner
