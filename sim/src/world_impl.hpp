#pragma once
// World's private parts: the per-car state, the lane-occupancy index, and World::Impl, whose
// member functions are split by responsibility, as SUMO splits MSLane / MSCFModel / MSLink /
// MSLCM: world.cpp (the step's orchestration, motion, collisions), world_routing.cpp,
// world_lanes.cpp (occupancy, leaders and followers), world_following.cpp (IDM and every
// longitudinal constraint), world_junction.cpp (gap acceptance, the box), world_lane_change.cpp
// (MOBIL and its execution), world_insertion.cpp (flows), world_ego.cpp.

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <set>

#include "interplay/sim/collision.hpp"
#include "interplay/sim/junction.hpp"
#include "interplay/sim/lane_change.hpp"
#include "interplay/sim/mobil.hpp"
#include "interplay/sim/rng.hpp"
#include "interplay/sim/world.hpp"

namespace interplay::sim {

namespace world_detail {

inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr double kDivergeOverlap_m = 10.0;  // cars this far into a sibling connector still block
inline constexpr double kMergeRange_m = 40.0;      // zipper merging is considered this close to a merge
inline constexpr double kMergeMinGap_m = 0.1;     // the least gap to a car merging in ahead on another connector
inline constexpr double kStopLineBuffer_m = 0.5;   // yielding cars stop this far before the line
inline constexpr double kBoxWaitMargin_m = 1.0;    // in-box waiting: this far before the first zone it yields at
inline constexpr double kLookback_m = 100.0;       // followers are searched this far back
inline constexpr double kMergeRoom_m = 8.0;         // a car waiting to merge stops this far before its lane's end
inline constexpr double kLaneChangeMinGap_m = 2.0;  // bumper-to-bumper room a lane change needs on both sides
inline constexpr double kMaxLaneChangeSlope = 0.2;  // lateral / forward speed during a lane change
inline constexpr double kStandingSpeed_mps = 0.05;  // a leader this slow counts as standing
inline constexpr double kMaxVehicleLength_m = 20.0;  // bounds the scan for cars alongside

enum class Rel { kYield, kPriority, kEqual };

struct ConflictView {
  LaneId foe = kNoLane;
  double my_begin = 0, my_end = 0, foe_begin = 0, foe_end = 0;
  Rel rel = Rel::kEqual;
  Conflict::Kind kind = Conflict::Kind::kCrossing;
};

// Per-car values drawn at spawn.
struct Driver {
  IdmDriver idm;
  double speed_factor = 1.0;
  double speed_cap = kInf;
  double politeness = 0.3, threshold = 0.2, safe_decel = 4.0, bias = 0.15, mandatory_factor = 2.0;
  double lc_period = 1.0, lc_duration = 3.0, lc_hold = 3.0;
  double gap_s = 1.0, critical_gap_s = 0.0;
  double foe_visibility = 0.0;
  bool wait_in_box = false;
  bool adjacent_approach_only = false;
  bool ego_seen_in_zone_only = false;  // JunctionParams::ego_seen_in_zone_only
  bool krauss_insertion = false;  // SUMO's insertion at Krauss's safe speed (IdmParams::krauss_insertion)
  bool krauss_safe_speed = false;  // following bounded by Krauss's safe speed (IdmParams::krauss_safe_speed)
  bool krauss_ballistic = false;
  bool dawdle_on_bounds = false;  // dawdling as Krauss's, whatever bounds the speed (IdmParams::dawdle_on_bounds)  // those Krauss formulas as SUMO's ballistic update has them (IdmParams::krauss_update)
  double tau = 1.0;  // the Krauss tau it stands for (its safe stop speed in the cautious approach)
  double sigma = 0.0;  // dawdling (Krauss's sigma)
  bool lane_changes = true;
};

struct Vehicle {
  AgentId id = -1;
  bool ego = false;
  bool active = true;
  int flow = -1;
  Driver drv;
  double length = 5.0, width = 2.0, coll_length = 3.68, coll_width = 1.47;
  std::vector<LaneId> route;
  int route_pos = 0;  // index of `lane` in route (-1 when off route)
  LaneId lane = kNoLane;
  double s = 0.0;  // front bumper on lane
  double d = 0.0;
  double v = 0.0, a = 0.0;
  LaneId prev_lane = kNoLane;
  // The ego: the lane under its centre, what it reports (AgentState) whichever lane traffic sees
  // it on (WorldOptions::ego_lane).
  LaneId own_lane = kNoLane;
  double own_s = 0.0, own_d = 0.0;
  // Lane change in progress: from lc_from to lane; d goes from lc_d0 to 0.
  LaneId lc_from = kNoLane;
  double lc_t = 0.0, lc_duration = 3.0, lc_d0 = 0.0, lc_from_s0 = 0.0, lc_to_s0 = 0.0;
  double hold_until = -kInf, next_decision = 0.0;
  // Junction: the connector this car has committed to enter.
  LaneId committed = kNoLane;
  // On a connector with an in-box waiting point (wait_in_box): decided to go on past it.
  bool past_wait = false;
  bool yielding = false;
  Pose2 pose;
  double yaw_offset = 0.0;
  Rng noise;  // its own stream for dawdling, so one car's draws never shift another's
  std::string ext_id;  // its id in the other simulator (the SUMO world); "" for a World's own car
};

struct Occ {
  double s;  // front bumper on this lane
  int vi;
};

struct Leader {
  int vi = -1;
  double gap = kInf;
  double v = 0.0;
};

// Per-car values for a traffic car (a flow's driver; nullptr: the scenario's default driver).
Driver draw_driver(const DriverParams& p, const FlowSpec* flow, Rng& rng);

struct FlowState {
  FlowRealisation real;
  Rng rng{0};            // this flow's vehicles' parameters
  double next_time = 0;  // next insertion (even spacing) or next Bernoulli trial (random)
  int pending = 0;       // insertions waiting for space
  int spawned = 0;
  std::optional<std::uint64_t> head_seed;  // the first waiting car's parameters, drawn once
};

// The traffic car in the ego's capture window (the first takeover_min..max m of its start lane,
// by centre; the nearest to the start when several), and a car overlapping the start pose.
struct StartCheck {
  int in_window = -1;
  int overlapping = -1;
};

}  // namespace world_detail

using namespace world_detail;  // private header: only World's own sources include it

struct World::Impl {
  std::shared_ptr<const Scenario> sc;
  const LaneGraph* g = nullptr;
  WorldOptions opt;
  std::uint64_t seed = 0;
  double t = 0.0;
  long steps = 0;
  std::vector<FlowRealisation> flows_drawn;
  std::vector<FlowState> flow_state;
  std::vector<Vehicle> veh;  // by slot; inactive slots are reused only after compaction
  std::vector<std::vector<Occ>> occ;
  std::vector<char> placed_primary, placed_secondary;  // scratch of rebuild_occupancy()
  std::vector<std::vector<ConflictView>> conflicts;  // per lane
  // Per connector: where a wait_in_box car waits inside the junction (front position on the
  // connector), or -1 where it waits at its line (build_tables).
  std::vector<double> box_wait;
  std::vector<std::vector<char>> reach;              // reach[a][b]: b reachable from a
  AgentId next_id = 0;
  int ego_vi = -1;
  std::vector<LaneId> ego_route;
  LaneId ego_lc_target = kNoLane;  // the rule-based ego's lane change in progress
  EgoState ego_exec;
  WorldCounters counters;
  CollisionIndex collisions;
  std::set<std::pair<AgentId, AgentId>> traffic_contacts;  // pairs in contact at the last step
  std::vector<AgentId> ego_contacts;
  std::string ego_taken_over;  // the other simulator's id of the car the ego took over ("": none)

  // ---------------------------------------------------------------- setup and flows

  double lane_len(LaneId l) const { return g->lane(l).length_m(); }
  void build_tables();
  void draw_flows();

  // ---------------------------------------------------------------- routing (world_routing.cpp)

  LaneId route_next(const Vehicle& v) const;
  bool at_route_end(const Vehicle& v) const;
  void sync_route(Vehicle& v);

  // ---------------------------------------------------------------- lane occupancy and queries (world_lanes.cpp; MSLane)

  // Lanes the vehicle's body overlaps besides its own (its old lane during a lane change; for the
  // ego, a neighbour it pokes into).
  LaneId secondary_lane(const Vehicle& v, double* s_out) const;
  // Per-lane lists of the cars on it, sorted by s. They are rebuilt from the previous order (cars
  // keep their order from step to step), so the insertion sort below is linear, not quadratic.
  void rebuild_occupancy();
  // The nearest car ahead of (lane, s_front) along the walker's route: same lane, then the
  // following lanes; at diverges cars on sibling connectors that have not yet left the shared
  // start; at merges cars on the other connector that are closer to the merge point.
  Leader leader_of(const Vehicle& me, int self, LaneId lane, double s_front, double lookahead) const;
  // The nearest car behind (lane, s_front) with its gap to my rear (same lane, then predecessors).
  Leader follower_of(int self, LaneId lane, double s_rear) const;
  // Projection of a point of lane `from` at s onto a lane beside it, searched near the same
  // fraction of its length (lanes side by side have nearly proportional s).
  LanePoint beside(LaneId from, double s, LaneId to, Vec2 p) const;
  // Any car on `lane` whose body overlaps [s_front - length, s_front] widened by the minimum gap.
  bool side_by_side(int self, LaneId lane, double s_front, double length) const;

  // ---------------------------------------------------------------- car following (world_following.cpp; MSCFModel)

  struct Plan {
    double a = 0.0;
    bool yielding = false;
    bool on_safe_speed = false;  // the command is Krauss's safe speed (IdmParams::krauss_safe_speed)
  };

  // IDM with the car's desired speed on `lane`.
  IdmDriver idm_on(const Vehicle& v, LaneId lane) const;
  double follow_accel(const Vehicle& v, LaneId lane, const Leader& l, bool* on_safe_speed = nullptr) const;
  // The acceleration of car `vi` from all constraints (and its junction decision).
  Plan drive(int vi, bool commit, bool lane_change_started = false);

  // ---------------------------------------------------------------- junctions (world_junction.cpp; MSLink)

  // Distance from v's front to the start of the next connector on its route, and that connector.
  LaneId approaching_connector(const Vehicle& v, double* dist) const;
  // Gap acceptance (SUMO-style time windows): may `me` enter connector C, dist_to_line ahead?
  // Only conflicts whose zone on C begins before `zones_before` count (an in-box waiting point).
  bool may_enter(const Vehicle& me, int self, LaneId C, double dist_to_line, double zones_before = kInf) const;
  // Where `v` waits inside connector C (front position on it), or -1: at its line.
  double wait_point(const Vehicle& v, LaneId C) const;
  // Whether a car on connector C may have to give way to someone (SUMO: a link without priority).
  bool yields_on(LaneId C) const;
  // When a car reaches a point `dist` ahead (earliest: accelerating up to its lane's limit).
  double arrival(const Vehicle& v, double dist) const;
  // Cars already in the junction go first (as in SUMO): a car on a crossing connector that reaches
  // the shared zone before me and is still in it when I arrive makes me stop before my zone,
  // whatever the priorities. Returns the distance to that stop (kInf: none).
  double box_foe_gap(const Vehicle& me, int self, LaneId C, double dist_to_conn_start) const;

  // ---------------------------------------------------------------- lane changes (world_lane_change.cpp; MSLCM)

  // MOBIL for one car (Kesting, Treiber & Helbing 2007): returns the lane to change to, or kNoLane.
  LaneId mobil(int vi, bool* mandatory_out) const;
  void start_lane_change(Vehicle& v, LaneId target, bool mandatory);
  // Someone took the gap: go back to the old lane.
  void abort_lane_change(Vehicle& v);
  // Room to go back: the old lane's leader and follower still leave kLaneChangeMinGap_m.
  bool old_lane_free(const Vehicle& v, int vi) const;
  bool gap_taken(const Vehicle& v, int vi) const;

  // ---------------------------------------------------------------- insertion (world_insertion.cpp)

  // Room at the start of `lane` for a car of `length`: false when the gap is under `min_gap`
  // (SUMO refuses an insertion that violates the car's minGap and keeps the car in its queue);
  // else the gap to the rearmost car (infinite when none) and that car's speed.
  bool entry_free(LaneId lane, double length, double min_gap, double* gap_out, double* leader_speed, double* leader_accel,
                  double* leader_b) const;
  void spawn_flows();

  // ---------------------------------------------------------------- motion, collisions (world.cpp)

  void update_pose(Vehicle& v, double dt);
  void advance(Vehicle& v, int vi, double a, double dt);
  void step();
  // Drop despawned cars (slots are renumbered; ids stay).
  void compact();
  // The SUMO world: a car reported by the other simulator, on the lanes (world_external.cpp).
  void place_external(Vehicle& v, const ExternalVehicle& x);
  OrientedBox collision_box(const Vehicle& v) const;
  void check_collisions();
  AgentState to_agent(const Vehicle& v) const;

  // ---------------------------------------------------------------- ego (world_ego.cpp)

  StartCheck check_start() const;
  void project_ego(Vehicle& e);
};

}  // namespace interplay::sim
