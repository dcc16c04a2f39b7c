#pragma once
// The traffic world: IDM car-following, MOBIL lane changes, junction gap acceptance, flows, and
// an ego that all of them react to. One World is one episode's state; it is single-threaded and
// deterministic (all draws come from streams derived from its seed).

#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <vector>

#include "interplay/sim/ego_model.hpp"
#include "interplay/sim/external_traffic.hpp"
#include "interplay/sim/idm.hpp"
#include "interplay/sim/scenario.hpp"

namespace interplay::sim {

using AgentId = std::int32_t;

/// What every agent looks like from outside (and what the episode log stores).
struct AgentState {
  AgentId id = -1;
  bool is_ego = false;
  Pose2 pose;                 ///< centre of the body
  double speed_mps = 0.0;
  double accel_mps2 = 0.0;
  double length_m = 5.0;      ///< body
  double width_m = 2.0;
  double collision_length_m = 3.68;  ///< collision box, aligned with the body's front
  double collision_width_m = 1.47;
  LaneId lane = kNoLane;      ///< current lane (kNoLane: off every lane)
  double s_m = 0.0;           ///< front bumper along `lane`
  double d_m = 0.0;           ///< lateral offset from the lane's centre
  std::int32_t flow = -1;     ///< the flow it came from (-1: ego)
};

/// Which lane the ego is on, as traffic sees it.
enum class EgoLane {
  kCentre,  ///< the lane under the body's centre (the world before the retrain, which the models shipped before it were trained in)
  kFront,   ///< the lane of its front bumper along its route, as traffic cars are placed
};

struct WorldOptions {
  UpdateScheme scheme = UpdateScheme::kBallistic;
  /// A traffic car is on the next lane of its route once its front has passed the lane's end; the
  /// ego, by its centre, counted as still on its approach until the centre had passed it, so in a
  /// junction 2.5 m (0.3 s at 8.7 m/s) later than a traffic car would, and priority cars braked for
  /// it late (`interplay calibrate`'s forced entry). kFront is the fix and the default since the
  /// retrain; kCentre is the world every model shipped before it was trained and benchmarked in.
  EgoLane ego_lane = EgoLane::kFront;
  double lookahead_m = 150.0;   ///< leaders are searched this far along the route
  double junction_range_m = 80.0;  ///< foes approaching a conflict are considered this far out
  bool collisions = true;       ///< run the collision checks each step

  template <class V>
  void visit(V& v) {
    v.choice("scheme", scheme,
             {{"ballistic", UpdateScheme::kBallistic}, {"euler", UpdateScheme::kEuler}, {"ballistic_clamped", UpdateScheme::kBallisticClamped}},
             "IDM update: ballistic (stops inside a step), semi-implicit Euler, or ballistic_clamped (SUMO's IDM: the speed clamped at 0, the step's distance (v + v') dt / 2)");
    v.choice("ego_lane", ego_lane, {{"centre", EgoLane::kCentre}, {"front", EgoLane::kFront}},
             "the ego's lane as traffic sees it: front (its front bumper's, as traffic cars'; the default) or centre (under its centre: the world before the retrain)");
    v.field("lookahead_m", lookahead_m, 10.0, 2000.0, "m", "leaders are searched this far along the route");
    v.field("junction_range_m", junction_range_m, 5.0, 1000.0, "m", "foes approaching a conflict are considered this far out");
    v.field("collisions", collisions, "run the collision checks every step");
  }
};

/// A flow as drawn for one episode.
struct FlowRealisation {
  int flow = 0;                 ///< index into the scenario's flows
  double rate_vph = 0.0;
  double begin_s = 0.0;
};

/// Longitudinal and lateral decision of the rule-based ego driver for one step.
struct DriverDecision {
  double accel_mps2 = 0.0;
  LaneId target_lane = kNoLane;  ///< lane to drive toward (its current lane or a neighbour)
  bool yielding = false;         ///< stopping for a junction foe
};

struct WorldCounters {
  long spawned = 0;
  long despawned = 0;
  long lane_changes = 0;
  long aborted_lane_changes = 0;
  long traffic_collisions = 0;   ///< distinct traffic-vs-traffic contact pairs seen
};

class World {
 public:
  /// Draws the episode's flows from `seed`; no vehicle exists until step() spawns them.
  World(std::shared_ptr<const Scenario> scenario, std::uint64_t seed, WorldOptions options = {});
  World(const World&) = delete;
  World& operator=(const World&) = delete;
  /// A fork: a copy of the whole state (every car with its driver, route, lane change, junction
  /// commitment and noise stream; the flows' streams and queues; the occupancy and collision
  /// indexes; the ego) that steps on its own. Stepped as the original is (the same set_ego()
  /// states), it stays bit-identical to it: counterfactual futures (the oracle predictor,
  /// `interplay evaluate`) try other ego plans from the same instant. Explicit, not a copy
  /// constructor, because it costs a few microseconds per car.
  World fork() const;
  World(World&&) noexcept;
  World& operator=(World&&) noexcept;
  ~World();

  /// Advances traffic by one step (the ego, if any, keeps the state set by set_ego()).
  void step();
  /// The SUMO world's step: traffic is what another simulator reports after its own step. The
  /// clock advances one step; every traffic car is replaced by `cars` (a car seen before keeps its
  /// id, new ones are numbered in id order), each mapped onto the lane graph (lane, s of its front,
  /// d) through the Frenet index, preferring the lane the other simulator names, then its own last
  /// lane and that lane's successors; then the collision checks run. Cars missing from `cars` have
  /// left; the car the ego took over (ego_taken_over()) and `ego_id` are not traffic.
  void step_external(const std::vector<ExternalVehicle>& cars, const std::string& ego_id);
  /// The other simulator's id of the car spawn_ego() took over; "" when the ego appeared at its
  /// start or took over a World's own car.
  const std::string& ego_taken_over() const;

  /// SMARTS's entry (its TrapManager): the ego takes over a traffic car in the capture window of
  /// its start lane (that car's pose and speed), or appears at its start at the start speed.
  /// `start_blocked()`: no car to take over, but one overlaps the start: SMARTS's ego would
  /// appear inside it, so the episode waits (traffic running) until the start is clear.
  bool start_blocked() const;
  /// Places the ego (a car in the window taken over, else at the start; a car still overlapping
  /// the start is then taken over); returns its state.
  AgentState spawn_ego();
  /// Sets the ego's new state (after its execution model moved it) and re-projects it on lanes.
  void set_ego(const EgoState& state);
  bool has_ego() const;
  EgoState ego_state() const;

  /// The rule-based ego driver's decision (IDM along the route, mandatory lane changes toward
  /// it, yielding at junctions like minor-road traffic).
  DriverDecision ego_rule_decision();

  double time_s() const;
  long step_count() const;
  const Scenario& scenario() const;
  const std::vector<FlowRealisation>& flows() const;
  /// Every active agent (ego included), ordered by id.
  std::vector<AgentState> agents() const;
  std::optional<AgentState> agent(AgentId id) const;
  std::size_t vehicle_count() const;  ///< traffic vehicles, ego excluded
  /// Ids of traffic vehicles whose collision box overlaps the ego's (after the last step / set_ego).
  std::vector<AgentId> ego_contacts() const;
  const WorldCounters& counters() const;

  /// Benchmarks and tests: put a traffic car at (lane, s_front) with a speed and IDM values (the
  /// rest of its driver drawn from the scenario's defaults). It follows `route` (which must start
  /// with `lane`), or with an empty route drives straight on at every branch and leaves at a dead
  /// end. Returns its id; throws std::invalid_argument for a lane or s that does not exist.
  AgentId add_vehicle(LaneId lane, const std::vector<LaneId>& route, double s_front_m, double speed_mps,
                      const IdmDriver& idm, bool lane_changes = true);

 private:
  struct Impl;
  explicit World(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace interplay::sim
