#pragma once
// Polynomials for motion profiles (Werling et al. 2010, "Optimal trajectory generation for dynamic
// street scenarios in a Frenet frame"): one interface whatever the degree.

#include <array>

namespace interplay::sim {

/// x(t) = sum c_i t^i on [0, T]; beyond T it continues with the end state's velocity (constant).
class Polynomial1d {
 public:
  double position(double t) const;
  double velocity(double t) const;
  double acceleration(double t) const;
  double jerk(double t) const;
  double duration() const { return T_; }

  /// Quintic: x(0) = x0, x'(0) = v0, x''(0) = a0, x(T) = x1, x'(T) = v1, x''(T) = a1.
  static Polynomial1d quintic(double x0, double v0, double a0, double x1, double v1, double a1, double T);
  /// Quartic: x(0) = x0, x'(0) = v0, x''(0) = a0, x'(T) = v1, x''(T) = a1 (end position free).
  static Polynomial1d quartic_velocity(double x0, double v0, double a0, double v1, double a1, double T);
  /// Cubic speed profile: v(0) = v0, v'(0) = a0, v(T) = v1, v'(T) = 0; this polynomial is the
  /// position, its integral from x0.
  static Polynomial1d cubic_speed(double x0, double v0, double a0, double v1, double T);

 private:
  std::array<double, 6> c_{};  // c0..c5
  double T_ = 0.0;
};

}  // namespace interplay::sim
