#pragma once
// Counterfactual futures: what traffic really does when the ego executes a given plan from the
// present instant. A fork of the world (World::fork()) is stepped exactly as Episode::step()
// steps the real one: traffic moves, then the ego executes the part of the plan due at that step
// through its execution model. For the executed plan it reproduces the episode up to the next
// replanning bit for bit; for any other candidate it is what would have happened instead.

#include <optional>
#include <vector>

#include "interplay/sim/ego_model.hpp"
#include "interplay/sim/episode.hpp"
#include "interplay/sim/trajectory.hpp"
#include "interplay/sim/world.hpp"

namespace interplay::sim {

struct Rollout {
  std::vector<AgentId> ids;  ///< the agents followed
  /// tracks[i][t]: agent ids[i] after step t + 1; nullopt once it has left the network.
  std::vector<std::vector<std::optional<AgentState>>> tracks;
  std::vector<EgoState> ego;      ///< the ego after each step
  int first_contact = -1;         ///< the first step (0-based) whose ego box overlapped a car; -1: none
  std::vector<AgentId> contacts;  ///< the cars of that contact
  bool collides() const { return first_contact >= 0; }
};

/// Forks `world` (which must have an ego) and steps it `steps` times with the ego executing
/// `plan`, recording the agents `follow`. A plan shorter than `steps` ends in braking to a stop,
/// as the closed loop's empty plan does.
Rollout roll_out(const World& world, const Trajectory& plan, const EgoExecutionParams& execution, double dt_s,
                 const std::vector<AgentId>& follow, int steps = Trajectory::kSteps);

/// A branch of a running episode for training data: a fork keeping the last `history` frames of
/// its log (an observation's history), stepped with the ego executing `plan` as the closed loop
/// executes a plan it does not replace, for up to `steps` steps or until the branch ends as an
/// episode does (collision, goal, off road, timeout). The returned log's ego_first_frame is the
/// branch instant: the frames before it are history only, so a replay buffer samples the branch's
/// own futures and nothing the real episode already holds.
EpisodeLog branch_log(const Episode& episode, const Trajectory& plan, int steps, std::size_t history);

}  // namespace interplay::sim
