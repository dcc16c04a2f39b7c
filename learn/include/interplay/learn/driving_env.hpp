#pragma once
// The driving environment of the RL baselines (issue 12, ../shared/RL_BASELINES.md §3 and §5): the
// agent picks a target speed and a lane offset, the planner's own generator turns that into a
// trajectory, the world executes it for N steps, and the reward is minus the planner's seven-term
// cost of what was executed. Plain C++ (no LibTorch): the bench drives episodes with it too.

#include <cstdint>
#include <memory>
#include <vector>

#include "interplay/learn/rl.hpp"
#include "interplay/planner/cost.hpp"
#include "interplay/planner/params.hpp"
#include "interplay/sim/episode.hpp"
#include "interplay/sim/observation.hpp"

namespace interplay::learn {

/// The observation vector: the predictor's inputs without the neighbours' maps, in the ego frame,
/// zero-padded, with explicit masks (so a network never has to guess padding from values).
struct DrivingObs {
  static constexpr int kAgents = 1 + sim::Observation::kNeighbors;  ///< the ego first
  static constexpr int kHistory = sim::Observation::kHistory;
  static constexpr int kStateDim = sim::Observation::kStateDim;     ///< x, y, heading, vx, vy
  static constexpr int kPaths = sim::Observation::kPaths;
  static constexpr int kWaypoints = sim::Observation::kWaypoints;
  static constexpr int kWaypointDim = sim::Observation::kWaypointDim;  ///< x, y, heading, speed limit
  static constexpr int kStatesOffset = 0;                                             ///< (6, 11, 5)
  static constexpr int kMapOffset = kAgents * kHistory * kStateDim;                   ///< (3, 51, 4)
  static constexpr int kStateMaskOffset = kMapOffset + kPaths * kWaypoints * kWaypointDim;  ///< (6, 11): 1 = a real state
  static constexpr int kMapMaskOffset = kStateMaskOffset + kAgents * kHistory;        ///< (3, 51): 1 = a real waypoint
  static constexpr int kSize = kMapMaskOffset + kPaths * kWaypoints;                  ///< 1161
};

/// The observation vector of a predictor observation (masks from its padding contract: a real
/// state's x and a real waypoint's speed limit are never exactly 0).
std::vector<float> driving_observation(const sim::Observation& observation);

struct DrivingEnvConfig {
  int decision_steps = 5;          ///< executed steps per action (0.5 s; the planner's test-time rate)
  double max_speed_mps = 16.0;     ///< a0 = +1 (the planner's speed clip); a0 = -1 is a stop
  double lane_threshold = 1.0 / 3.0;  ///< a1 below -this: one path right; above: one path left
  planner::PlannerParams planner;  ///< the generator (sampling) and the reward's cost (weights: the test weights)
  sim::EpisodeParams episode;

  template <class V>
  void visit(V& v) {
    v.field("decision_steps", decision_steps, 1, 30, "steps", "executed steps per action (5 = 2 Hz, the planner's test-time rate)");
    v.field("max_speed_mps", max_speed_mps, 1.0, 70.0, "m/s", "target speed of a0 = +1 (a0 = -1: 0 m/s)");
    v.field("lane_threshold", lane_threshold, 0.0, 1.0, "", "a1 below -this: the path to the right; above +this: to the left");
    v.section("planner", planner, "the trajectory generator and the reward's cost (weights and feature definitions)");
    v.section("world", episode.world, "traffic stepping");
    v.section("execution", episode.execution, "how the ego follows the trajectory");
  }
};

/// What an action means in a scene: the reference path (clipped to those that exist) and the
/// target speed.
struct DrivingAction {
  int lane_offset = 0;  ///< -1 right, 0 keep, +1 left (before clipping)
  int path = 0;         ///< index into the observation's reference paths
  double target_speed_mps = 0.0;
};
/// `action` in [-1, 1]^2 (clipped); `occupied`: the path the ego is on; `paths`: how many exist.
DrivingAction decode_action(const std::vector<float>& action, int occupied, int paths, const DrivingEnvConfig& config);

/// One executed action.
struct SegmentOutcome {
  std::vector<float> obs;        ///< after the segment (the terminal observation at the end)
  double reward = 0.0;           ///< -cost.total
  planner::CostBreakdown cost;   ///< the seven terms of the executed segment, weighted total
  DrivingAction action;
  int steps = 0;                 ///< executed (fewer than decision_steps when the episode ended)
  bool terminated = false;       ///< goal, collision or off road
  bool truncated = false;        ///< the episode's step limit
};

/// The observation of an episode in progress (the ego present).
std::vector<float> observe_driving(const sim::Episode& episode, const DrivingEnvConfig& config);
/// Executes `action` on an episode in progress: the generator's trajectory on the chosen path to
/// the chosen speed, followed for decision_steps steps (or until the episode ends).
SegmentOutcome execute_action(sim::Episode& episode, const std::vector<float>& action, const DrivingEnvConfig& config);

/// The environment over one or more scenarios: reset(seed) starts the selected scenario with the
/// traffic of `seed`.
class DrivingEnv final : public rl::Env {
 public:
  DrivingEnv(std::vector<std::shared_ptr<const sim::Scenario>> scenarios, DrivingEnvConfig config);
  rl::Space observation_space() const override;
  rl::Space action_space() const override;
  std::vector<float> reset(std::uint64_t seed) override;
  rl::StepResult step(const std::vector<float>& action) override;

  /// The scenario the next reset starts (index into the constructor's list).
  void select_scenario(std::size_t index);
  std::size_t scenario_count() const { return scenarios_.size(); }
  const SegmentOutcome& last() const { return last_; }
  const sim::Episode& episode() const { return *episode_; }
  const DrivingEnvConfig& config() const { return config_; }

 private:
  std::vector<std::shared_ptr<const sim::Scenario>> scenarios_;
  DrivingEnvConfig config_;
  std::size_t selected_ = 0;
  std::unique_ptr<sim::Episode> episode_;
  SegmentOutcome last_;
};

}  // namespace interplay::learn
