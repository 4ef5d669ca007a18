#pragma once
// The statistics every report of tvcbf uses (run summaries, batches, sweeps),
// so that a quantile or a confidence interval means the same everywhere.

#include <cstdint>
#include <vector>

namespace tvcbf {

/// The q-quantile (q in [0, 1], clamped) of `values` (any order) by linear
/// interpolation between order statistics (R type 7, numpy's default).
/// NaN for an empty sample.
double Quantile(std::vector<double> values, double q);
/// The same for values already sorted ascending (no copy).
double QuantileOfSorted(const std::vector<double>& sorted, double q);

struct Interval {
  double lo = 0, hi = 0;
};
/// Wilson score interval of a binomial proportion k / n, clamped to [0, 1];
/// exactly 0 at k = 0 and 1 at k = n; NaN bounds for n = 0 or k > n.
Interval WilsonInterval(std::uint64_t k, std::uint64_t n, double z = 1.96);

}  // namespace tvcbf
