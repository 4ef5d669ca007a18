#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "tvcbf/common/check.h"
#include "tvcbf/common/format.h"
#include "tvcbf/common/statistics.h"

namespace tvcbf {
namespace {

TEST(FormatNumber, ShortestRoundTrip) {
  EXPECT_EQ(FormatNumber(0.1), "0.1");
  EXPECT_EQ(FormatNumber(-1), "-1");
  EXPECT_EQ(FormatNumber(1.0 / 3.0), "0.3333333333333333");
  EXPECT_EQ(FormatNumber(0.1 + 0.2), "0.30000000000000004");
  EXPECT_EQ(FormatNumber(1e300), "1e+300");
  EXPECT_EQ(FormatNumber(std::nan("")), "nan");
  EXPECT_EQ(FormatNumber(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(FormatNumber(-std::numeric_limits<double>::infinity()), "-inf");
  for (double v : {0.1, 1.0 / 3.0, 2.5e-17, 123456789.123456789, -7.000000000000001}) {
    EXPECT_EQ(std::stod(FormatNumber(v)), v) << FormatNumber(v);
  }
  EXPECT_EQ(FormatVector(Eigen::Vector3d(1, 0.5, -2)), "[1,0.5,-2]");
  EXPECT_EQ(FormatMatrix(-Eigen::Matrix2d::Identity()), "[[-1, 0], [0, -1]]");
}

TEST(ThrowUnless, ThrowsAnInputErrorNamingTheField) {
  EXPECT_NO_THROW(TVCBF_THROW_UNLESS(1 > 0, "x", "never"));
  try {
    const double r = -1;
    TVCBF_THROW_UNLESS(r > 0, "sphere.radius", "must be > 0, got " + FormatNumber(r));
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "sphere.radius must be > 0, got -1");
    const std::invalid_argument& base = e;  // every input error is an invalid_argument
    EXPECT_STREQ(base.what(), e.what());
  }
  int evaluated = 0;
  EXPECT_NO_THROW(TVCBF_THROW_UNLESS(++evaluated == 1, "f", "w"));
  EXPECT_EQ(evaluated, 1);  // the condition is evaluated once
}

TEST(Quantile, MatchesNumpyType7) {
  // numpy.quantile([3, 1, 4, 1, 5], q) for q = 0, 0.25, 0.5, 0.9, 1.
  const std::vector<double> v = {3, 1, 4, 1, 5};
  EXPECT_DOUBLE_EQ(Quantile(v, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(Quantile(v, 0.25), 1.0);
  EXPECT_DOUBLE_EQ(Quantile(v, 0.5), 3.0);
  EXPECT_DOUBLE_EQ(Quantile(v, 0.9), 4.6);
  EXPECT_DOUBLE_EQ(Quantile(v, 1.0), 5.0);
  EXPECT_TRUE(std::isnan(Quantile({}, 0.5)));
  EXPECT_DOUBLE_EQ(QuantileOfSorted({1, 1, 3, 4, 5}, 0.9), 4.6);
}

TEST(WilsonInterval, ClosedFormAndEdges) {
  // k = 5 of n = 10, z = 1.96: centre (0.5 + z^2/20) / (1 + z^2/10) = 0.5, half-width from the formula.
  const double z = 1.96, n = 10, p = 0.5;
  const double half = z / (1 + z * z / n) * std::sqrt(p * (1 - p) / n + z * z / (4 * n * n));
  const Interval iv = WilsonInterval(5, 10);
  EXPECT_NEAR(iv.lo, 0.5 - half, 1e-15);
  EXPECT_NEAR(iv.hi, 0.5 + half, 1e-15);
  EXPECT_EQ(WilsonInterval(0, 7).lo, 0.0);
  EXPECT_EQ(WilsonInterval(7, 7).hi, 1.0);
  EXPECT_TRUE(std::isnan(WilsonInterval(0, 0).lo));
  EXPECT_TRUE(std::isnan(WilsonInterval(3, 2).hi));
}

}  // namespace
}  // namespace tvcbf
