#pragma once
// Traffic statistics for calibrating against SUMO (`interplay calibrate`): the same numbers from
// interplay's traffic and from SUMO's fcd-output on the same drawn flows, and their distances.

#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "interplay/sim/scenario.hpp"

namespace interplay::app {

/// One vehicle at one instant, as both simulators report it.
struct TrafficSample {
  double t = 0.0;
  std::string vehicle;
  std::string lane;  ///< interplay's name ("road/0"); SUMO lanes are mapped to it
  bool connector = false;
  double pos_m = 0.0;  ///< front bumper along the lane
  double speed_mps = 0.0;
  double accel_mps2 = 0.0;
  double length_m = 5.0;
};

/// Statistics over many flow sets of one scenario, samples taken every `sample_every_s`.
struct TrafficStats {
  std::vector<double> gaps_m;      ///< bumper-to-bumper to the car ahead in the same road lane
  std::vector<double> headways_s;  ///< front-to-front distance over the follower's speed (moving followers)
  std::vector<double> speeds_mps;  ///< road lanes
  long cars = 0;
  long cars_braking_4_5 = 0;       ///< cars whose strongest deceleration reached 4.5 m/s^2
  long cars_braking_8 = 0;         ///< ... 8 m/s^2
  std::vector<double> junction_standing_s;  ///< per car that entered a connector: time standing (< 0.1 m/s) on connectors

  void add(const std::vector<TrafficSample>& run, double step_s, double sample_every_s);
  nlohmann::json summary() const;
};

/// interplay's traffic without an ego for each seed (its drawn flows), `duration_s` long.
std::vector<TrafficSample> interplay_traffic(const std::shared_ptr<const sim::Scenario>& scenario, std::uint64_t seed,
                                             double duration_s);

/// Kolmogorov-Smirnov distance between two samples (0: same distribution, 1: disjoint).
double ks_distance(std::vector<double> a, std::vector<double> b);

/// The side-by-side comparison of two summaries with the aims.
nlohmann::json compare(const nlohmann::json& ours, const nlohmann::json& sumo, const TrafficStats& a, const TrafficStats& b);

}  // namespace interplay::app
