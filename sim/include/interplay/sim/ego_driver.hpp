#pragma once
// The rule-based ego driver: the baseline a user expects before any planner exists. It follows its
// route with IDM, changes lanes when the route needs it (MOBIL safety with relaxed limits), and
// yields at junctions like minor-road traffic. It emits a 3 s trajectory like a planner would.

#include "interplay/sim/trajectory.hpp"
#include "interplay/sim/world.hpp"

namespace interplay::sim {

/// A plan of Trajectory::kSteps points for the ego from the world's current state.
Trajectory rule_based_plan(World& world);

}  // namespace interplay::sim
