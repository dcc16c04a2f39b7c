#include <doctest/doctest.h>

#include "eval/intervals.hpp"

using namespace interplay::app;

TEST_CASE("t975: the table's values, and the lower df's between tabulated ones") {
  CHECK(t975(1) == 12.706);
  CHECK(t975(4) == 2.776);  // five training seeds
  CHECK(t975(30) == 2.042);
  CHECK(t975(35) == 2.042);
  CHECK(t975(59) == 2.021);
  CHECK(t975(1000) == 1.980);
  CHECK(t975(0) == 12.706);
}

TEST_CASE("mean_interval: the mean and a t interval with k - 1 degrees of freedom, clipped to [0, 1]") {
  const auto [m, ci] = mean_interval({0.90, 0.92, 0.94, 0.96, 0.98});
  CHECK(m == doctest::Approx(0.94));
  // sd = 0.0316228, t(4) = 2.776: half width 0.03926.
  CHECK(ci.first == doctest::Approx(0.94 - 0.039259).epsilon(1e-4));
  CHECK(ci.second == doctest::Approx(0.94 + 0.039259).epsilon(1e-4));
  CHECK(mean_interval({0.97, 0.99, 1.0}).second.second == 1.0);
  const auto one = mean_interval({0.5});
  CHECK(one.second.first == 0.5);
  CHECK(one.second.second == 0.5);
}

TEST_CASE("welch_difference: Welch-Satterthwaite degrees of freedom, rounded down") {
  // va / n = 0.01 / 3, vb / n = 0.0125 / 12: df = 3.23 -> 3, t = 3.182, half width 3.182 * 0.066144.
  const Difference d = welch_difference({0.5, 0.6, 0.7}, {0.4, 0.45, 0.5, 0.55});
  CHECK(d.value == doctest::Approx(0.125));
  CHECK(d.lo == doctest::Approx(0.125 - 0.210471).epsilon(1e-4));
  CHECK(d.hi == doctest::Approx(0.125 + 0.210471).epsilon(1e-4));
}

TEST_CASE("welch_difference: a method with one run is taken as fixed") {
  const Difference d = welch_difference({0.90, 0.92, 0.94, 0.96, 0.98}, {0.95});
  CHECK(d.value == doctest::Approx(-0.01));
  CHECK(d.lo == doctest::Approx(-0.01 - 0.039259).epsilon(1e-4));
  CHECK(d.hi == doctest::Approx(-0.01 + 0.039259).epsilon(1e-4));
  const Difference e = welch_difference({0.95}, {0.90, 0.92, 0.94, 0.96, 0.98});
  CHECK(e.value == doctest::Approx(0.01));
  CHECK(e.hi - e.value == doctest::Approx(0.039259).epsilon(1e-4));
}

TEST_CASE("newcombe_difference: Newcombe's (1998) example for his method 10") {
  // 56/70 against 48/80: 0.2000 with the interval 0.0524 to 0.3339 (Statistics in Medicine 17, table II).
  const Difference d = newcombe_difference(56, 70, 48, 80);
  CHECK(d.value == doctest::Approx(0.2));
  CHECK(d.lo == doctest::Approx(0.0524).epsilon(2e-3));
  CHECK(d.hi == doctest::Approx(0.3339).epsilon(2e-3));
}

TEST_CASE("wilson_interval: a known value and the edges") {
  const auto [lo, hi] = wilson_interval(47, 50);
  CHECK(lo == doctest::Approx(0.8376).epsilon(1e-3));
  CHECK(hi == doctest::Approx(0.9794).epsilon(1e-3));
  CHECK(wilson_interval(0, 0).first == 0.0);
  CHECK(wilson_interval(0, 0).second == 1.0);
  CHECK(wilson_interval(50, 50).second == 1.0);
}
