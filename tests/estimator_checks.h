#pragma once
// Shared pieces of the estimator tests (cv_kalman_test.cc, pose_ekf_test.cc):
// exact chi-square quantiles, Gaussian noise, the constant-velocity discrete
// process noise, the Monte Carlo NEES / NIS bookkeeping against chi-square
// bounds, and the checks both filters share (PredictAt against Predict on a
// copy, rejected predictions, gating of an outlier, settings validation).
// Each check that can fail fatally is a void function: call it through
// ASSERT_NO_FATAL_FAILURE where the test must stop as a plain ASSERT would.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <initializer_list>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <gtest/gtest.h>

#include "expect_invalid.h"
#include "tvcbf/estimation/cv_kalman.h"  // MeasurementStatus, Matrix6d

namespace tvcbf::testing {

// ------------------------------------------------------------ chi-square
// Regularised lower incomplete gamma P(a, x) (series for x < a + 1, Lentz
// continued fraction for Q = 1 - P otherwise), accurate to ~1e-14 here.
inline double RegularizedGammaP(double a, double x) {
  if (x <= 0) return 0;
  const double log_prefactor = a * std::log(x) - x - std::lgamma(a);
  if (x < a + 1) {
    double term = 1.0 / a, sum = term;
    for (int n = 1; n < 10000; ++n) {
      term *= x / (a + n);
      sum += term;
      if (std::abs(term) < 1e-16 * std::abs(sum)) break;
    }
    return sum * std::exp(log_prefactor);
  }
  const double tiny = 1e-300;
  double b = x + 1 - a, c = 1 / tiny, d = 1 / b, h = d;
  for (int i = 1; i < 10000; ++i) {
    const double an = -i * (i - a);
    b += 2;
    d = an * d + b;
    if (std::abs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1) < 1e-16) break;
  }
  return 1 - std::exp(log_prefactor) * h;
}

inline double ChiSquareCdf(double x, double dof) { return RegularizedGammaP(0.5 * dof, 0.5 * x); }

// Quantile by bisection on the CDF (the exact bound used by the tests).
inline double ChiSquareQuantile(double p, double dof) {
  double lo = 0, hi = dof + 20 * std::sqrt(2 * dof) + 20;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (ChiSquareCdf(mid, dof) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// ChiSquareQuantile against tabulated quantiles at the degrees of freedom of
// the filters' NIS and NEES (3, 6, 12).
inline void ExpectChiSquareQuantilesMatchTables() {
  struct Tabulated {
    double p, dof, quantile, tol;
  };
  for (const Tabulated& q : {Tabulated{0.975, 3, 9.348404, 1e-5}, Tabulated{0.025, 3, 0.2157953, 1e-6},
                             Tabulated{0.999, 3, 16.266236, 1e-5}, Tabulated{0.975, 6, 14.449375, 1e-5},
                             Tabulated{0.025, 6, 1.237344, 1e-5}, Tabulated{0.999, 6, 22.457744, 1e-5},
                             Tabulated{0.975, 12, 23.336664, 1e-5}, Tabulated{0.025, 12, 4.403789, 1e-5}}) {
    EXPECT_NEAR(ChiSquareQuantile(q.p, q.dof), q.quantile, q.tol) << "p " << q.p << ", dof " << q.dof;
  }
}

// ------------------------------------------------------------ noise and models
using Rng = std::mt19937_64;

inline Eigen::Vector3d Gaussian3(Rng& rng, const Eigen::Matrix3d& L) {
  std::normal_distribution<double> n01;
  return L * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
}

// Discrete process noise of one 3-axis constant-velocity (position, rate)
// pair, written out independently of the library.
inline Matrix6d DiscreteQ(double dt, const Eigen::Matrix3d& q) {
  Matrix6d Q;
  Q << dt * dt * dt / 3 * q, dt * dt / 2 * q, dt * dt / 2 * q, dt * q;
  return Q;
}

// ------------------------------------------------------------ Monte Carlo consistency
// Per-step averages over `runs` Monte Carlo runs of steps 0..`steps`: the
// NEES of every step and the NIS of every step that had a measurement. For a
// consistent filter runs * ANEES_k ~ chi2(nees_dof runs) and runs * ANIS_k ~
// chi2(nis_dof runs); Check holds them to the exact 2.5% / 97.5% quantiles.
class NeesNisStats {
 public:
  NeesNisStats(int runs, int steps)
      : runs_(runs), anees_(steps + 1, 0.0), anis_(steps + 1, 0.0), nis_count_(steps + 1, 0) {}

  void AddNees(int k, double nees) { anees_[k] += nees / runs_; }

  // Step k of a run: every 7th measurement is missing (the filter coasts to
  // t); otherwise update() applies the measurement, which must be accepted,
  // and its NIS is recorded.
  template <class Filter, class Update>
  void UpdateOrCoast(Filter& f, int k, double t, Update&& update) {
    if (k % 7 == 0) {
      ASSERT_TRUE(f.Predict(t));
    } else {
      ASSERT_EQ(update(), MeasurementStatus::kAccepted);
      anis_[k] += f.last_nis();
      ++nis_count_[k];
    }
  }

  // Prints the bounds and the observed ranges; expects at least 90% of the
  // steps inside the bounds (each is inside with probability 0.95) and the
  // time averages (over correlated steps, so only loosely) inside too.
  void Check(const char* name, double nees_dof, double nis_dof) const {
    const int num_steps = static_cast<int>(anees_.size());
    const double nees_lo = ChiSquareQuantile(0.025, nees_dof * runs_) / runs_;
    const double nees_hi = ChiSquareQuantile(0.975, nees_dof * runs_) / runs_;
    const double nis_lo = ChiSquareQuantile(0.025, nis_dof * runs_) / runs_;
    const double nis_hi = ChiSquareQuantile(0.975, nis_dof * runs_) / runs_;
    int nees_in = 0, nis_in = 0, nis_steps = 0;
    double nees_mean = 0, nis_mean = 0, nees_min = 1e300, nees_max = 0, nis_min = 1e300, nis_max = 0;
    for (int k = 0; k < num_steps; ++k) {
      nees_in += anees_[k] >= nees_lo && anees_[k] <= nees_hi;
      nees_mean += anees_[k] / num_steps;
      nees_min = std::min(nees_min, anees_[k]);
      nees_max = std::max(nees_max, anees_[k]);
      if (nis_count_[k] > 0) {
        ASSERT_EQ(nis_count_[k], runs_);
        const double v = anis_[k] / runs_;
        ++nis_steps;
        nis_in += v >= nis_lo && v <= nis_hi;
        nis_mean += v;
        nis_min = std::min(nis_min, v);
        nis_max = std::max(nis_max, v);
      }
    }
    nis_mean /= nis_steps;
    const double nees_frac = static_cast<double>(nees_in) / num_steps;
    const double nis_frac = static_cast<double>(nis_in) / nis_steps;
    std::printf(
        "[%s] %d runs: ANEES bounds [%.3f, %.3f], mean %.3f, range [%.3f, %.3f], %.0f%% of %d steps inside; "
        "ANIS bounds [%.3f, %.3f], mean %.3f, range [%.3f, %.3f], %.0f%% of %d steps inside\n",
        name, runs_, nees_lo, nees_hi, nees_mean, nees_min, nees_max, 100 * nees_frac, num_steps, nis_lo, nis_hi,
        nis_mean, nis_min, nis_max, 100 * nis_frac, nis_steps);
    EXPECT_GE(nees_frac, 0.90);
    EXPECT_GE(nis_frac, 0.90);
    EXPECT_GT(nees_mean, nees_lo);
    EXPECT_LT(nees_mean, nees_hi);
    EXPECT_GT(nis_mean, nis_lo);
    EXPECT_LT(nis_mean, nis_hi);
  }

 private:
  int runs_;
  std::vector<double> anees_, anis_;
  std::vector<int> nis_count_;
};

// ------------------------------------------------------------ shared behaviour checks
// PredictAt(t) for several t >= time() leaves the filter alone (same_state)
// and gives exactly what Predict(t) gives on a copy (the time here, the rest
// in same_prediction(prediction, copy, ahead)); earlier, non-finite and
// uninitialised requests give nothing.
template <class Filter, class SameState, class SamePrediction>
void ExpectPredictAtEqualsPredictOnACopy(const Filter& f, SameState same_state, SamePrediction same_prediction) {
  const Filter before = f;
  for (double ahead : {0.0, 0.001, 0.01, 0.5, 3.0}) {
    const auto p = f.PredictAt(f.time() + ahead);
    ASSERT_TRUE(p);
    EXPECT_TRUE(same_state(f, before));  // PredictAt leaves the filter alone
    Filter copy = f;
    ASSERT_TRUE(copy.Predict(f.time() + ahead));
    EXPECT_EQ(p->time, copy.time());
    same_prediction(*p, copy, ahead);
  }
  EXPECT_FALSE(f.PredictAt(f.time() - 1e-9));
  EXPECT_FALSE(f.PredictAt(std::nan("")));
  EXPECT_FALSE(f.PredictAt(std::numeric_limits<double>::infinity()));
  EXPECT_FALSE(Filter().PredictAt(1.0));
}

// Predict to an earlier time, to a non-finite time and to one so far ahead
// that the covariance overflows all fail and leave the filter as `before`
// (and its last NIS); predicting to the current time is fine.
template <class Filter, class SameState>
void ExpectRejectedPredictionsLeaveState(Filter& f, double earlier, const Filter& before, SameState same_state) {
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(f.Predict(earlier));
  EXPECT_FALSE(f.Predict(nan));
  EXPECT_FALSE(f.Predict(inf));
  EXPECT_FALSE(f.Predict(1e308));  // overflows to a non-finite covariance
  EXPECT_TRUE(same_state(f, before));
  EXPECT_EQ(f.last_nis(), before.last_nis());
  // A measurement at exactly the current time is fine.
  EXPECT_TRUE(f.Predict(f.time()));
}

// Gating: update_normal(t) applies a measurement consistent with the filter;
// at the 301 times dt k, k = 0..300, all are accepted. Then each of `trials`
// trials, dt later, applies update_outlier(trial, t, prediction), a
// measurement 10 sigma off the prediction at t (NIS = 100, to nis_tol): it is
// rejected and leaves the filter alone, and a normal measurement at t is
// accepted after it.
template <class Filter, class SameState, class Normal, class Outlier>
void ExpectGateRejectsOutliers(Filter& gated, double dt, int trials, SameState same_state, Normal update_normal,
                               Outlier update_outlier, double nis_tol) {
  int accepted = 0;
  double t = 0;
  for (int k = 0; k <= 300; ++k) {
    t = dt * k;
    accepted += update_normal(t) == MeasurementStatus::kAccepted;
  }
  EXPECT_EQ(accepted, 301);
  for (int trial = 0; trial < trials; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    t += dt;
    const auto pred = gated.PredictAt(t);
    ASSERT_TRUE(pred);
    const Filter before = gated;
    EXPECT_EQ(update_outlier(trial, t, *pred), MeasurementStatus::kRejectedOutlier);
    EXPECT_TRUE(same_state(gated, before));
    EXPECT_NEAR(gated.last_nis(), 100.0, nis_tol);
    EXPECT_EQ(update_normal(t), MeasurementStatus::kAccepted);
  }
}

// Constructing a Filter from s throws std::invalid_argument whose message
// contains every fragment.
template <class Filter, class Settings>
void ExpectInvalidSettings(const Settings& s, const std::vector<std::string>& fragments) {
  ExpectInvalidArgument([&] { Filter f(s); }, fragments);
}

// Default settings changed by mutate(s) are rejected, with the fragments in
// the message.
template <class Filter, class Settings, class Mutate>
void ExpectInvalidWhen(Mutate mutate, const std::vector<std::string>& fragments) {
  Settings s;
  mutate(s);
  ExpectInvalidSettings<Filter>(s, fragments);
}

// The contract of a covariance-valued setting (both filters validate each
// one the same way, internal::ValidateCovariance): a non-finite entry is
// named with its index and value; an asymmetric matrix is rejected with the
// asymmetry; a matrix that is not positive definite (`definite`) or not
// positive semidefinite is rejected with its smallest eigenvalue and the
// matrix; one asymmetric only by rounding is accepted and stored symmetrised.
// `field` is the full name, e.g. "cv_kalman.measurement_covariance".
enum class Definiteness { kDefinite, kSemidefinite };

template <class Filter, class Settings>
void ExpectCovarianceSettingValidated(Eigen::Matrix3d Settings::*member, const std::string& field,
                                      Definiteness definiteness) {
  SCOPED_TRACE(field);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  const auto set = [member](const Eigen::Matrix3d& M) { return [member, M](Settings& s) { s.*member = M; }; };
  const auto set_entry = [member](int i, int j, double v) { return [=](Settings& s) { (s.*member)(i, j) = v; }; };
  ExpectInvalidWhen<Filter, Settings>(set_entry(1, 1, nan), {field + "(1,1)", "finite", "got nan"});
  ExpectInvalidWhen<Filter, Settings>(set_entry(0, 2, inf), {field + "(0,2)", "got inf"});
  ExpectInvalidWhen<Filter, Settings>(set_entry(2, 0, nan), {field + "(2,0)", "got nan"});
  ExpectInvalidWhen<Filter, Settings>(set_entry(0, 1, 0.001), {field, "symmetric", "0.001"});
  const std::string kind = definiteness == Definiteness::kDefinite ? "positive definite" : "positive semidefinite";
  ExpectInvalidWhen<Filter, Settings>(set(Eigen::Vector3d(1, -2, 1).asDiagonal()),
                                      {field, kind, "smallest eigenvalue -2"});
  ExpectInvalidWhen<Filter, Settings>(set(-0.5 * Eigen::Matrix3d::Identity()), {field, kind, "-0.5"});
  Eigen::Matrix3d indefinite;
  indefinite << 1, 2, 0, 2, 1, 0, 0, 0, 1;  // symmetric, eigenvalue -1
  ExpectInvalidWhen<Filter, Settings>(set(indefinite), {field, kind, "smallest eigenvalue -0.9", "[[1, 2, 0]"});
  if (definiteness == Definiteness::kDefinite) {
    // Singular (smallest eigenvalue exactly 0), at two scales.
    ExpectInvalidWhen<Filter, Settings>(set(Eigen::Vector3d(1, 1, 0).asDiagonal()),
                                        {field, "positive definite", "smallest eigenvalue 0"});
    ExpectInvalidWhen<Filter, Settings>(set(Eigen::Vector3d(1e-4, 1e-4, 0).asDiagonal()),
                                        {field, "positive definite", "smallest eigenvalue 0"});
  }
  // Asymmetry at rounding level is accepted; the stored settings are the
  // validated (symmetrised) ones.
  Settings nearly;
  (nearly.*member)(0, 1) = 1e-14;
  EXPECT_EQ((Filter(nearly).settings().*member)(0, 1), (Filter(nearly).settings().*member)(1, 0));
}

// The contract of a standard-deviation setting (the same in both filters):
// zero, negative and non-finite values are rejected, the value printed.
template <class Filter, class Settings>
void ExpectStdSettingValidated(double Settings::*member, const std::string& field) {
  SCOPED_TRACE(field);
  for (double bad : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    ExpectInvalidWhen<Filter, Settings>([=](Settings& s) { s.*member = bad; }, {field, "got"});
  }
  ExpectInvalidWhen<Filter, Settings>([=](Settings& s) { s.*member = -0.25; }, {field, "got -0.25"});
}

// The contract of gate_chi2 (the same in both filters): zero, negative and
// NaN are rejected (+inf disables gating), the value printed.
template <class Filter, class Settings>
void ExpectGateSettingValidated(double Settings::*member, const std::string& prefix) {
  const std::string field = prefix + ".gate_chi2";
  for (double bad : {0.0, -3.0, std::numeric_limits<double>::quiet_NaN()}) {
    ExpectInvalidWhen<Filter, Settings>([=](Settings& s) { s.*member = bad; }, {field, "got"});
  }
  ExpectInvalidWhen<Filter, Settings>([=](Settings& s) { s.*member = -3.0; }, {field, "got -3"});
  ExpectInvalidWhen<Filter, Settings>([=](Settings& s) { s.*member = -1.0; },
                                      {field + " must be > 0 (or +inf to disable gating), got -1"});
}

}  // namespace tvcbf::testing
