#pragma once
// Outcome statistics of a set of episodes (success, collision, mean time to goal), shared by
// `run`'s summary and `bench`'s tables.

#include <map>
#include <nlohmann/json.hpp>
#include <string>

namespace interplay::app {

struct OutcomeStats {
  int episodes = 0;
  int reached = 0;
  int collisions = 0;
  double goal_time_sum_s = 0.0;
  std::map<std::string, int> outcomes;  ///< count per outcome name

  void add(const std::string& outcome, double time_s);
  double success_rate() const { return episodes ? static_cast<double>(reached) / episodes : 0.0; }
  double collision_rate() const { return episodes ? static_cast<double>(collisions) / episodes : 0.0; }
  /// Over the episodes that reached the goal (0 when none did).
  double mean_time_to_goal_s() const { return reached ? goal_time_sum_s / reached : 0.0; }
  nlohmann::json to_json() const;
};

}  // namespace interplay::app
