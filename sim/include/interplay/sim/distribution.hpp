#pragma once
// Per-driver parameter distributions as a scenario file declares them.

#include <algorithm>
#include <string>

#include "interplay/sim/rng.hpp"

namespace interplay::sim {

/// A scalar drawn once per driver at spawn. Written in YAML as a number (constant),
/// `{uniform: [lo, hi]}` or `{normal: {mean, std, min, max}}` (clipped to [min, max]).
struct Distribution {
  enum class Kind { kConstant, kUniform, kNormal };
  Kind kind = Kind::kConstant;
  double a = 0.0;  ///< constant value, uniform lower bound, or normal mean
  double b = 0.0;  ///< uniform upper bound, or normal standard deviation
  double min = 0.0;  ///< clip range of a normal draw
  double max = 0.0;

  static Distribution constant(double v) { return {Kind::kConstant, v, v, v, v}; }
  static Distribution uniform(double lo, double hi) { return {Kind::kUniform, lo, hi, lo, hi}; }
  static Distribution normal(double mean, double std, double lo, double hi) {
    return {Kind::kNormal, mean, std, lo, hi};
  }
  /// Smallest and largest value a draw can take.
  double lowest() const { return kind == Kind::kConstant ? a : min; }
  double highest() const { return kind == Kind::kConstant ? a : max; }
  double mean() const { return kind == Kind::kUniform ? 0.5 * (a + b) : a; }
  std::string describe() const;
  /// One draw (a normal is clipped to [min, max]).
  double sample(Rng& rng) const {
    switch (kind) {
      case Kind::kConstant: return a;
      case Kind::kUniform: return rng.uniform(a, b);
      case Kind::kNormal: return std::clamp(a + b * rng.normal(), min, max);
    }
    return a;
  }
};

}  // namespace interplay::sim
