#pragma once
// The 95 % intervals of the experiment's tables: of one method's success (Wilson over the test
// flows, or a t interval across training runs) and of the difference between two methods.

#include <utility>
#include <vector>

namespace interplay::app {

/// Wilson score interval (95 %) of k successes in n trials.
std::pair<double, double> wilson_interval(int k, int n);

/// The two-sided 95 % quantile of Student's t with `df` degrees of freedom (t_0.975), from a
/// table (3 decimals); a df between tabulated ones takes the lower one's, which is wider.
double t975(int df);

/// Mean of a few values and its 95 % t interval (k - 1 degrees of freedom), clipped to [0, 1];
/// one value gives an interval of zero width.
std::pair<double, std::pair<double, double>> mean_interval(const std::vector<double>& v);

/// A difference a - b and its 95 % interval.
struct Difference {
  double value = 0.0, lo = 0.0, hi = 0.0;
};

/// a - b for values measured per training run: Welch's t interval when both have two runs or
/// more (Welch-Satterthwaite degrees of freedom, rounded down); a's own t interval when b has one
/// run (a fixed method, such as CVTR, whose result does not vary with a training seed), and b's
/// when a has one. Both with one run: no interval here (use newcombe_difference).
Difference welch_difference(const std::vector<double>& a, const std::vector<double>& b);

/// p1 - p2 of two proportions k1 / n1 and k2 / n2 with Newcombe's hybrid score interval (his
/// method 10, from the two Wilson intervals).
Difference newcombe_difference(int k1, int n1, int k2, int n2);

}  // namespace interplay::app
