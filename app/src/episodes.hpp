#pragma once
// Running seeded episodes headless, in parallel over worker threads, with identical results for
// any worker count (each episode owns its world; results are stored by episode index).

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "interplay/planner/closed_loop.hpp"
#include "interplay/sim/episode.hpp"
#include "render.hpp"

namespace interplay::app {

/// Who drives the ego: the rule-based baseline, or the planner with a predictor.
struct DriverSpec {
  enum class Kind { kRuleBased, kPlanner };
  Kind kind = Kind::kPlanner;
  std::string predictor = "cvtr";    ///< planner: a method string (see make_predictor)
  planner::ClosedLoopParams closed_loop;
  std::string device = "cpu";
  std::string label() const;
};

/// A predictor from a method string: "cvtr", or "neural:FILE" (an interplay checkpoint or the
/// reference's weights.json). `device` is "cpu" (or "cuda" where LibTorch has it). Throws
/// std::runtime_error naming the problem.
std::unique_ptr<sim::Predictor> make_predictor(const std::string& method, const std::string& device = "cpu");
/// "w/ CVTR", "neural (model.ipred)".
std::string method_label(const std::string& method);

/// The last planning cycle of an episode, for pictures.
struct PlanTrace {
  std::size_t frame = 0;  ///< log frame the plan was made at
  std::vector<std::vector<sim::Vec2>> candidates;
  std::vector<sim::Vec2> chosen;
  std::vector<std::vector<sim::Vec2>> predictions;  ///< per valid neighbour (world frame)
};

struct EpisodeSummary {
  std::uint64_t seed = 0;
  sim::EpisodeEvent outcome = sim::EpisodeEvent::kNone;
  long steps = 0;            ///< since the ego appeared
  double time_s = 0.0;
  long traffic_collisions = 0;
  long vehicles = 0;         ///< traffic cars that appeared
  std::uint64_t log_hash = 0;
  std::string reason;        ///< why it ended, in words
};

/// Runs one episode per seed. `keep_log` / `keep_traces` (optional) receive the full log and every
/// planning cycle of the episode with index `keep_index`. `progress` (optional) is called
/// after each finished episode with the count so far (from worker threads, serialised).
std::vector<EpisodeSummary> run_episodes(std::shared_ptr<const sim::Scenario> scenario,
                                         const std::vector<std::uint64_t>& seeds, int workers,
                                         const sim::EpisodeParams& params, const DriverSpec& driver,
                                         sim::EpisodeLog* keep_log = nullptr, std::size_t keep_index = 0,
                                         std::vector<PlanTrace>* keep_traces = nullptr,
                                         const std::function<void(std::size_t)>& progress = {});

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
