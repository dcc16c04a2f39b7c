#include "interplay/sim/polynomial.hpp"

#include <algorithm>

namespace interplay::sim {

namespace {
double eval(const std::array<double, 6>& c, double t) {
  return c[0] + t * (c[1] + t * (c[2] + t * (c[3] + t * (c[4] + t * c[5]))));
}
double d1(const std::array<double, 6>& c, double t) {
  return c[1] + t * (2 * c[2] + t * (3 * c[3] + t * (4 * c[4] + t * 5 * c[5])));
}
double d2(const std::array<double, 6>& c, double t) { return 2 * c[2] + t * (6 * c[3] + t * (12 * c[4] + t * 20 * c[5])); }
double d3(const std::array<double, 6>& c, double t) { return 6 * c[3] + t * (24 * c[4] + t * 60 * c[5]); }
}  // namespace

double Polynomial1d::position(double t) const {
  if (t <= T_) return eval(c_, std::max(t, 0.0));
  return eval(c_, T_) + d1(c_, T_) * (t - T_);
}
double Polynomial1d::velocity(double t) const { return d1(c_, std::clamp(t, 0.0, T_)); }
double Polynomial1d::acceleration(double t) const { return t > T_ ? 0.0 : d2(c_, std::max(t, 0.0)); }
double Polynomial1d::jerk(double t) const { return t > T_ ? 0.0 : d3(c_, std::max(t, 0.0)); }

Polynomial1d Polynomial1d::quintic(double x0, double v0, double a0, double x1, double v1, double a1, double T) {
  // c0..c2 from the start; c3..c5 solve the 3x3 end conditions (closed form).
  Polynomial1d p;
  p.T_ = T;
  const double T2 = T * T, T3 = T2 * T, T4 = T3 * T, T5 = T4 * T;
  const double h = x1 - (x0 + v0 * T + 0.5 * a0 * T2);
  const double hv = v1 - (v0 + a0 * T);
  const double ha = a1 - a0;
  p.c_ = {x0, v0, 0.5 * a0, (20 * h - 8 * hv * T + ha * T2) / (2 * T3), (-30 * h + 14 * hv * T - 2 * ha * T2) / (2 * T4),
          (12 * h - 6 * hv * T + ha * T2) / (2 * T5)};
  return p;
}

Polynomial1d Polynomial1d::quartic_velocity(double x0, double v0, double a0, double v1, double a1, double T) {
  Polynomial1d p;
  p.T_ = T;
  const double T2 = T * T, T3 = T2 * T;
  const double hv = v1 - v0 - a0 * T;
  const double ha = a1 - a0;
  const double c3 = (3 * hv - ha * T) / (3 * T2);
  const double c4 = (ha * T - 2 * hv) / (4 * T3);
  p.c_ = {x0, v0, 0.5 * a0, c3, c4, 0.0};
  return p;
}

Polynomial1d Polynomial1d::cubic_speed(double x0, double v0, double a0, double v1, double T) {
  // v(t) = v0 + a0 t + k2 t^2 + k3 t^3 with v(T) = v1, v'(T) = 0.
  const double T2 = T * T, T3 = T2 * T;
  const double k2 = (3 * (v1 - v0) - 2 * a0 * T) / T2;
  const double k3 = (a0 * T - 2 * (v1 - v0)) / T3;
  Polynomial1d p;
  p.T_ = T;
  p.c_ = {x0, v0, 0.5 * a0, k2 / 3.0, k3 / 4.0, 0.0};
  return p;
}

}  // namespace interplay::sim
