#pragma once
// The configuration of commands that drive episodes (run, bench): the world, the ego's execution
// and the planner, one key list (sim/config.hpp) for --config, --set, dumps and docs.

#include "interplay/planner/closed_loop.hpp"
#include "interplay/sim/episode.hpp"

namespace interplay::app {

struct RunSettings {
  sim::EpisodeParams episode;
  planner::ClosedLoopParams driving;

  template <class V>
  void visit(V& v) {
    v.section("world", episode.world, "traffic stepping");
    v.section("execution", episode.execution, "how the ego follows its plan");
    v.section("planner", driving.planner, "the sampling planner (paper Section III-A)");
    v.field("replan_every", driving.replan_every, 1, 30, "steps", "executed steps per plan (the paper: 5 testing, 15 training)");
  }
};

}  // namespace interplay::app
