#pragma once
// MOBIL, "Minimizing Overall Braking Induced by Lane changes" (Kesting, Treiber & Helbing 2007):
// the decision as a pure function of the accelerations before and after a change.

namespace interplay::sim {

/// Accelerations of the changing car c, its new follower n and its old follower o, before and
/// after the change (a tilde in the paper is *_new here).
struct MobilAccelerations {
  double c = 0.0, c_new = 0.0;
  double n = 0.0, n_new = 0.0;
  double o = 0.0, o_new = 0.0;
};

struct MobilDriver {
  double politeness = 0.3;      ///< p
  double threshold_mps2 = 0.2;  ///< Delta a_th
  double bias_mps2 = 0.15;      ///< Delta a_bias (keep right)
  double safe_decel_mps2 = 4.0; ///< b_safe
};

/// Safety criterion: the new follower need not brake harder than b_safe.
inline bool mobil_safe(const MobilAccelerations& a, double b_safe_mps2) { return a.n_new >= -b_safe_mps2; }

/// Incentive: (a~c - ac) + p [(a~n - an) + (a~o - ao)].
inline double mobil_gain(const MobilAccelerations& a, double politeness) {
  return (a.c_new - a.c) + politeness * ((a.n_new - a.n) + (a.o_new - a.o));
}

/// A discretionary change toward `direction` (+1 left, -1 right) is taken when it is safe and its
/// gain beats the threshold, raised by the keep-right bias for a move left and lowered for a move right.
inline bool mobil_accept(const MobilAccelerations& a, const MobilDriver& d, int direction) {
  if (!mobil_safe(a, d.safe_decel_mps2)) return false;
  const double need = d.threshold_mps2 + (direction > 0 ? d.bias_mps2 : -d.bias_mps2);
  return mobil_gain(a, d.politeness) > need;
}

}  // namespace interplay::sim
