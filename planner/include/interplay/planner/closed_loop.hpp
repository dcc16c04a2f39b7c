#pragma once
// Receding-horizon driving: plan every N steps, execute the plan's next points in between.

#include <functional>

#include "interplay/planner/planner.hpp"
#include "interplay/sim/episode.hpp"

namespace interplay::planner {

struct ClosedLoopParams {
  PlannerParams planner;
  int replan_every = 5;  ///< steps between plans: 5 testing, 15 training

  template <class V>
  void visit(V& v) {
    v.section("planner", planner, "the sampling planner (paper Section III-A)");
    v.field("replan_every", replan_every, 1, 30, "steps", "executed steps per plan (the paper: 5 testing, 15 training)");
  }
};

/// Runs an episode (already reset) to its end with the planner and predictor. `on_plan`, when set,
/// sees every planning cycle (for pictures and logs). The exploration switch draws from `rng`.
void drive_episode(sim::Episode& episode, sim::Predictor& predictor, const ClosedLoopParams& params, sim::Rng& rng,
                   const std::function<void(const PlanResult&, const sim::Observation&)>& on_plan = {});

}  // namespace interplay::planner
