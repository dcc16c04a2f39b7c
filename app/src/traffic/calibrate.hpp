#pragma once
// Traffic statistics for calibrating against SUMO (`interplay calibrate`): the same numbers from
// interplay's traffic and from SUMO's fcd-output on the same drawn flows, and their distances.

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "interplay/sim/scenario.hpp"
#include "interplay/sim/world.hpp"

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
  /// Per movement ("first lane>last road lane" of a car): cars, and of them those counted in
  /// cars_braking_4_5 and cars_braking_8. SUMO's Krauss brakes at its full decel for every stop and
  /// every slower lane ahead, so this says which turns and stops the shares are made of.
  struct Movement {
    long cars = 0, braking_4_5 = 0, braking_8 = 0;
  };
  std::map<std::string, Movement> movements;
  /// Each car counted in cars_braking_8, at its strongest braking: where to look.
  struct Event {
    long flow_set = 0;
    std::string vehicle, lane;
    double t = 0.0, pos_m = 0.0, speed_before_mps = 0.0, accel_mps2 = 0.0;
  };
  std::vector<Event> emergencies;
  long runs = 0;  ///< flow sets added so far
  std::vector<double> junction_standing_s;  ///< per car that entered a connector: time standing (< 0.1 m/s) on connectors

  /// One flow set's samples, read at SUMO's fcd-output precision (positions and speeds to
  /// 2 decimals) whichever side they come from.
  void add(const std::vector<TrafficSample>& run, double step_s, double sample_every_s);
  nlohmann::json summary() const;
};

/// interplay's traffic without an ego for each seed (its drawn flows), `duration_s` long.
/// `traffic_collisions`, when given, receives the run's traffic-vs-traffic contact pairs.
std::vector<TrafficSample> interplay_traffic(const std::shared_ptr<const sim::Scenario>& scenario, std::uint64_t seed,
                                             double duration_s, const sim::WorldOptions& options = {},
                                             long* traffic_collisions = nullptr);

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

/// The forced junction entry's set-up, shared by interplay's run and SUMO's: the first crossing
/// where the ego's route yields, the two cars' lanes and speeds, and per offset where each starts.
struct ForcedEntryPlan {
  std::vector<sim::LaneId> forced_lanes;  ///< the lane before the yielding connector to the end of the ego's route
  std::vector<sim::LaneId> approach;      ///< the priority car's lanes up to its connector
  std::vector<sim::LaneId> foe_route;     ///< approach, the priority connector and the lane after it
  double v_forced = 0.0, v_prio = 0.0;    ///< the connector's limit; the priority road's
  double forced_zone_m = 0.0;             ///< from the start of forced_lanes to the shared zone
  double prio_zone_m = 0.0;               ///< from the start of approach to the shared zone
  std::string setup;
  struct Run {
    double offset = 0.0;       ///< the priority car's nominal arrival at the shared zone minus the forced car's (s)
    double t_prio_s = 0.0;     ///< the priority car's nominal arrival (s after the start)
    double prio_depart_s = 0.0;  ///< when the priority car appears (the forced car starts at t = 0, at the start of its lane)
    sim::LaneId prio_lane = sim::kNoLane;
    double prio_s_m = 0.0;     ///< the priority car's front along prio_lane when it appears
  };
  std::vector<Run> runs;
};
std::optional<ForcedEntryPlan> plan_forced_entry(const sim::Scenario& scenario);

/// A car that ignores its yield sign (driven along the ego's route at the connector's limit,
/// without an ego's planner) against one priority car on the first crossing where the ego's route
/// yields, the priority car's arrival shifted by -3..4 s. Empty when the ego's route crosses no
/// priority lane. No flows run.
std::optional<Sweep> forced_entry_sweep(const sim::Scenario& scenario, const sim::WorldOptions& options = {});

/// One run of the forced entry as SUMO routes (for the network export_sumo writes), on the plan's
/// schedule: the forced car is a Krauss car that ignores every foe (jmIgnoreFoeProb 1: SUMO's
/// yield violator), the priority car a noise-free Krauss car with traffic's mean driver values; positions
/// count from the end of their lane (netconvert may trim a road at a junction).
struct SumoForcedRun {
  std::string routes;     ///< the .rou.xml
  double t_prio_s = 0.0;  ///< the priority car's nominal arrival at the shared zone (SUMO's time)
  double end_s = 0.0;     ///< when to stop
};
/// With `forced_in_routes` false the routes hold the priority car only: the forced car is then a
/// SMARTS ego, added and moved over TraCI (calibrate --sumo's second forced-entry sweep).
SumoForcedRun forced_entry_sumo_run(const sim::Scenario& scenario, const ForcedEntryPlan& plan, const ForcedEntryPlan::Run& run,
                                    bool forced_in_routes = true);
/// Braking starts where the realised deceleration first passes this (m/s², per step).
inline constexpr double kOnsetAccel_mps2 = -1.0;
inline constexpr const char* kSumoForcedId = "forced";
inline constexpr const char* kSumoPriorityId = "priority";

/// The connections of export_sumo with the forced car's movement given a foe visibility beyond the
/// approach: SUMO's cars on a minor link slow down until they can see the junction's foes
/// (netconvert's 4.5 m), jmIgnoreFoeProb or not; the sweep's forced car must not.
std::string forced_entry_sumo_connections(const std::string& connections_xml, const sim::Scenario& scenario, const ForcedEntryPlan& plan);

/// SUMO's side of one run: the priority car's samples (in time order, from t = 0) as a sweep point.
/// Empty when SUMO did not insert both cars at the start.
std::optional<SweepPoint> sumo_forced_entry_point(const std::vector<TrafficSample>& samples, bool collided, double step_s,
                                                  double offset, const SumoForcedRun& run);

/// The cut-in's set-up, shared by interplay's run and SUMO's.
struct CutInPlan {
  sim::LaneId lane = sim::kNoLane;  ///< the follower's lane; the cutter comes from its left neighbour
  double v = 0.0;                   ///< both cars' speed (the lane's limit)
  double follower_s = 20.0;         ///< the follower's front at the start
  double duration_s = 3.0;          ///< the lane change, as traffic's (lane_change.duration_s)
  int steps = 100;                  ///< at most (and until the cutter is 1 m before the lane's end)
  std::vector<double> gaps;         ///< bumper to bumper when the change begins
  std::string setup;
};
/// On the first lane of the ego's route that has a left neighbour and is 150 m or longer.
std::optional<CutInPlan> plan_cut_in(const sim::Scenario& scenario);

/// A car that changes lanes over 3 s into the lane of a follower driving at the limit, starting
/// `gap` ahead of it at the same speed, the gap swept over 1..30 m. On the first lane of the ego's
/// route that has a left neighbour; empty when none has. No flows run.
std::optional<Sweep> cut_in_sweep(const sim::Scenario& scenario, const sim::WorldOptions& options = {});

/// One run of the cut-in as SUMO routes: both cars noise-free Krauss cars with traffic's mean driver values
/// at the lane's limit, the cutter in the left lane `gap` ahead. TraCI then makes the cutter
/// change lanes (SUMO run with --lanechange.duration 3), ignoring safety, at constant speed.
std::string cut_in_sumo_routes(const sim::Scenario& scenario, const CutInPlan& plan, double gap);
inline constexpr const char* kSumoFollowerId = "follower";
inline constexpr const char* kSumoCutterId = "cutter";

}  // namespace interplay::app
