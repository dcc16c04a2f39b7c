#pragma once
// Seeded episodes headless, in parallel over worker threads, with identical results for any
// worker count: each episode owns its world and its streams, results are stored by episode index.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "interplay/planner/closed_loop.hpp"
#include "interplay/sim/episode.hpp"

namespace interplay::planner {

/// Who drives the ego: the rule-based baseline, the planner with a predictor, or a custom driver
/// (a learned policy). Each worker thread makes its own predictor with `make_predictor`
/// (predictors keep per-call buffers), or its own custom driver with `make_custom`: a function
/// that drives a reset episode to its end.
struct EpisodeDriver {
  enum class Kind { kRuleBased, kPlanner, kCustom };
  Kind kind = Kind::kPlanner;
  std::function<std::unique_ptr<sim::Predictor>()> make_predictor;
  std::function<std::function<void(sim::Episode&)>()> make_custom;
  ClosedLoopParams closed_loop;
};

/// One planning cycle, for pictures: candidates, the chosen plan and the predictions under it.
struct PlanTrace {
  std::size_t frame = 0;  ///< log frame the plan was made at
  std::vector<std::vector<sim::Vec2>> candidates;
  std::vector<sim::Vec2> chosen;
  std::vector<std::vector<sim::Vec2>> predictions;  ///< per valid neighbour (world frame)
  std::vector<CostBreakdown> costs;                 ///< per candidate (the replay's cost panel)
  std::vector<sim::AgentId> predicted_ids;          ///< the agent of each prediction
  bool explored = false, emergency = false;
};

struct EpisodeSummary {
  std::uint64_t seed = 0;
  sim::EpisodeEvent outcome = sim::EpisodeEvent::kNone;
  long steps = 0;  ///< since the ego appeared
  double time_s = 0.0;
  long traffic_collisions = 0;
  long vehicles = 0;  ///< traffic cars that appeared
  std::uint64_t log_hash = 0;
  std::string reason;  ///< why it ended, in words
};

struct EpisodeRunOptions {
  int workers = 1;
  /// Receive the full log / every planning cycle of the episode with index `keep_index`.
  sim::EpisodeLog* keep_log = nullptr;
  std::vector<PlanTrace>* keep_traces = nullptr;
  std::size_t keep_index = 0;
  /// Called after each finished episode with the count so far (from workers, serialised).
  std::function<void(std::size_t)> progress;
  /// The traffic of another simulator (the SUMO world), one per episode; empty: the World's own.
  sim::ExternalTrafficFactory external;
  /// Planner drivers: called at every planning cycle of every episode, at the cycle's instant
  /// (before the plan is executed), from the worker thread running it (0 .. workers - 1) with
  /// the episode's index into the seeds. `interplay evaluate` forks the episode here.
  std::function<void(const sim::Episode&, const PlanResult&, const sim::Observation&, std::size_t episode, int worker)> on_cycle;
  /// Called from the worker when an episode has ended.
  std::function<void(const sim::Episode&, std::size_t episode, int worker)> on_end;
};

/// Runs one episode per seed. An exception inside an episode does not end the process: the others
/// finish, then one std::runtime_error names the scenario, the seed and the cause (and how many
/// more failed).
/// The worker count run_episodes() uses for `seeds` episodes (on_cycle's worker indexes are below it).
int runner_workers(const EpisodeRunOptions& options, std::size_t seeds);

std::vector<EpisodeSummary> run_episodes(const std::shared_ptr<const sim::Scenario>& scenario,
                                         const std::vector<std::uint64_t>& seeds, const sim::EpisodeParams& params,
                                         const EpisodeDriver& driver, const EpisodeRunOptions& options = {});

/// Why an episode ended, in words: "collision with car 12 ahead on lane E1_0 at 8.3 m/s".
std::string describe_end(const sim::EpisodeLog& log, const sim::Scenario& scenario);

/// A planning cycle as lines in the world frame.
PlanTrace trace_of(const PlanResult& result, const sim::Observation& observation);

}  // namespace interplay::planner
