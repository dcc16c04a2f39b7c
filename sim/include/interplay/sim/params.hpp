#pragma once
// Parameter structs with documented defaults. Each lists its keys once, in visit(), so one
// mechanism (sim/config.hpp) loads overrides from YAML, validates ranges, dumps the merged
// configuration and writes the reference in docs/configuration.md.

#include "interplay/sim/distribution.hpp"
#include "interplay/sim/idm.hpp"

namespace interplay::sim {

/// Intelligent Driver Model (Treiber, Hennecke & Helbing 2000) per-driver values.
struct IdmParams {
  Distribution desired_speed_factor = Distribution::normal(1.0, 0.1, 0.8, 1.2);  ///< v0 / lane limit
  Distribution max_accel_mps2 = Distribution::constant(2.6);      ///< a_max, 0.5..5
  Distribution comfort_decel_mps2 = Distribution::constant(4.5);  ///< b, 1..9
  /// T: SUMO's Krauss tau, 1 s, as SMARTS writes it. With Krauss's release, SUMO's insertion and
  /// the safe-speed bound a car closes up to s0 + v T as a Krauss car closes up to minGap + tau v
  /// (before them, 0.95 s made up for IDM's wide transients; docs/traffic.md).
  Distribution time_headway_s = Distribution::constant(1.0);
  /// The Krauss tau this driver stands for: what `export-sumo` writes as the vType's tau (SMARTS
  /// writes 1 s). Not used by interplay's own IDM.
  double sumo_tau_s = 1.0;
  Distribution min_gap_m = Distribution::constant(2.5);           ///< s0, 0.5..10
  Distribution delta = Distribution::constant(4.0);               ///< acceleration exponent, 1..8
  double emergency_decel_mps2 = 9.0;  ///< floor of every command, 4..12
  /// Driver imperfection, Krauss's sigma (SMARTS runs SUMO's Krauss with 0.5): every step the
  /// executed acceleration is lowered by sigma * a_max * U(0, 1), as Krauss dawdles its speed
  /// by sigma * a * dt * U(0, 1). 0: noise-free.
  Distribution dawdle_sigma = Distribution::constant(0.5);
  bool plus = true;  ///< IDM+ (min of the free and interaction terms) instead of IDM's sum
  FreeRoad free_road = FreeRoad::kCapped;  ///< free-road law: IDM's smooth approach or a hard cap at v0
  double coolness = 0.99;  ///< ACC model's coolness c (IDM blended with CAH); 0 = plain IDM
  /// Braking for a slower limit ahead (a turn, a minor link's cautious approach) starts once the
  /// constant deceleration it needs reaches this share of b. Krauss brakes as late as its decel
  /// allows (1): SUMO's turning cars all reach 4.5 m/s^2.
  double brake_onset = 1.0;
  /// Stops (lines, conflict zones, dead ends) and slower limits ahead braked for as Krauss does:
  /// late, at the deceleration needed once that reaches brake_onset b, and never faster than
  /// still lets the car brake for them at b (Krauss's free speed); false: IDM's early, gentle stop.
  bool late_braking = true;
  /// Behind a faster leader, the desired gap's dynamic term as Krauss's (the difference of the two
  /// braking distances at b): a car close behind a leader pulling away accelerates and closes up
  /// from below, as SUMO's does, instead of braking and falling back (IdmDriver::krauss_release).
  bool krauss_release = true;
  /// Insertion as SUMO's departSpeed="max" for a Krauss car: as soon as the gap reaches s0, at
  /// Krauss's safe following speed for the car's tau (sumo_tau_s), slower than its leader where
  /// the gap needs it; false: the fastest speed at which the IDM command asks for no more than b/2,
  /// never slower than the leader. Meant with krauss_release, which lets such a car close up.
  bool krauss_insertion = true;
  /// Krauss's safe following speed (SUMO's, for sumo_tau_s) bounds the following command both
  /// ways: never faster than it (braking for it at b at most), and behind a faster leader up to
  /// it (no faster than the free-road term), dawdling there as Krauss does. IDM's interaction
  /// term relaxes toward s* too gently behind a leader pulling away: a car inserted close behind
  /// lags the rising safe speed, falls back and reaches s0 + v T ~3 s early; with this it closes
  /// up as SUMO's car does. Meant with krauss_release and krauss_insertion.
  bool krauss_safe_speed = true;
  /// Which of SUMO's update methods the Krauss rules above (insertion, safe following and stop
  /// speeds) take their formulas from. SMARTS runs SUMO with --default.action-step-length, and
  /// giving that option at all switches SUMO to the ballistic update (measured: its cars then
  /// follow with 0.17-0.19 s longer median headways, and a car inserted close behind its leader
  /// holds its speed ~0.8 s before accelerating); SUMO's default is Euler.
  UpdateScheme krauss_update = UpdateScheme::kBallistic;
  /// Where driver imperfection (dawdle_sigma) acts: on the free-road term and Krauss's floor only
  /// (false), or as Krauss dawdles (MSCFModel_Krauss::dawdle2): on the next speed whatever bounds
  /// it (true). With SUMO's Euler update Krauss regains a dawdled safe speed in one step; with its
  /// ballistic update only at (v1 - v) / tau, so there the dawdled speed piles up into longer gaps.
  bool dawdle_on_bounds = true;

  template <class V>
  void visit(V& v) {
    v.field("desired_speed_factor", desired_speed_factor, 0.1, 2.0, "", "desired speed v0 as a factor of the lane limit, drawn per driver");
    v.field("max_accel_mps2", max_accel_mps2, 0.1, 10.0, "m/s^2", "IDM maximum acceleration a");
    v.field("comfort_decel_mps2", comfort_decel_mps2, 0.5, 12.0, "m/s^2", "IDM comfortable deceleration b");
    v.field("time_headway_s", time_headway_s, 0.1, 5.0, "s", "IDM desired time headway T (calibrated against SUMO's tau = 1 s)");
    v.field("sumo_tau_s", sumo_tau_s, 0.1, 5.0, "s", "the Krauss tau export-sumo writes for this driver (SMARTS: 1 s); not used by the IDM");
    v.field("min_gap_m", min_gap_m, 0.1, 20.0, "m", "IDM bumper-to-bumper gap at standstill s0");
    v.field("delta", delta, 1.0, 10.0, "", "IDM acceleration exponent");
    v.field("emergency_decel_mps2", emergency_decel_mps2, 1.0, 15.0, "m/s^2", "floor of every command (strongest braking)");
    v.field("plus", plus, "IDM+ (Schakel et al. 2012): the min of the free-road and interaction terms, not their sum; gaps stay s0 + v T near v0");
    v.choice("free_road", free_road, {{"smooth", FreeRoad::kSmooth}, {"capped", FreeRoad::kCapped}},
             "free-road law: smooth = IDM's a_max (1 - (v/v0)^delta); capped = a_max up to v0 (Krauss's law, delta -> inf)");
    v.field("coolness", coolness, 0.0, 1.0, "",
            "ACC model (Treiber & Kesting 2013): where IDM over-brakes for a faster or accelerating leader, blend toward the constant-acceleration heuristic; 0 = plain IDM");
    v.field("brake_onset", brake_onset, 0.1, 1.0, "",
            "braking for a slower limit ahead (a turn, a minor link's cautious approach) starts when the deceleration it needs reaches this share of b (Krauss: 1, as late as possible)");
    v.field("late_braking", late_braking,
            "stops and slower limits ahead braked for as Krauss does (nothing until the deceleration needed reaches brake_onset b, never faster than still lets the car brake at b); false: IDM's early, gentle stop");
    v.field("krauss_release", krauss_release,
            "behind a faster leader the desired gap's dynamic term is Krauss's (v^2 - v_lead^2) / (2 b) instead of IDM's v dv / (2 sqrt(a b)): a car close behind a leader pulling away closes up from below instead of falling back");
    v.field("krauss_insertion", krauss_insertion,
            "insert as SUMO does a Krauss car (departSpeed max): once the gap reaches s0, at Krauss's safe following speed for sumo_tau_s, slower than the leader if need be; false: the fastest speed with an IDM command of -b/2 or more, never slower than the leader");
    v.choice("krauss_update", krauss_update, {{"euler", UpdateScheme::kEuler}, {"ballistic", UpdateScheme::kBallistic}},
             "SUMO's update the Krauss rules (insertion, safe following and stop speeds) follow: euler (SUMO's default) or ballistic (SUMO as SMARTS runs it: --default.action-step-length switches it to ballistic)");
    v.field("dawdle_on_bounds", dawdle_on_bounds,
            "dawdling as Krauss's: on the next speed whatever bounds it (leaders, stops, junctions), below a_max in proportion to that speed; false: on the free-road term and Krauss's floor only");
    v.field("krauss_safe_speed", krauss_safe_speed,
            "Krauss's safe following speed for sumo_tau_s bounds the following command: never faster (braking for it at b at most) and, behind a faster leader, up to it (dawdling there as Krauss does): a car close behind a leader pulling away closes up as SUMO's does; false: IDM's command alone");
    v.field("dawdle_sigma", dawdle_sigma, 0.0, 1.0, "",
            "driver imperfection like Krauss's sigma: each step the acceleration drops by sigma a_max U(0,1); 0 = noise-free");
  }
};

/// MOBIL lane changes (Kesting, Treiber & Helbing 2007) per-driver values.
struct MobilParams {
  Distribution politeness = Distribution::uniform(0.1, 0.5);        ///< p, 0..1
  Distribution threshold_mps2 = Distribution::constant(0.2);        ///< Delta a_th
  Distribution safe_decel_mps2 = Distribution::constant(4.0);       ///< b_safe
  Distribution keep_right_bias_mps2 = Distribution::uniform(0.1, 0.2);  ///< Delta a_bias
  double mandatory_safety_factor = 2.0;  ///< mandatory changes accept factor x b_safe

  template <class V>
  void visit(V& v) {
    v.field("politeness", politeness, 0.0, 1.0, "", "MOBIL politeness p: weight of the followers' disadvantage");
    v.field("threshold_mps2", threshold_mps2, 0.0, 5.0, "m/s^2", "MOBIL incentive threshold");
    v.field("safe_decel_mps2", safe_decel_mps2, 0.5, 12.0, "m/s^2", "MOBIL safety: the new follower may have to brake at most this hard");
    v.field("keep_right_bias_mps2", keep_right_bias_mps2, 0.0, 5.0, "m/s^2", "MOBIL bias toward the right lane");
    v.field("mandatory_safety_factor", mandatory_safety_factor, 1.0, 5.0, "", "mandatory changes accept up to this factor x the safe deceleration near the lane end");
  }
};

/// Timing of continuous lane changes.
struct LaneChangeParams {
  double decision_period_s = 1.0;  ///< MOBIL is evaluated this often (random phase per car)
  double duration_s = 3.0;         ///< lateral move duration
  double hold_s = 3.0;             ///< minimum time between two changes

  template <class V>
  void visit(V& v) {
    v.field("decision_period_s", decision_period_s, 0.1, 10.0, "s", "MOBIL is evaluated this often (random phase per car)");
    v.field("duration_s", duration_s, 0.5, 10.0, "s", "duration of the lateral move of a lane change");
    v.field("hold_s", hold_s, 0.0, 30.0, "s", "minimum time between two lane changes");
  }
};

/// Gap acceptance at unsignalized junctions.
struct JunctionParams {
  Distribution gap_s = Distribution::constant(1.0);               ///< safety gap after a foe leaves
  /// The least time an approaching priority foe may be away when a car goes ahead of it, on top of
  /// the window (0: SUMO's windows only; the HCM's 4-7 s critical gaps left minor-road queues far
  /// longer than SUMO's on the same flows).
  Distribution critical_gap_s = Distribution::constant(0.0);
  /// SUMO's foe visibility on a minor link (4.5 m unless the network says otherwise): a car that
  /// must yield to someone on its connector and is farther from the line than this arrives no
  /// faster than it could stop from once it sees the foes (MSVehicle's cautious approach). 0: off.
  double foe_visibility_m = 4.5;
  /// SUMO's internal junction (netconvert builds one for each major-road left turn): a car whose
  /// connector has priority over every zone it reaches before the first one where it must give
  /// way enters without a gap test and waits inside the junction, 1 m before that zone (SUMO's
  /// left turners stand 3.71 m into this intersection's box), taking the gap there. false: it
  /// waits at its line.
  bool wait_in_box = true;
  /// SUMO's link foes: a car entering a multi-lane priority road yields to its through traffic on
  /// the neighbouring lane (an adjacent merge; SUMO's junction logic has the same foes), but only
  /// while that traffic approaches its line: a car past its link is no longer announced there,
  /// and on its parallel internal lane it is no link leader. false: also while it is in the
  /// junction, until it has cleared the zone.
  bool adjacent_approach_only = true;
  /// The ego as SMARTS puts it into SUMO: a vehicle without a route announces no approach at any
  /// link, and SUMO's car holds for a car on a foe internal lane only once that car's front has
  /// entered the crossing point (MSLink::getLeaderInfo, "inTheWay"); before, an unannounced car
  /// is ignored. So a car in the junction holds for the ego only once the ego's front is in the
  /// zone they share. false: as for any car, once it is on the foe connector.
  bool ego_seen_in_zone_only = true;

  template <class V>
  void visit(V& v) {
    v.field("gap_s", gap_s, 0.0, 10.0, "s", "safety gap kept after a priority foe leaves a conflict zone");
    v.field("foe_visibility_m", foe_visibility_m, 0.0, 100.0, "m",
            "a car yielding on its connector approaches its line no faster than lets it stop once within this distance (SUMO's minor-link visibility, 4.5 m); 0 = off");
    v.field("wait_in_box", wait_in_box,
            "a car whose connector has priority over every zone before the first one where it gives way (a major-road left turn) enters and waits inside the junction, 1 m before that zone (SUMO's internal junction); false = at its line");
    v.field("adjacent_approach_only", adjacent_approach_only,
            "a car entering a multi-lane priority road yields to through traffic on the neighbouring lane only while that traffic approaches its line, not once it is in the junction (SUMO's link foes); false = until it has cleared the zone");
    v.field("ego_seen_in_zone_only", ego_seen_in_zone_only,
            "a car at a crossing holds for the ego in the junction only once the ego's front is in the zone they share (SMARTS's route-less ego in SUMO); false = once the ego is on the foe connector, as for any car");
    v.field("critical_gap_s", critical_gap_s, 0.0, 20.0, "s", "least time an approaching priority foe may be away when a car goes ahead of it, besides the window (0 = SUMO's windows only)");
  }
};

/// Everything a traffic driver draws at spawn.
struct DriverParams {
  IdmParams idm;
  MobilParams mobil;
  LaneChangeParams lane_change;
  JunctionParams junction;

  template <class V>
  void visit(V& v) {
    v.section("idm", idm, "car following (Treiber et al. 2000)");
    v.section("mobil", mobil, "lane-change decisions (Kesting et al. 2007)");
    v.section("lane_change", lane_change, "timing of continuous lane changes");
    v.section("junction", junction, "gap acceptance at unsignalized junctions");
  }
};

/// Traffic vehicle body: SUMO drove 5 m cars; SMARTS collided a 3.68 x 1.47 box at the car's front.
struct VehicleParams {
  double length_m = 5.0;
  double width_m = 2.0;
  double collision_length_m = 3.68;
  double collision_width_m = 1.47;

  template <class V>
  void visit(V& v) {
    v.field("length_m", length_m, 1.0, 20.0, "m", "traffic car body length (SUMO: 5)");
    v.field("width_m", width_m, 0.5, 4.0, "m", "traffic car body width");
    v.field("collision_length_m", collision_length_m, 0.5, 20.0, "m", "collision box length at the car's front (SMARTS: 3.68)");
    v.field("collision_width_m", collision_width_m, 0.5, 4.0, "m", "collision box width (SMARTS: 1.47)");
  }
};

/// World stepping and episode limits.
struct SimulationParams {
  double step_s = 0.1;        ///< simulation step
  int episode_steps = 800;    ///< limit counted from the ego's appearance
  double off_road_margin_m = 0.1;  ///< lane strips are widened by this for the off-road test

  template <class V>
  void visit(V& v) {
    v.field("step_s", step_s, 0.01, 1.0, "s", "simulation step");
    v.field("episode_steps", episode_steps, 1, 100000, "steps", "episode limit, counted from the ego's appearance");
    v.field("off_road_margin_m", off_road_margin_m, 0.0, 2.0, "m", "lane strips are widened by this for the off-road test");
  }
};

}  // namespace interplay::sim
