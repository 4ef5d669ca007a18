// Checks of the constant-velocity Kalman filter: closed forms, convergence on
// synthetic trajectories, Monte Carlo consistency (NEES / NIS against
// chi-square bounds), coasting, PredictAt, runtime misuse, gating and
// settings validation.
#include "tvcbf/estimation/cv_kalman.h"

#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <gtest/gtest.h>

#include "estimator_checks.h"

namespace tvcbf {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

using testing::ChiSquareCdf;
using testing::ChiSquareQuantile;
using testing::DiscreteQ;
using testing::Gaussian3;
using testing::Rng;

// ------------------------------------------------------------ chi-square
// ChiSquareQuantile (tests/estimator_checks.h): bisection on the regularised
// incomplete gamma.
// Wilson-Hilferty: (X / k)^(1/3) ~ N(1 - 2/(9k), 2/(9k)). z: standard normal quantile.
double ChiSquareQuantileWilsonHilferty(double z, double dof) {
  const double s = 2.0 / (9.0 * dof);
  return dof * std::pow(1 - s + z * std::sqrt(s), 3);
}

constexpr double kZ975 = 1.959963984540054;  // standard normal 97.5% quantile

TEST(ChiSquare, QuantilesAgreeWithKnownValuesAndWilsonHilferty) {
  testing::ExpectChiSquareQuantilesMatchTables();
  // Wilson-Hilferty is within 0.1% at the Monte Carlo degrees of freedom.
  for (double dof : {300.0, 600.0}) {
    EXPECT_NEAR(ChiSquareQuantileWilsonHilferty(kZ975, dof) / ChiSquareQuantile(0.975, dof), 1, 1e-3);
    EXPECT_NEAR(ChiSquareQuantileWilsonHilferty(-kZ975, dof) / ChiSquareQuantile(0.025, dof), 1, 1e-3);
  }
}

// ------------------------------------------------------------ helpers
double Nees(const CvKalmanEstimate& est, const Vector6d& truth) {
  const Vector6d e = est.mean - truth;
  return e.dot(est.covariance.llt().solve(e));
}

bool SameState(const CvKalmanFilter& a, const CvKalmanFilter& b) {
  return a.initialized() == b.initialized() && a.time() == b.time() && (a.mean().array() == b.mean().array()).all() &&
         (a.covariance().array() == b.covariance().array()).all();
}

Matrix6d Transition(double dt) {
  Matrix6d F = Matrix6d::Identity();
  F.topRightCorner<3, 3>() = dt * Matrix3d::Identity();
  return F;
}

CvKalmanSettings Settings(double sigma, double q) {
  CvKalmanSettings s;
  s.measurement_covariance = sigma * sigma * Matrix3d::Identity();
  s.process_noise_density = q * Matrix3d::Identity();
  return s;
}

// ------------------------------------------------------------ closed forms
TEST(CvKalman, UpdateBeforeInitInitialises) {
  CvKalmanSettings s = Settings(0.05, 1.0);
  s.initial_velocity_std = 2.0;
  CvKalmanFilter f(s);
  EXPECT_FALSE(f.initialized());
  const Vector3d z(1, -2, 0.5);
  EXPECT_EQ(f.Update(3.0, z), MeasurementStatus::kAccepted);
  ASSERT_TRUE(f.initialized());
  EXPECT_EQ(f.time(), 3.0);
  EXPECT_EQ(f.position(), z);
  EXPECT_EQ(f.velocity(), Vector3d::Zero());
  EXPECT_EQ(f.position_covariance(), s.measurement_covariance);
  EXPECT_EQ(Matrix3d(f.covariance().bottomRightCorner<3, 3>()), 4.0 * Matrix3d::Identity());
  EXPECT_EQ(Matrix3d(f.covariance().topRightCorner<3, 3>()), Matrix3d::Zero());
  EXPECT_TRUE(std::isnan(f.last_nis()));
}

TEST(CvKalman, InitializeWithVelocity) {
  CvKalmanFilter f(Settings(0.5, 1.0));
  const Vector3d v0(0.3, 0.2, -0.1);
  EXPECT_EQ(f.Initialize(1.0, Vector3d(1, 2, 3), v0), MeasurementStatus::kAccepted);
  EXPECT_EQ(f.velocity(), v0);
  const double sv = f.settings().initial_velocity_std;  // the default (estimation/defaults.h)
  EXPECT_EQ(f.estimate().velocity_covariance(), sv * sv * Matrix3d::Identity());
  // Re-initialising at an earlier time starts a new track.
  EXPECT_EQ(f.Initialize(0.0, Vector3d(0, 0, 0)), MeasurementStatus::kAccepted);
  EXPECT_EQ(f.time(), 0.0);
  EXPECT_EQ(f.velocity(), Vector3d::Zero());
  f.Reset();
  EXPECT_FALSE(f.initialized());
  EXPECT_FALSE(f.Predict(1.0));
}

TEST(CvKalman, SameTimeUpdateAveragesMeasurements) {
  CvKalmanSettings s;
  s.measurement_covariance << 0.04, 0.01, 0, 0.01, 0.09, 0.02, 0, 0.02, 0.01;
  CvKalmanFilter f(s);
  const Vector3d z1(1, 2, 3), z2(1.2, 1.9, 3.1), v0(0.5, 0, 0);
  f.Initialize(0.0, z1, v0);
  ASSERT_EQ(f.Update(0.0, z2), MeasurementStatus::kAccepted);
  EXPECT_LT((f.position() - 0.5 * (z1 + z2)).norm(), 1e-14);
  EXPECT_LT((f.position_covariance() - 0.5 * s.measurement_covariance).norm(), 1e-16);
  EXPECT_EQ(f.velocity(), v0);  // no position-velocity correlation yet
  EXPECT_NEAR(f.last_nis(), (z2 - z1).dot((2 * s.measurement_covariance).inverse() * (z2 - z1)), 1e-12);
}

TEST(CvKalman, UpdateMatchesInformationForm) {
  CvKalmanSettings s = Settings(0.1, 0.7);
  CvKalmanFilter f(s);
  f.Initialize(0.0, Vector3d(0, 0, 0));
  Rng rng(5);
  for (int k = 1; k <= 10; ++k) f.Update(0.1 * k, Gaussian3(rng, 0.1 * Matrix3d::Identity()) + Vector3d(0.05 * k, 0, 0));
  const auto prior = f.PredictAt(1.13);
  ASSERT_TRUE(prior);
  const Vector3d z(0.6, 0.1, -0.05);
  ASSERT_EQ(f.Update(1.13, z), MeasurementStatus::kAccepted);
  Eigen::Matrix<double, 3, 6> H = Eigen::Matrix<double, 3, 6>::Zero();
  H.leftCols<3>().setIdentity();
  const Matrix3d Rinv = s.measurement_covariance.inverse();
  const Matrix6d info = prior->covariance.inverse() + H.transpose() * Rinv * H;
  const Matrix6d P = info.inverse();
  const Vector6d x = P * (prior->covariance.inverse() * prior->mean + H.transpose() * Rinv * z);
  EXPECT_LT((f.covariance() - P).norm(), 1e-9 * P.norm());
  EXPECT_LT((f.mean() - x).norm(), 1e-9);
  EXPECT_TRUE((f.covariance().array() == f.covariance().transpose().array()).all());  // exactly symmetric
}

TEST(CvKalman, PredictionMatchesModelAndComposes) {
  CvKalmanSettings s;
  s.process_noise_density << 0.3, 0.05, 0, 0.05, 0.2, 0.01, 0, 0.01, 0.1;
  CvKalmanFilter f(s);
  f.Initialize(0.0, Vector3d(1, 2, 3), Vector3d(0.4, -0.2, 0.1));
  Rng rng(9);
  for (int k = 1; k <= 5; ++k) f.Update(0.05 * k, Vector3d(1, 2, 3) + 0.05 * k * Vector3d(0.4, -0.2, 0.1) + Gaussian3(rng, 0.05 * Matrix3d::Identity()));
  const double dt = 0.37;
  const auto p = f.PredictAt(f.time() + dt);
  ASSERT_TRUE(p);
  const Matrix6d F = Transition(dt);
  EXPECT_LT((p->mean - F * f.mean()).norm(), 1e-14);
  const Matrix6d P = F * f.covariance() * F.transpose() + DiscreteQ(dt, s.process_noise_density);
  EXPECT_LT((p->covariance - P).norm(), 1e-13 * P.norm());
  // The discretisation is exact, so two steps equal one.
  CvKalmanFilter g = f;
  ASSERT_TRUE(g.Predict(f.time() + 0.1));
  ASSERT_TRUE(g.Predict(f.time() + dt));
  EXPECT_LT((g.mean() - p->mean).norm(), 1e-14);
  EXPECT_LT((g.covariance() - p->covariance).norm(), 1e-13 * P.norm());
}

// ------------------------------------------------------------ convergence
struct TrajectoryCase {
  const char* name;
  double sigma;   // measurement noise std (m)
  double accel;   // scale of the (deterministic) acceleration (m/s^2); 0 = constant velocity
  double q;       // filter process noise density (m^2/s^3)
  double max_sd;  // bound on the final per-axis velocity standard deviation (m/s)
  double max_err; // bound on the final per-axis velocity error (m/s)
};

class CvKalmanTrajectory : public ::testing::TestWithParam<TrajectoryCase> {};

INSTANTIATE_TEST_SUITE_P(
    Cases, CvKalmanTrajectory,
    ::testing::Values(TrajectoryCase{"cv_noise_0_05", 0.05, 0.0, 1e-3, 0.04, 0.08},
                      TrajectoryCase{"cv_noise_0_5", 0.5, 0.0, 1e-3, 0.08, 0.15},
                      TrajectoryCase{"accel_noise_0_05", 0.05, 0.2, 0.05, 0.15, 0.15},
                      TrajectoryCase{"accel_noise_0_5", 0.5, 0.2, 0.05, 0.3, 0.5}),
    [](const auto& info) { return std::string(info.param.name); });

// Truth: p(t) = p0 + v0 t + a (1 - cos(w t)) / w^2 elementwise, a slowly
// varying acceleration a cos(w t) (a = 0: constant velocity). 50 Hz noisy
// position measurements for 10 s.
TEST_P(CvKalmanTrajectory, VelocityConvergesToTruth) {
  const TrajectoryCase c = GetParam();
  const Vector3d p0(2.0, -1.0, 0.8), v0(-0.6, 0.4, 0.1), a = c.accel * Vector3d(1.0, -0.5, 0.3);
  const double w = 0.3;  // rad/s
  auto truth_p = [&](double t) -> Vector3d { return p0 + v0 * t + a * (1 - std::cos(w * t)) / (w * w); };
  auto truth_v = [&](double t) -> Vector3d { return v0 + a * std::sin(w * t) / w; };
  CvKalmanFilter f(Settings(c.sigma, c.q));
  Rng rng(42);
  const Matrix3d L = c.sigma * Matrix3d::Identity();
  const double dt = 0.02;
  double worst_sigmas = 0;
  for (int k = 0; k <= 500; ++k) {
    const double t = k * dt;
    ASSERT_EQ(f.Update(t, truth_p(t) + Gaussian3(rng, L)), MeasurementStatus::kAccepted);
    if (t >= 5.0) {  // after convergence: the error stays within a few sigma
      const Vector3d err = f.velocity() - truth_v(t);
      const Vector3d sd = f.estimate().velocity_covariance().diagonal().cwiseSqrt();
      worst_sigmas = std::max(worst_sigmas, err.cwiseQuotient(sd).cwiseAbs().maxCoeff());
    }
  }
  const Vector3d err = f.velocity() - truth_v(10.0);
  const Vector3d sd = f.estimate().velocity_covariance().diagonal().cwiseSqrt();
  std::printf("[%s] final |v err| = %.4f m/s, velocity sd = %.4f m/s, worst |err|/sd over t >= 5 s = %.2f\n", c.name,
              err.norm(), sd.maxCoeff(), worst_sigmas);
  EXPECT_LT(worst_sigmas, 4.0);
  EXPECT_LT(sd.maxCoeff(), c.max_sd);
  EXPECT_LT(err.cwiseAbs().maxCoeff(), c.max_err);
}

// ------------------------------------------------------------ Monte Carlo consistency
struct ConsistencyCase {
  const char* name;
  double sigma;  // measurement noise scale (m)
  bool correlated;  // correlated R and anisotropic q
};

class CvKalmanConsistency : public ::testing::TestWithParam<ConsistencyCase> {};

INSTANTIATE_TEST_SUITE_P(Cases, CvKalmanConsistency,
                         ::testing::Values(ConsistencyCase{"noise_0_05", 0.05, false},
                                           ConsistencyCase{"noise_0_5", 0.5, false},
                                           ConsistencyCase{"noise_0_05_correlated", 0.05, true}),
                         [](const auto& info) { return std::string(info.param.name); });

// Truth simulated from the filter's own model (exact discrete CWNA with the
// same q, prior velocity drawn from the prior), so the filter is consistent:
// at each step k, N * mean_runs(NEES_k) ~ chi2(6 N) and N * mean_runs(NIS_k)
// ~ chi2(3 N). Bounds: exact chi-square 2.5% / 97.5% quantiles (bisection on
// the regularised incomplete gamma; Wilson-Hilferty agrees to 0.1%).
// Measurements every 0.05 s, every 7th one missing (the filter coasts).
TEST_P(CvKalmanConsistency, NeesAndNisWithinChiSquareBounds) {
  const ConsistencyCase c = GetParam();
  constexpr int kRuns = 100, kSteps = 100;
  const double dt = 0.05;
  CvKalmanSettings s;
  if (c.correlated) {
    s.measurement_covariance << 1.0, 0.3, 0.1, 0.3, 0.8, -0.2, 0.1, -0.2, 0.5;
    s.measurement_covariance *= c.sigma * c.sigma;
    s.process_noise_density = Vector3d(0.2, 1.0, 0.05).asDiagonal();
  } else {
    s.measurement_covariance = c.sigma * c.sigma * Matrix3d::Identity();
    s.process_noise_density = 0.5 * Matrix3d::Identity();
  }
  s.initial_velocity_std = 0.8;
  const Matrix3d L_R = s.measurement_covariance.llt().matrixL();
  const Matrix6d L_Q = DiscreteQ(dt, s.process_noise_density).llt().matrixL();
  const Matrix6d F = Transition(dt);
  const Vector3d v_prior(0.5, -0.3, 0.1);

  testing::NeesNisStats stats(kRuns, kSteps);
  Rng rng(20240611 + static_cast<unsigned>(100 * c.sigma) + (c.correlated ? 7 : 0));
  std::normal_distribution<double> n01;
  for (int run = 0; run < kRuns; ++run) {
    CvKalmanFilter f(s);
    Vector6d x;
    x << Vector3d(1.0, 2.0, 0.5), v_prior + Gaussian3(rng, s.initial_velocity_std * Matrix3d::Identity());
    ASSERT_EQ(f.Initialize(0.0, x.head<3>() + Gaussian3(rng, L_R), v_prior), MeasurementStatus::kAccepted);
    stats.AddNees(0, Nees(f.estimate(), x));
    for (int k = 1; k <= kSteps; ++k) {
      Vector6d w;
      for (int i = 0; i < 6; ++i) w(i) = n01(rng);
      x = F * x + L_Q * w;
      const double t = k * dt;
      ASSERT_NO_FATAL_FAILURE(
          stats.UpdateOrCoast(f, k, t, [&] { return f.Update(t, x.head<3>() + Gaussian3(rng, L_R)); }));
      stats.AddNees(k, Nees(f.estimate(), x));
    }
  }
  stats.Check(c.name, 6, 3);
}

// ------------------------------------------------------------ coasting and PredictAt
TEST(CvKalman, CoastingGrowsCovarianceAndExtrapolates) {
  CvKalmanFilter f(Settings(0.05, 0.5));
  Rng rng(3);
  const Vector3d p0(0, 1, 2), v(0.7, -0.2, 0.05);
  for (int k = 0; k <= 50; ++k) f.Update(0.02 * k, p0 + 0.02 * k * v + Gaussian3(rng, 0.05 * Matrix3d::Identity()));
  const double t0 = f.time();
  const Vector3d p_last = f.position(), v_last = f.velocity();
  double trace = f.covariance().trace();
  Vector3d pos_var = f.position_covariance().diagonal();
  for (int k = 1; k <= 40; ++k) {
    const double t = t0 + 0.05 * k;
    ASSERT_TRUE(f.Predict(t));
    EXPECT_GT(f.covariance().trace(), trace) << "step " << k;
    EXPECT_TRUE((f.position_covariance().diagonal().array() > pos_var.array()).all()) << "step " << k;
    trace = f.covariance().trace();
    pos_var = f.position_covariance().diagonal();
    EXPECT_LT((f.position() - (p_last + (t - t0) * v_last)).norm(), 1e-12);
    EXPECT_EQ(f.velocity(), v_last);
    EXPECT_TRUE(f.covariance().llt().info() == Eigen::Success);
  }
  // The first measurement after the gap is still accepted.
  EXPECT_EQ(f.Update(t0 + 2.1, p0 + (t0 + 2.1) * v), MeasurementStatus::kAccepted);
}

TEST(CvKalman, PredictAtEqualsPredictOnACopy) {
  CvKalmanFilter f(Settings(0.05, 1.0));
  Rng rng(4);
  for (int k = 0; k <= 20; ++k) f.Update(0.05 * k, Vector3d(0.1 * k, 0, 0) + Gaussian3(rng, 0.05 * Matrix3d::Identity()));
  testing::ExpectPredictAtEqualsPredictOnACopy(f, SameState, [](const CvKalmanEstimate& p, const CvKalmanFilter& copy, double) {
    EXPECT_TRUE((p.mean.array() == copy.mean().array()).all());
    EXPECT_TRUE((p.covariance.array() == copy.covariance().array()).all());
  });
}

// ------------------------------------------------------------ runtime misuse
TEST(CvKalman, OutOfOrderAndInvalidMeasurementsLeaveStateUnchanged) {
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  CvKalmanFilter f(Settings(0.05, 1.0));
  // Uninitialised: invalid input does not initialise.
  EXPECT_EQ(f.Update(nan, Vector3d(0, 0, 0)), MeasurementStatus::kRejectedInvalid);
  EXPECT_EQ(f.Update(0.0, Vector3d(0, nan, 0)), MeasurementStatus::kRejectedInvalid);
  EXPECT_EQ(f.Initialize(0.0, Vector3d(0, 0, 0), Vector3d(inf, 0, 0)), MeasurementStatus::kRejectedInvalid);
  EXPECT_FALSE(f.initialized());
  EXPECT_FALSE(f.Predict(1.0));

  for (int k = 0; k <= 10; ++k) f.Update(0.1 * k, Vector3d(0.05 * k, 0.01 * k, 0));
  const CvKalmanFilter before = f;
  EXPECT_EQ(f.Update(0.95, Vector3d(0.05, 0, 0)), MeasurementStatus::kRejectedOutOfOrder);
  EXPECT_EQ(f.Update(-5.0, Vector3d(0.05, 0, 0)), MeasurementStatus::kRejectedOutOfOrder);
  EXPECT_EQ(f.Update(1.1, Vector3d(nan, 0, 0)), MeasurementStatus::kRejectedInvalid);
  EXPECT_EQ(f.Update(1.1, Vector3d(0, 0, inf)), MeasurementStatus::kRejectedInvalid);
  EXPECT_EQ(f.Update(nan, Vector3d(0, 0, 0)), MeasurementStatus::kRejectedInvalid);
  EXPECT_EQ(f.Update(inf, Vector3d(0, 0, 0)), MeasurementStatus::kRejectedInvalid);
  EXPECT_EQ(f.Initialize(2.0, Vector3d(nan, 0, 0)), MeasurementStatus::kRejectedInvalid);
  testing::ExpectRejectedPredictionsLeaveState(f, 0.99, before, SameState);
  EXPECT_EQ(f.Update(f.time(), f.position()), MeasurementStatus::kAccepted);
}

// ------------------------------------------------------------ gating
TEST(CvKalman, GateRejectsTenSigmaOutlierAndAcceptsNormalMeasurements) {
  CvKalmanSettings s = Settings(0.05, 0.5);
  s.gate_chi2 = 25.0;
  const double false_reject = 1 - ChiSquareCdf(25.0, 3);  // per consistent measurement
  EXPECT_LT(false_reject, 2e-5);
  CvKalmanFilter gated(s);
  EXPECT_TRUE(std::isinf(CvKalmanSettings{}.gate_chi2));  // default: gating disabled
  Rng rng(11);
  const Vector3d p0(1, 1, 1), v(0.3, 0.1, -0.2);
  const Matrix3d L = 0.05 * Matrix3d::Identity();
  // 10-sigma outliers in several directions: y = 10 L_S u with |u| = 1, so NIS = 100.
  std::uniform_real_distribution<double> u01(-1, 1);
  testing::ExpectGateRejectsOutliers(
      gated, 0.02, 10, SameState, [&](double t) { return gated.Update(t, p0 + t * v + Gaussian3(rng, L)); },
      [&](int, double t, const CvKalmanEstimate& pred) {
        const Matrix3d S = pred.position_covariance() + s.measurement_covariance;
        const Matrix3d L_S = S.llt().matrixL();
        const Vector3d u = Vector3d(u01(rng), u01(rng), u01(rng)).normalized();
        return gated.Update(t, pred.position() + 10 * L_S * u);
      },
      1e-9);
}

TEST(CvKalman, WithoutGateOutlierIsAccepted) {
  CvKalmanFilter f(Settings(0.05, 0.5));
  for (int k = 0; k <= 50; ++k) f.Update(0.02 * k, Vector3d(0.01 * k, 0, 0));
  const auto pred = f.PredictAt(1.02);
  ASSERT_TRUE(pred);
  const double sd = std::sqrt(pred->position_covariance()(0, 0) + 0.05 * 0.05);
  EXPECT_EQ(f.Update(1.02, pred->position() + Vector3d(10 * sd, 0, 0)), MeasurementStatus::kAccepted);
  EXPECT_GE(f.last_nis(), 100.0 - 1e-9);
}

TEST(CvKalman, StatusNames) {
  EXPECT_EQ(MeasurementStatusName(MeasurementStatus::kAccepted), "accepted");
  EXPECT_EQ(MeasurementStatusName(MeasurementStatus::kRejectedOutlier), "rejected_outlier");
  EXPECT_EQ(MeasurementStatusName(MeasurementStatus::kRejectedInvalid), "rejected_invalid");
  EXPECT_EQ(MeasurementStatusName(MeasurementStatus::kRejectedOutOfOrder), "rejected_out_of_order");
}

// ------------------------------------------------------------ settings validation
TEST(CvKalmanSettings, ValidationNamesFieldAndValue) {
  EXPECT_NO_THROW(CvKalmanFilter{});
  using S = CvKalmanSettings;
  using testing::Definiteness;
  testing::ExpectCovarianceSettingValidated<CvKalmanFilter>(&S::measurement_covariance, "cv_kalman.measurement_covariance",
                                                            Definiteness::kDefinite);
  testing::ExpectCovarianceSettingValidated<CvKalmanFilter>(&S::process_noise_density, "cv_kalman.process_noise_density",
                                                            Definiteness::kSemidefinite);
  testing::ExpectStdSettingValidated<CvKalmanFilter>(&S::initial_velocity_std, "cv_kalman.initial_velocity_std");
  testing::ExpectGateSettingValidated<CvKalmanFilter>(&S::gate_chi2, "cv_kalman");
  // Valid edge cases: q = 0 (exactly constant velocity), per-axis q, finite gate.
  CvKalmanSettings ok;
  ok.process_noise_density.setZero();
  EXPECT_NO_THROW(CvKalmanFilter{ok});
  ok.process_noise_density = Vector3d(0.1, 0.0, 2.0).asDiagonal();
  ok.gate_chi2 = 16.27;
  EXPECT_NO_THROW(CvKalmanFilter{ok});
}

}  // namespace
}  // namespace tvcbf
