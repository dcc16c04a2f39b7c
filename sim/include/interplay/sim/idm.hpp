#pragma once
// Intelligent Driver Model: Treiber, Hennecke & Helbing, "Congested traffic states in empirical
// observations and microscopic simulations", Phys. Rev. E 62 (2000). Free functions over plain
// values so one formula can be tested without a world.

namespace interplay::sim {

/// How a driver below its desired speed accelerates on a free road.
enum class FreeRoad {
  kSmooth,  ///< IDM's a_max (1 - (v/v0)^delta): v0 is approached asymptotically
  /// a_max up to v0, then held (delta -> infinity, a hard cap; Krauss's free-road law). With
  /// driver noise IDM's smooth law settles where a_max (1 - (v/v0)^delta) equals the mean noise
  /// (~0.93 v0 at sigma 0.5, delta 4) and a car that fell back never closes up; Krauss cruises
  /// within sigma a dt of v0 and closes gaps at full acceleration.
  kCapped,
};

/// One driver's IDM values (drawn at spawn).
struct IdmDriver {
  double v0_mps = 13.89;        ///< desired speed
  double a_max_mps2 = 2.6;      ///< maximum acceleration
  double b_mps2 = 4.5;          ///< comfortable deceleration
  double T_s = 1.0;             ///< time headway
  double s0_m = 2.5;            ///< minimum gap
  double delta = 4.0;           ///< acceleration exponent
  double emergency_mps2 = 9.0;  ///< floor of every command (a >= -emergency)
  /// IDM+ (Schakel, Knoop & van Arem 2012): a = a_max min(1 - (v/v0)^delta, 1 - (s*/s)^2)
  /// instead of IDM's sum of the two terms. Its equilibrium gap is s* at every speed, so a
  /// column running at its desired speed keeps s0 + v T, where IDM's gap grows without bound
  /// as v -> v0 (SUMO's Krauss keeps tau v).
  bool plus = false;
  FreeRoad free_road = FreeRoad::kSmooth;
  /// The ACC model's coolness c (Treiber & Kesting, Traffic Flow Dynamics, 2013, sec. 11.3.7):
  /// where IDM brakes harder than the constant-acceleration heuristic (CAH) says the situation
  /// needs - a leader that is faster or pulling away, a car that just cut in or was inserted
  /// close - the command blends toward CAH. 0: plain IDM; 0.99 the book's value.
  double coolness = 0.0;
  /// Braking for a slower limit ahead starts when the deceleration it needs reaches this share of
  /// b (1: as late as Krauss).
  double brake_onset = 0.5;
  /// Stops (a line, a conflict zone, a dead end) and slower limits ahead: false, IDM's stop (early
  /// and gentle, capped at the deceleration the distance needs) and braking at brake_onset b for a
  /// limit; true, Krauss's: nothing until the deceleration needed reaches brake_onset b, then that
  /// deceleration, and never faster than still lets the car brake for them at b.
  bool late_braking = false;
  /// Behind a faster leader (dv < 0) the desired gap's dynamic term is Krauss's (v^2 - v_l^2) / (2 b),
  /// the difference of the two braking distances at b, instead of IDM's v dv / (2 sqrt(a_max b)).
  /// IDM's term is small there, so a car close behind a leader that pulls away brakes (down to s*
  /// ~ s0 + v T) and falls back far beyond s0 + v T, where a Krauss car accelerates and closes up
  /// from below. Approaching a slower leader or a stop (dv >= 0) is IDM's as before.
  bool krauss_release = false;
};

/// Time integration of one step.
enum class UpdateScheme {
  kBallistic,  ///< v += a dt, x += v dt + a dt^2 / 2; a car whose speed would turn negative stops inside the step
  kEuler,      ///< semi-implicit Euler: v += a dt (>= 0), x += v_new dt
  /// Ballistic with the speed clamped at 0 at the end of the step: SUMO's IDM in SUMO's ballistic
  /// update (MSCFModel_IDM returns max(0, v + a dt), so a stopping car brakes at v / dt over the
  /// whole step and covers v dt / 2 instead of v^2 / (2 |a|)), in SUMO's order of operations.
  kBallisticClamped,
};

/// The schemes' names as scenario files and the command line spell them.
inline const char* update_scheme_name(UpdateScheme s) {
  return s == UpdateScheme::kEuler ? "euler" : s == UpdateScheme::kBallisticClamped ? "ballistic_clamped" : "ballistic";
}

/// Free-road term: a_max (1 - (v/v0)^delta) up to v0 (kCapped: a_max, but no more than reaches
/// v0 in one step of kCapStep_s); above v0 (a lowered limit) the linear a_max (1 - v/v0), so the
/// car slows without slamming on the brakes.
double idm_free_acceleration(const IdmDriver& d, double v_mps);

/// The capped law's horizon: the acceleration that reaches v0 within this time, at most a_max
/// (the simulator's step; a value type cannot know the step, and every scenario runs at 0.1 s).
inline constexpr double kCapStep_s = 0.1;

/// The desired gap s* = s0 + max(0, v T + v dv / (2 sqrt(a_max b))); with d.krauss_release and
/// dv < 0, s0 + max(0, v T + (v^2 - v_l^2) / (2 b)).
double idm_desired_gap(const IdmDriver& d, double v_mps, double dv_mps);

/// IDM with a leader: free term - a_max (s*/s)^2, floored at -emergency. gap_m is bumper to
/// bumper; dv = v - v_leader (> 0 closing). A gap <= 0 gives -emergency.
double idm_acceleration(const IdmDriver& d, double v_mps, double gap_m, double dv_mps);

/// The same with the leader's acceleration a_lead: with d.coolness > 0 the ACC model (IDM
/// blended with the constant-acceleration heuristic); with 0, idm_acceleration above.
double idm_acceleration(const IdmDriver& d, double v_mps, double gap_m, double dv_mps, double a_lead_mps2);

/// The constant-acceleration heuristic: the acceleration that just avoids a crash if the leader
/// keeps its acceleration min(a_lead, a_max) (and the gap stays positive).
double cah_acceleration(const IdmDriver& d, double v_mps, double gap_m, double v_lead_mps, double a_lead_mps2);

/// Only the interaction part of IDM for a standing obstacle at gap_m (a virtual leader of
/// length 0), combined with the free term: the same as idm_acceleration(d, v, gap, v).
inline double idm_stop_at(const IdmDriver& d, double v_mps, double gap_m) { return idm_acceleration(d, v_mps, gap_m, v_mps); }

struct LongitudinalState {
  double position_m = 0.0;
  double speed_mps = 0.0;
};

/// Advances position and speed by dt with acceleration a; never reverses.
LongitudinalState integrate(UpdateScheme scheme, LongitudinalState x, double a_mps2, double dt_s);

}  // namespace interplay::sim
