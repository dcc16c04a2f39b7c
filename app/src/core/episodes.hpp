#pragma once
// The app's side of running episodes: predictors named by method strings (the neural one from
// the plugin), and pictures of episodes. The parallel runner itself is planner::run_episodes.

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "interplay/planner/episode_runner.hpp"
#include "interplay/sim/episode.hpp"
#include "view/render.hpp"

namespace interplay::app {

/// Who drives the ego: the rule-based baseline, the planner with a predictor, or a trained RL
/// policy.
struct DriverSpec {
  enum class Kind { kRuleBased, kPlanner };
  Kind kind = Kind::kPlanner;
  std::string predictor = "cvtr";    ///< planner: a method string (see make_predictor); "policy:FILE" drives with an RL policy
  planner::ClosedLoopParams closed_loop;
  std::string device = "cpu";
  std::string label() const;
  /// The runner's driver: each worker makes its predictor with make_predictor(predictor, device).
  planner::EpisodeDriver driver() const;
};

/// A predictor from a method string: "cvtr", "oracle" (privileged: every candidate's true futures
/// from a fork of the world), or "neural:FILE" (an interplay checkpoint or the
/// reference's weights.json). `device` is "cpu" (or "cuda" where LibTorch has it). Throws
/// std::runtime_error naming the problem.
std::unique_ptr<sim::Predictor> make_predictor(const std::string& method, const std::string& device = "cpu");
/// Throws std::runtime_error when `method` cannot drive in `world` (the oracle needs the
/// interplay world, whose state it forks).
void check_world_method(const std::string& world, const std::string& method);
/// True for "policy:FILE" (an RL baseline of `interplay train-rl`, not the planner).
bool is_policy_method(const std::string& method);
/// "w/ CVTR", "neural (model.ipred)", "ppo (policy.pt)".
std::string method_label(const std::string& method);

using planner::EpisodeSummary;
using planner::PlanTrace;

/// Runs one episode per seed. `keep_log` / `keep_traces` (optional) receive the full log and every
/// planning cycle of the episode with index `keep_index`. `progress` (optional) is called
/// after each finished episode with the count so far (from worker threads, serialised).
std::vector<EpisodeSummary> run_episodes(std::shared_ptr<const sim::Scenario> scenario,
                                         const std::vector<std::uint64_t>& seeds, int workers,
                                         const sim::EpisodeParams& params, const DriverSpec& driver,
                                         sim::EpisodeLog* keep_log = nullptr, std::size_t keep_index = 0,
                                         std::vector<PlanTrace>* keep_traces = nullptr,
                                         const std::function<void(std::size_t)>& progress = {},
                                         const sim::ExternalTrafficFactory& external = {});

/// The worlds episodes run in: "interplay" (its own traffic) and "sumo" (SUMO's, sumo_world.hpp).
inline const std::vector<std::string>& world_names() {
  static const std::vector<std::string> names{"interplay", "sumo"};
  return names;
}
/// The traffic factory of `world` for `scenario`: empty for "interplay"; for "sumo" the network
/// is built once here (std::runtime_error with the install hint where SUMO is missing). Any other
/// name is a std::runtime_error naming the accepted ones.
sim::ExternalTrafficFactory world_traffic(const std::string& world, const std::shared_ptr<const sim::Scenario>& scenario);

/// Rule-based shorthand (tests, baselines).
std::vector<EpisodeSummary> run_rule_based(std::shared_ptr<const sim::Scenario> scenario,
                                           const std::vector<std::uint64_t>& seeds, int workers,
                                           const sim::EpisodeParams& params, sim::EpisodeLog* keep_log = nullptr,
                                           std::size_t keep_index = 0);

/// Adds a planning cycle (candidates grey, chosen plan red, predictions orange) to a picture.
void add_plan_trace(const PlanTrace& trace, RenderOptions& options);

/// The final frame of a log as vehicles to draw, with every agent's trail.
RenderOptions scene_from_log(const sim::EpisodeLog& log, std::size_t frame, RenderOptions base);

}  // namespace interplay::app
