#pragma once
// Traffic statistics for calibrating against SUMO (`interplay calibrate`): the same numbers from
// interplay's traffic and from SUMO's fcd-output on the same drawn flows, and their distances.

#include <map>
#include <optional>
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

namespace interplay::app {

/// One run of a scripted sweep: the offset it was run at and how the reacting traffic car fared.
struct SweepPoint {
  double offset = 0.0;        ///< forced entry: the priority car's arrival minus the forced car's (s); cut-in: the gap (m)
  double min_accel_mps2 = 0.0;  ///< the reacting car's strongest realised deceleration (speed change per step)
  double onset_s = 0.0;       ///< forced entry: seconds before its nominal arrival at the zone it started braking (< -1 m/s^2);
                              ///< cut-in: seconds after the cut-in began; NaN when it never braked
  bool collision = false;
};

/// A scripted sweep with its summary: the collision window (the offsets with a collision), the
/// median strongest deceleration of the runs that braked, and the range of braking onsets.
struct Sweep {
  std::string name;        ///< "forced junction entry" or "cut-in"
  std::string offset_unit;  ///< "s" or "m"
  std::string setup;       ///< what was run, in words
  std::vector<SweepPoint> points;
  nlohmann::json summary() const;
};

/// A car that ignores its yield sign (driven along the ego's route at the connector's limit,
/// without an ego's planner) against one priority car on the first crossing where the ego's route
/// yields, the priority car's arrival shifted by -3..4 s. Empty when the ego's route crosses no
/// priority lane. No flows run.
std::optional<Sweep> forced_entry_sweep(const sim::Scenario& scenario);

/// A car that changes lanes over 3 s into the lane of a follower driving at the limit, starting
/// `gap` ahead of it at the same speed, the gap swept over 1..30 m. On the first lane of the ego's
/// route that has a left neighbour; empty when none has. No flows run.
std::optional<Sweep> cut_in_sweep(const sim::Scenario& scenario);

}  // namespace interplay::app
