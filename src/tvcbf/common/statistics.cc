#include "tvcbf/common/statistics.h"

#include <algorithm>
#include <cmath>

namespace tvcbf {

double QuantileOfSorted(const std::vector<double>& v, double q) {
  if (v.empty()) return std::nan("");
  const double h = static_cast<double>(v.size() - 1) * std::clamp(q, 0.0, 1.0);
  const size_t i = static_cast<size_t>(std::floor(h));
  if (i + 1 >= v.size()) return v.back();
  const double x = v[i] + (h - static_cast<double>(i)) * (v[i + 1] - v[i]);
  return std::clamp(x, v[i], v[i + 1]);  // rounding never leaves the segment: quantiles stay ordered
}

double Quantile(std::vector<double> values, double q) {
  std::sort(values.begin(), values.end());
  return QuantileOfSorted(values, q);
}

Interval WilsonInterval(std::uint64_t k, std::uint64_t n, double z) {
  if (n == 0 || k > n) return {std::nan(""), std::nan("")};
  const double nn = static_cast<double>(n);
  const double p = static_cast<double>(k) / nn;
  const double z2 = z * z;
  const double denom = 1 + z2 / nn;
  const double center = (p + z2 / (2 * nn)) / denom;
  const double half = z / denom * std::sqrt(p * (1 - p) / nn + z2 / (4 * nn * nn));
  Interval iv;
  iv.lo = k == 0 ? 0.0 : std::max(0.0, center - half);
  iv.hi = k == n ? 1.0 : std::min(1.0, center + half);
  return iv;
}

}  // namespace tvcbf
