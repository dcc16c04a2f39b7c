#include "eval/intervals.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>

namespace interplay::app {

std::pair<double, double> wilson_interval(int k, int n) {
  if (n <= 0) return {0.0, 1.0};
  const double z = 1.959963984540054, p = static_cast<double>(k) / n, z2 = z * z / n;
  const double centre = (p + z2 / 2.0) / (1.0 + z2), half = z * std::sqrt(p * (1.0 - p) / n + z * z / (4.0 * n * n)) / (1.0 + z2);
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

double t975(int df) {
  // A table rather than the incomplete beta function: the tables must be the same bits on every
  // machine, and libm's exp / log / lgamma may differ in their last bits between CPUs.
  static constexpr double kT[] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
                                  2.201,  2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
                                  2.080,  2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};
  if (df < 1) df = 1;
  if (df <= static_cast<int>(std::size(kT))) return kT[df - 1];
  if (df < 40) return kT[std::size(kT) - 1];
  if (df < 60) return 2.021;
  if (df < 120) return 2.000;
  return 1.980;
}

namespace {
double mean(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m += x;
  return m / static_cast<double>(v.size());
}
// The sample variance (k - 1 in the denominator).
double variance(const std::vector<double>& v, double m) {
  double ss = 0.0;
  for (double x : v) ss += (x - m) * (x - m);
  return ss / static_cast<double>(v.size() - 1);
}
}  // namespace

std::pair<double, std::pair<double, double>> mean_interval(const std::vector<double>& v) {
  const double m = mean(v);
  if (v.size() < 2) return {m, {m, m}};
  const double sd = std::sqrt(variance(v, m));
  const double h = t975(static_cast<int>(v.size()) - 1) * sd / std::sqrt(static_cast<double>(v.size()));
  return {m, {std::max(0.0, m - h), std::min(1.0, m + h)}};
}

Difference welch_difference(const std::vector<double>& a, const std::vector<double>& b) {
  Difference d;
  if (a.empty() || b.empty()) return d;
  const double ma = mean(a), mb = mean(b);
  d.value = ma - mb;
  const double va = a.size() > 1 ? variance(a, ma) / static_cast<double>(a.size()) : 0.0;
  const double vb = b.size() > 1 ? variance(b, mb) / static_cast<double>(b.size()) : 0.0;
  double t = 0.0;
  if (a.size() > 1 && b.size() > 1) {
    const double num = (va + vb) * (va + vb);
    const double den = va * va / static_cast<double>(a.size() - 1) + vb * vb / static_cast<double>(b.size() - 1);
    // Both sets constant: no spread, df does not matter.
    const int df = den > 0.0 ? static_cast<int>(std::floor(num / den)) : static_cast<int>(a.size() + b.size() - 2);
    t = t975(df);
  } else if (a.size() > 1) {
    t = t975(static_cast<int>(a.size()) - 1);
  } else if (b.size() > 1) {
    t = t975(static_cast<int>(b.size()) - 1);
  }
  const double h = t * std::sqrt(va + vb);
  d.lo = d.value - h;
  d.hi = d.value + h;
  return d;
}

Difference newcombe_difference(int k1, int n1, int k2, int n2) {
  const double p1 = n1 > 0 ? static_cast<double>(k1) / n1 : 0.0, p2 = n2 > 0 ? static_cast<double>(k2) / n2 : 0.0;
  const auto [l1, u1] = wilson_interval(k1, n1);
  const auto [l2, u2] = wilson_interval(k2, n2);
  Difference d;
  d.value = p1 - p2;
  d.lo = d.value - std::sqrt((p1 - l1) * (p1 - l1) + (u2 - p2) * (u2 - p2));
  d.hi = d.value + std::sqrt((u1 - p1) * (u1 - p1) + (p2 - l2) * (p2 - l2));
  return d;
}

}  // namespace interplay::app
