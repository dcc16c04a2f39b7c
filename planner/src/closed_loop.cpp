#include "interplay/planner/closed_loop.hpp"

#include "interplay/sim/observation.hpp"

namespace interplay::planner {

void drive_episode(sim::Episode& ep, sim::Predictor& predictor, const ClosedLoopParams& params, sim::Rng& rng,
                   const std::function<void(const PlanResult&, const sim::Observation&)>& on_plan) {
  sim::Trajectory current;
  int since = params.replan_every;
  while (!ep.done()) {
    if (since >= params.replan_every || since >= static_cast<int>(current.points.size())) {
      const sim::Observation obs = sim::observe(ep.log(), ep.log().frames.size() - 1, ep.scenario(), 120.0,
                                                params.planner.path_lanes == PathLanes::kRoad);
      predictor.see_episode(ep);
      PlanResult r = plan(obs, ep.world().ego_state(), ep.scenario(), predictor, params.planner, rng);
      if (on_plan) on_plan(r, obs);
      current = r.chosen >= 0 ? r.plan() : sim::Trajectory{};
      since = 0;
    }
    // Execute the plan from the point due at this step on.
    sim::Trajectory rest;
    if (since < static_cast<int>(current.points.size()))
      rest.points.assign(current.points.begin() + since, current.points.end());
    ep.step(rest);
    ++since;
  }
}

}  // namespace interplay::planner
