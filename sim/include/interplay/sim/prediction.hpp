#pragma once
// The boundary between the planner and the predictors: plain data and one interface, so that
// planner/ and predictor/ never include each other (DESIGN.md).

#include <array>
#include <string>
#include <vector>

#include "interplay/sim/observation.hpp"
#include "interplay/sim/trajectory.hpp"

namespace interplay::sim {

/// Candidate ego plans in the ego frame: K x 30 x (x, y, yaw, speed, lateral speed), the paper's
/// `plan` input.
struct PlanBatch {
  static constexpr int kSteps = Trajectory::kSteps;
  static constexpr int kDim = 5;
  int count = 0;
  std::vector<float> data;  ///< count * kSteps * kDim
  /// The same candidates in the world frame, in double, as the ego would execute them (for the
  /// privileged oracle, which executes them in a fork of the world). They point into the
  /// caller's candidates, which outlive the predict() call; empty when the caller has none.
  std::vector<const Trajectory*> exact;
  float* plan(int k) { return data.data() + static_cast<std::size_t>(k) * kSteps * kDim; }
  const float* plan(int k) const { return data.data() + static_cast<std::size_t>(k) * kSteps * kDim; }
};

/// Futures of the observation's 5 neighbour slots for each candidate, in the ego frame:
/// K x 5 x 30 x (x, y, heading). Slots whose neighbour is absent are marked invalid.
struct Prediction {
  static constexpr int kAgents = Observation::kNeighbors;
  static constexpr int kSteps = Trajectory::kSteps;
  static constexpr int kDim = 3;
  int candidates = 0;
  std::array<bool, kAgents> valid{};
  /// True when every candidate has the same futures (a predictor that ignores the plan): then
  /// `data` holds one candidate's block only.
  bool shared = false;
  std::vector<float> data;

  const float* at(int k, int agent) const {
    const int kk = shared ? 0 : k;
    return data.data() + (static_cast<std::size_t>(kk) * kAgents + static_cast<std::size_t>(agent)) * kSteps * kDim;
  }
};

/// A motion predictor: one call predicts the futures of up to 5 neighbours for all K candidates.
class Predictor {
 public:
  virtual ~Predictor() = default;
  virtual Prediction predict(const Observation& observation, const PlanBatch& plans) = 0;
  /// Privileged predictors (the oracle) read the true episode: the closed loop calls this before
  /// every planning cycle. Every predictor a car could have ignores it.
  virtual void see_episode(const Episode& /*episode*/) {}
  virtual std::string name() const = 0;
};

}  // namespace interplay::sim
