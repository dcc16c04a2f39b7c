#pragma once
// `interplay run --replay out.html`: one self-contained HTML page (no network, no external script)
// that plays an episode: the road as `render` draws it, every vehicle with its id and speed, the
// ego's trail, play/pause, speed, a timeline to scrub and step (space, arrows), at each planning
// cycle the candidates, the chosen plan and the predicted futures, a candidate's seven cost
// features (raw and weighted) on hover or click, and the episode's events on the timeline. Several
// episodes of the same flow (one per method) play side by side on one timeline.

#include <filesystem>
#include <string>
#include <vector>

#include "core/episodes.hpp"
#include "interplay/planner/params.hpp"
#include "interplay/sim/scenario.hpp"

namespace interplay::app {

struct ReplayRun {
  std::string label;             ///< the method, e.g. "planner w/ CVTR"
  sim::EpisodeLog log;
  std::vector<PlanTrace> traces; ///< every planning cycle (empty for the rule-based driver)
};

/// The page's text. `weights`: the cost weights the planner used.
std::string replay_html(const sim::Scenario& scenario, const std::vector<ReplayRun>& runs, const planner::CostWeights& weights);

/// Writes it to `file` (atomically); throws naming the file.
void write_replay(const sim::Scenario& scenario, const std::vector<ReplayRun>& runs, const planner::CostWeights& weights,
                  const std::filesystem::path& file);

}  // namespace interplay::app
