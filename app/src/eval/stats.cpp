#include "eval/stats.hpp"

namespace interplay::app {

void OutcomeStats::add(const std::string& outcome, double time_s) {
  ++episodes;
  ++outcomes[outcome];
  if (outcome == "reached_goal") {
    ++reached;
    goal_time_sum_s += time_s;
  }
  collisions += outcome == "collision";
}

nlohmann::json OutcomeStats::to_json() const {
  return {{"episodes", episodes},         {"outcomes", outcomes},
          {"success_rate", success_rate()}, {"collision_rate", collision_rate()},
          {"mean_time_to_goal_s", mean_time_to_goal_s()}};
}

}  // namespace interplay::app
