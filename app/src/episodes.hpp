#pragma once
// Running seeded episodes headless, in parallel over worker threads, with identical results for
// any worker count (each episode owns its world; results are stored by episode index).

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "interplay/sim/episode.hpp"
#include "render.hpp"

namespace interplay::app {

struct EpisodeSummary {
  std::uint64_t seed = 0;
  sim::EpisodeEvent outcome = sim::EpisodeEvent::kNone;
  long steps = 0;            ///< since the ego appeared
  double time_s = 0.0;
  long traffic_collisions = 0;
  long vehicles = 0;         ///< traffic cars that appeared
  std::uint64_t log_hash = 0;
};

/// Runs one episode per seed with the rule-based ego. `keep_log` (optional) receives the full log
/// of the episode with index `keep_index`.
std::vector<EpisodeSummary> run_rule_based(std::shared_ptr<const sim::Scenario> scenario,
                                           const std::vector<std::uint64_t>& seeds, int workers,
                                           const sim::EpisodeParams& params, sim::EpisodeLog* keep_log = nullptr,
                                           std::size_t keep_index = 0);

/// The final frame of a log as vehicles to draw, with every agent's trail.
RenderOptions scene_from_log(const sim::EpisodeLog& log, std::size_t frame, RenderOptions base);

}  // namespace interplay::app
