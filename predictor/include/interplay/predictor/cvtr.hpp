#pragma once
// Constant velocity and turn rate: the non-learned baseline of the paper's Table 2.

#include "interplay/sim/prediction.hpp"

namespace interplay::predictor {

/// Extrapolates each neighbour from its last two valid history states: speed from its last
/// velocity, turn rate from the heading change over the last step. Ignores the ego's plan.
class CvtrPredictor final : public sim::Predictor {
 public:
  sim::Prediction predict(const sim::Observation& observation, const sim::PlanBatch& plans) override;
  std::string name() const override { return "cvtr"; }
};

/// One agent's CVTR future: 30 steps of (x, y, heading) from (x, y, heading, speed, turn rate).
void cvtr_rollout(double x, double y, double heading, double speed, double yaw_rate, float* out);

}  // namespace interplay::predictor
