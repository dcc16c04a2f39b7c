#pragma once
// The oracle: privileged futures. For every candidate it forks the true world and steps it 3 s
// with the ego executing that candidate (sim::roll_out), traffic reacting as it really would.
// No car could have it; it is the planner's upper bound (perfect, plan-conditioned prediction),
// and every table that shows it says so.

#include <vector>

#include "interplay/sim/counterfactual.hpp"
#include "interplay/sim/prediction.hpp"

namespace interplay::predictor {

class OraclePredictor final : public sim::Predictor {
 public:
  /// Reads the episode's world and the ego's execution model; the SUMO world cannot be forked
  /// (std::invalid_argument).
  void see_episode(const sim::Episode& episode) override;
  /// std::logic_error without see_episode() first or without the plans' exact trajectories.
  sim::Prediction predict(const sim::Observation& observation, const sim::PlanBatch& plans) override;
  std::string name() const override { return "oracle"; }
  /// The last predict()'s rollouts, one per candidate, following the observation's neighbours.
  const std::vector<sim::Rollout>& rollouts() const { return rollouts_; }

 private:
  const sim::Episode* episode_ = nullptr;
  std::vector<sim::Rollout> rollouts_;
};

/// The true futures of every candidate (a rollout each) for the observation's neighbour slots.
std::vector<sim::Rollout> counterfactual_futures(const sim::Episode& episode, const sim::Observation& observation,
                                                 const std::vector<const sim::Trajectory*>& plans);

/// A rollout as one candidate's prediction block (5 slots x 30 steps x (x, y, heading), ego frame
/// of `observation`). An agent that leaves the network goes on at its last speed and heading.
void write_futures(const sim::Rollout& rollout, const sim::Observation& observation, float* block);

/// The rollouts as a Prediction (the slots valid exactly where the observation has a neighbour).
sim::Prediction to_prediction(const std::vector<sim::Rollout>& rollouts, const sim::Observation& observation);

}  // namespace interplay::predictor
