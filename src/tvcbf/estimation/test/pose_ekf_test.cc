// Checks of the quaternion error-state EKF (PoseEkf): SO(3) helpers, the
// discretised error dynamics against finite differences and brute-force
// integration, one-step prediction against the exact constant-velocity
// motion, convergence on synthetic motion-capture trajectories, unit norm over
// 1e5 steps, Monte Carlo consistency (NEES / NIS against chi-square bounds),
// the quaternion sign ambiguity, PredictAt, runtime misuse, gating and
// settings validation.
#include "tvcbf/estimation/pose_ekf.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/Geometry>
#include <limits>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "estimator_checks.h"

namespace tvcbf {
namespace {

using Eigen::Matrix3d;
using Eigen::Quaterniond;
using Eigen::Vector3d;
using Eigen::Vector4d;
using Vector12d = Eigen::Matrix<double, 12, 1>;

constexpr double kDeg = std::numbers::pi / 180.0;

using testing::ChiSquareCdf;
using testing::DiscreteQ;
using testing::Gaussian3;
using testing::Rng;

// ------------------------------------------------------------ chi-square
TEST(ChiSquare, QuantilesAgreeWithKnownValues) {
  testing::ExpectChiSquareQuantilesMatchTables();
}

// ------------------------------------------------------------ helpers
Vector4d Wxyz(const Quaterniond& q) { return Vector4d(q.w(), q.x(), q.y(), q.z()); }

// exp([phi]x) written independently of the library (axis-angle).
Quaterniond ExpQ(const Vector3d& phi) {
  const double a = phi.norm();
  if (a == 0) return Quaterniond::Identity();
  return Quaterniond(Eigen::AngleAxisd(a, phi / a));
}

// log of a rotation via Eigen's AngleAxis (independent of the library).
Vector3d LogR(const Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

Matrix3d Hat(const Vector3d& v) {
  Matrix3d K;
  K << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return K;
}

struct Truth {
  Vector3d p = Vector3d::Zero();
  Vector3d v = Vector3d::Zero();
  Quaterniond q = Quaterniond::Identity();
  Vector3d w = Vector3d::Zero();  // world frame
};

// Error state [p_t - p, v_t - v, log(R_t R^T), w_t - w] of an estimate.
Vector12d ErrorState(const PoseEstimate& est, const Truth& truth) {
  Vector12d e;
  e.segment<3>(0) = truth.p - est.position;
  e.segment<3>(3) = truth.v - est.velocity;
  e.segment<3>(6) = LogR(truth.q.toRotationMatrix() * est.rotation().transpose());
  e.segment<3>(9) = truth.w - est.angular_velocity;
  return e;
}

double Nees(const PoseEstimate& est, const Truth& truth) {
  const Vector12d e = ErrorState(est, truth);
  return e.dot(est.covariance.llt().solve(e));
}

bool SameState(const PoseEkf& a, const PoseEkf& b) {
  const PoseEstimate &x = a.estimate(), &y = b.estimate();
  return a.initialized() == b.initialized() && x.time == y.time && (x.position.array() == y.position.array()).all() &&
         (x.velocity.array() == y.velocity.array()).all() && (x.quaternion.array() == y.quaternion.array()).all() &&
         (x.angular_velocity.array() == y.angular_velocity.array()).all() &&
         (x.covariance.array() == y.covariance.array()).all();
}

// Gamma(s) = int_0^s Exp(w u) du in the axis frame (independent of the
// library's basis): s P_par + sin(ws)/w P_perp + (1 - cos(ws))/w K, with
// 1 - cos(ws) = 2 sin^2(ws/2) to avoid cancellation.
Matrix3d GammaReference(const Vector3d& w, double s) {
  const double om = w.norm();
  if (om == 0) return s * Matrix3d::Identity();
  const Vector3d a = w / om;
  const Matrix3d Ppar = a * a.transpose(), Pperp = Matrix3d::Identity() - Ppar, K = Hat(a);
  const double h = std::sin(0.5 * om * s);
  return s * Ppar + std::sin(om * s) / om * Pperp + 2 * h * h / om * K;
}

PoseEkfSettings MocapSettings(double sigma_p = 1e-3, double sigma_r = 0.2 * kDeg, double q_a = 1e-3,
                              double q_w = 1e-3) {
  PoseEkfSettings s;
  s.position_measurement_covariance = sigma_p * sigma_p * Matrix3d::Identity();
  s.rotation_measurement_covariance = sigma_r * sigma_r * Matrix3d::Identity();
  s.acceleration_noise_density = q_a * Matrix3d::Identity();
  s.angular_acceleration_noise_density = q_w * Matrix3d::Identity();
  return s;
}

const Vector3d kTiltedAxis = Vector3d(0.3, -0.5, 0.81).normalized();

// ------------------------------------------------------------ SO(3) helpers
TEST(PoseEkfSo3, QuaternionExpLogRoundTripAndSign) {
  Rng rng(1);
  std::uniform_real_distribution<double> u(-1, 1);
  for (double angle : {0.0, 1e-12, 1e-6, 0.01, 0.5, 2.0, 3.1, std::numbers::pi - 1e-9}) {
    for (int trial = 0; trial < 5; ++trial) {
      const Vector3d phi = angle * Vector3d(u(rng), u(rng), u(rng)).normalized();
      const Quaterniond q = internal::QuaternionExp(phi);
      EXPECT_NEAR(q.norm(), 1.0, 1e-15);
      EXPECT_GE(q.w(), 0.0);
      EXPECT_TRUE(q.toRotationMatrix().isApprox(ExpQ(phi).toRotationMatrix(), 1e-14));
      EXPECT_LT((internal::QuaternionLog(q) - phi).norm(), 1e-13 * std::max(1.0, angle)) << angle;
      const Quaterniond minus(-q.w(), -q.x(), -q.y(), -q.z());
      EXPECT_TRUE((internal::QuaternionLog(minus).array() == internal::QuaternionLog(q).array()).all());
    }
  }
}

TEST(PoseEkfSo3, LeftJacobianMatchesFiniteDifferences) {
  // exp(phi + e d) exp(-phi) = exp(e J_l(phi) d) + O(e^2); also the reset map
  // dtheta -> log(exp(dtheta) exp(-b)) has Jacobian J_l(b) at dtheta = b.
  Rng rng(2);
  std::uniform_real_distribution<double> u(-1, 1);
  for (double angle : {0.0, 1e-7, 0.003, 0.3, 1.5, 2.8}) {
    const Vector3d phi = angle * Vector3d(u(rng), u(rng), u(rng)).normalized();
    const Matrix3d J = internal::LeftJacobianSO3(phi);
    Matrix3d J_fd;
    const double h = 1e-6;
    for (int i = 0; i < 3; ++i) {
      const Vector3d d = h * Vector3d::Unit(i);
      const Matrix3d Rm = ExpQ(-phi).toRotationMatrix();
      J_fd.col(i) =
          (LogR(ExpQ(phi + d).toRotationMatrix() * Rm) - LogR(ExpQ(phi - d).toRotationMatrix() * Rm)) / (2 * h);
    }
    EXPECT_LT((J - J_fd).norm(), 1e-8) << "angle " << angle << "\n" << J << "\n" << J_fd;
    // Series: I + [phi]/2 + [phi]^2/6 for small angles.
    if (angle < 1e-2) {  // the next term is [phi]^3 / 24
      const Matrix3d K = Hat(phi);
      EXPECT_LT((J - (Matrix3d::Identity() + K / 2 + K * K / 6)).norm(), std::pow(angle, 3) / 10 + 1e-15);
    }
  }
}

// ------------------------------------------------------------ discretisation
// F of the rotational error against central differences of the nonlinear
// motion R(dt) = exp((w + dw) dt) exp(dtheta) R0.
TEST(PoseEkfDiscretisation, RotationalTransitionMatchesFiniteDifferences) {
  const Quaterniond R0 = ExpQ(Vector3d(0.4, -1.1, 0.7));
  for (double speed : {0.0, 0.5, 2.0, 8.0}) {
    for (double dt : {0.005, 0.05, 0.7}) {
      const Vector3d w = speed * kTiltedAxis;
      Matrix3d F_thth, F_thw, Q_thth, Q_thw;
      internal::RotationalTransition(w, dt, Matrix3d::Identity(), F_thth, F_thw, Q_thth, Q_thw);
      const Matrix3d nominal = (ExpQ(w * dt) * R0).toRotationMatrix();
      auto propagate = [&](const Vector3d& dth, const Vector3d& dw) {
        const Matrix3d R = (ExpQ((w + dw) * dt) * ExpQ(dth) * R0).toRotationMatrix();
        return LogR(R * nominal.transpose());
      };
      Matrix3d Fa, Fb;
      const double h = 1e-6;
      for (int i = 0; i < 3; ++i) {
        const Vector3d d = h * Vector3d::Unit(i);
        Fa.col(i) = (propagate(d, Vector3d::Zero()) - propagate(-d, Vector3d::Zero())) / (2 * h);
        Fb.col(i) = (propagate(Vector3d::Zero(), d) - propagate(Vector3d::Zero(), -d)) / (2 * h);
      }
      EXPECT_LT((F_thth - Fa).norm(), 1e-8) << speed << " " << dt;
      EXPECT_LT((F_thw - Fb).norm(), 1e-8 * std::max(1.0, dt)) << speed << " " << dt;
      EXPECT_LT((F_thth - ExpQ(w * dt).toRotationMatrix()).norm(), 1e-14);
      EXPECT_LT((F_thw - GammaReference(w, dt)).norm(), 1e-14 * std::max(1.0, dt));
    }
  }
}

// Q_thth = int_0^dt Gamma q Gamma^T, Q_thw = int_0^dt Gamma q, by composite
// Simpson (4000 intervals) on the axis-frame Gamma; both branches of the
// library (quadrature for |w| dt <= 1, closed form above) and the switch.
TEST(PoseEkfDiscretisation, ProcessNoiseMatchesBruteForceIntegral) {
  Matrix3d q;
  q << 0.7, 0.1, -0.05, 0.1, 0.3, 0.02, -0.05, 0.02, 0.5;
  double worst = 0;
  for (double x : {0.0, 1e-9, 1e-4, 0.02, 0.3, 0.999999, 1.0, 1.000001, 2.5, 7.0, 40.0}) {
    const double dt = 0.4;
    const Vector3d w = (x / dt) * kTiltedAxis;
    Matrix3d F_thth, F_thw, Q_thth, Q_thw;
    internal::RotationalTransition(w, dt, q, F_thth, F_thw, Q_thth, Q_thw);
    const int n = 4000;
    Matrix3d A = Matrix3d::Zero(), B = Matrix3d::Zero();
    for (int k = 0; k <= n; ++k) {
      const double s = dt * k / n;
      const double c = (k == 0 || k == n) ? 1 : (k % 2 ? 4 : 2);
      const Matrix3d G = GammaReference(w, s);
      A += c * G * q * G.transpose();
      B += c * G * q;
    }
    A *= dt / (3 * n);
    B *= dt / (3 * n);
    worst = std::max({worst, (Q_thth - A).norm() / A.norm(), (Q_thw - B).norm() / B.norm()});
    EXPECT_LT((Q_thth - A).norm(), 1e-11 * A.norm()) << "x = " << x;
    EXPECT_LT((Q_thw - B).norm(), 1e-11 * B.norm()) << "x = " << x;
    EXPECT_TRUE((Q_thth.array() == Q_thth.transpose().array()).all());
    EXPECT_TRUE(Q_thth.llt().info() == Eigen::Success) << "x = " << x;
  }
  std::printf("worst relative error of Q_thth, Q_thw against the brute-force integral: %.1e\n", worst);
  // w = 0: exactly the constant-velocity blocks.
  Matrix3d F_thth, F_thw, Q_thth, Q_thw;
  internal::RotationalTransition(Vector3d::Zero(), 0.25, q, F_thth, F_thw, Q_thth, Q_thw);
  EXPECT_LT((Q_thth - 0.25 * 0.25 * 0.25 / 3 * q).norm(), 1e-16);
  EXPECT_LT((Q_thw - 0.25 * 0.25 / 2 * q).norm(), 1e-16);
  EXPECT_EQ(F_thth, Matrix3d::Identity());
  EXPECT_EQ(F_thw, 0.25 * Matrix3d::Identity());
}

// ------------------------------------------------------------ prediction
PoseEkf TumblingFilter(const PoseEkfSettings& s, Rng& rng, int steps = 30) {
  PoseEkf f(s);
  Truth x;
  x.p = Vector3d(1, 2, 0.5);
  x.v = Vector3d(0.3, -0.2, 0.1);
  x.q = ExpQ(Vector3d(0.2, 0.9, -0.4));
  x.w = 2.0 * kTiltedAxis;
  const Matrix3d Lp = s.position_measurement_covariance.llt().matrixL();
  const Matrix3d Lr = s.rotation_measurement_covariance.llt().matrixL();
  for (int k = 0; k <= steps; ++k) {
    const double t = 0.01 * k;
    const Quaterniond qt = ExpQ(x.w * t) * x.q;
    EXPECT_EQ(f.Update(t, x.p + t * x.v + Gaussian3(rng, Lp), Wxyz(ExpQ(Gaussian3(rng, Lr)) * qt)),
              MeasurementStatus::kAccepted);
  }
  return f;
}

// One step ahead: p + v dt, exp(w dt) q, v and w unchanged; covariance
// F P F^T + Q with F and Q assembled explicitly (12x12).
TEST(PoseEkf, PredictionMatchesExactConstantVelocityMotion) {
  PoseEkfSettings s = MocapSettings(1e-3, 0.2 * kDeg, 0.4, 0.3);
  s.acceleration_noise_density << 0.4, 0.05, 0, 0.05, 0.3, 0.01, 0, 0.01, 0.2;
  Rng rng(7);
  const PoseEkf f = TumblingFilter(s, rng);
  for (double dt : {0.005, 0.01, 0.3, 2.0}) {
    const auto p = f.PredictAt(f.time() + dt);
    ASSERT_TRUE(p);
    EXPECT_EQ(p->time, f.time() + dt);
    EXPECT_LT((p->position - (f.position() + dt * f.velocity())).norm(), 1e-15);
    EXPECT_EQ(p->velocity, f.velocity());
    EXPECT_EQ(p->angular_velocity, f.angular_velocity());
    const Matrix3d R_exact = Eigen::AngleAxisd(f.angular_velocity().norm() * dt, f.angular_velocity().normalized()) *
                             f.estimate().rotation();
    EXPECT_LT((p->rotation() - R_exact).norm(), 1e-14) << dt;
    EXPECT_NEAR(p->quaternion.norm(), 1.0, 1e-15);
    EXPECT_GE(p->quaternion[0], 0.0);
    // Covariance.
    Matrix12d F = Matrix12d::Identity(), Q = Matrix12d::Zero();
    Matrix3d F_thth, F_thw, Q_thth, Q_thw;
    internal::RotationalTransition(f.angular_velocity(), dt, s.angular_acceleration_noise_density, F_thth, F_thw,
                                   Q_thth, Q_thw);
    F.block<3, 3>(0, 3) = dt * Matrix3d::Identity();
    F.block<3, 3>(6, 6) = R_exact * f.estimate().rotation().transpose();  // Exp(w dt)
    F.block<3, 3>(6, 9) = GammaReference(f.angular_velocity(), dt);
    Q.topLeftCorner<6, 6>() = DiscreteQ(dt, s.acceleration_noise_density);
    Q.block<3, 3>(6, 6) = Q_thth;
    Q.block<3, 3>(6, 9) = Q_thw;
    Q.block<3, 3>(9, 6) = Q_thw.transpose();
    Q.block<3, 3>(9, 9) = dt * s.angular_acceleration_noise_density;
    const Matrix12d P = F * f.covariance() * F.transpose() + Q;
    EXPECT_LT((p->covariance - P).norm(), 1e-12 * P.norm()) << dt;
    EXPECT_TRUE((p->covariance.array() == p->covariance.transpose().array()).all());
  }
  // The linearised error dynamics are time-invariant along the mean, and the
  // discretisation is exact: three steps equal one (to rounding).
  const auto one = f.PredictAt(f.time() + 1.7);
  PoseEkf g = f;
  ASSERT_TRUE(g.Predict(f.time() + 0.2));
  ASSERT_TRUE(g.Predict(f.time() + 0.9));
  ASSERT_TRUE(g.Predict(f.time() + 1.7));
  EXPECT_LT((g.covariance() - one->covariance).norm(), 1e-12 * one->covariance.norm());
  EXPECT_LT((g.estimate().rotation() - one->rotation()).norm(), 1e-14);
  EXPECT_LT((g.position() - one->position).norm(), 1e-14);
}

TEST(PoseEkf, CoastingGrowsCovarianceAndFollowsTheMotion) {
  Rng rng(3);
  const PoseEkf f0 = TumblingFilter(MocapSettings(1e-3, 0.2 * kDeg, 0.5, 0.5), rng, 100);
  PoseEkf f = f0;
  double trace = f.covariance().trace();
  for (int k = 1; k <= 50; ++k) {
    const double t = f0.time() + 0.02 * k;
    ASSERT_TRUE(f.Predict(t));
    EXPECT_GT(f.covariance().trace(), trace) << k;
    trace = f.covariance().trace();
    EXPECT_TRUE(f.covariance().llt().info() == Eigen::Success);
    EXPECT_LT((f.position() - (f0.position() + (t - f0.time()) * f0.velocity())).norm(), 1e-12);
    const Matrix3d R = ExpQ((t - f0.time()) * f0.angular_velocity()).toRotationMatrix() * f0.estimate().rotation();
    EXPECT_LT((f.estimate().rotation() - R).norm(), 1e-12);
  }
  // The world-frame rotation uncertainty stays positive definite and the
  // first measurement after the gap is accepted.
  const double t = f.time() + 0.01;
  const Quaterniond qt = ExpQ((t - f0.time()) * f0.angular_velocity()) * f0.estimate().rotation_quaternion();
  EXPECT_EQ(f.Update(t, f0.position() + (t - f0.time()) * f0.velocity(), Wxyz(qt)), MeasurementStatus::kAccepted);
}

// ------------------------------------------------------------ closed-form update
// A second measurement at the same time as the first: with equal noise the
// gain is 1/2 on p and theta, v and w are untouched, P_pp = R_p / 2, and the
// rotation covariance is J_l(d) (R_r / 2) J_l(d)^T after the reset.
TEST(PoseEkf, SameTimeUpdateAveragesPoses) {
  PoseEkfSettings s = MocapSettings(2e-3, 0.5 * kDeg);
  s.position_measurement_covariance << 4e-6, 1e-6, 0, 1e-6, 9e-6, 2e-6, 0, 2e-6, 1e-6;
  PoseEkf f(s);
  const Quaterniond q1 = ExpQ(Vector3d(0.5, -0.3, 2.0));
  const Vector3d y(0.004, -0.006, 0.003);  // rotation between the two measurements
  const Quaterniond q2 = ExpQ(y) * q1;
  const Vector3d z1(1, 2, 3), z2(1.002, 1.999, 3.001), v0(0.5, 0, 0), w0(0, 0.3, 0);
  ASSERT_EQ(f.Initialize(0.0, z1, Wxyz(q1), v0, w0), MeasurementStatus::kAccepted);
  ASSERT_EQ(f.Update(0.0, z2, Wxyz(q2)), MeasurementStatus::kAccepted);
  EXPECT_LT((f.position() - 0.5 * (z1 + z2)).norm(), 1e-15);
  EXPECT_LT((f.position_covariance() - 0.5 * s.position_measurement_covariance).norm(), 1e-20);
  EXPECT_LT((f.estimate().rotation() - (ExpQ(0.5 * y) * q1).toRotationMatrix()).norm(), 1e-15);
  EXPECT_EQ(f.velocity(), v0);
  EXPECT_EQ(f.angular_velocity(), w0);
  const Matrix3d J = internal::LeftJacobianSO3(0.5 * y);
  EXPECT_LT((f.estimate().rotation_covariance() - J * (0.5 * s.rotation_measurement_covariance) * J.transpose()).norm(),
            1e-20);
  const Matrix6d S = 2 * (Matrix6d() << s.position_measurement_covariance, Matrix3d::Zero(), Matrix3d::Zero(),
                          s.rotation_measurement_covariance)
                             .finished();
  Vector6d inn;
  inn << z2 - z1, y;
  EXPECT_NEAR(f.last_nis(), inn.dot(S.inverse() * inn), 1e-9);
  EXPECT_TRUE(std::isfinite(f.estimate().pose_covariance().sum()));
}

// ------------------------------------------------------------ convergence
struct TrajectoryCase {
  const char* name;
  Vector3d v;   // m/s
  Vector3d w;   // rad/s, world frame
  double rate;  // Hz
};

class PoseEkfTrajectory : public ::testing::TestWithParam<TrajectoryCase> {};

INSTANTIATE_TEST_SUITE_P(
    Cases, PoseEkfTrajectory,
    ::testing::Values(TrajectoryCase{"translating_100hz", Vector3d(0.8, -0.5, 0.2), Vector3d::Zero(), 100},
                      TrajectoryCase{"tumbling_100hz", Vector3d::Zero(), 2.0 * kTiltedAxis, 100},
                      TrajectoryCase{"both_200hz", Vector3d(0.8, -0.5, 0.2), 2.0 * kTiltedAxis, 200}),
    [](const auto& info) { return std::string(info.param.name); });

// Exact constant-velocity motion, measured with 1 mm and 0.2 deg noise for
// 10 s. The filter starts at zero velocity and angular velocity.
TEST_P(PoseEkfTrajectory, ConvergesToTruth) {
  const TrajectoryCase c = GetParam();
  const PoseEkfSettings s = MocapSettings(1e-3, 0.2 * kDeg, 1e-4, 1e-4);
  PoseEkf f(s);
  Rng rng(42);
  const Matrix3d Lp = 1e-3 * Matrix3d::Identity(), Lr = 0.2 * kDeg * Matrix3d::Identity();
  const Vector3d p0(0.5, 1.0, 1.5);
  const Quaterniond q0 = ExpQ(Vector3d(0.7, -0.2, 1.3));
  auto truth = [&](double t) {
    Truth x;
    x.p = p0 + t * c.v;
    x.v = c.v;
    x.q = ExpQ(t * c.w) * q0;
    x.w = c.w;
    return x;
  };
  const int n = static_cast<int>(10 * c.rate);
  double worst_sigmas[4] = {0, 0, 0, 0}, sq[4] = {0, 0, 0, 0}, initial[4] = {0, 0, 0, 0};
  int count = 0;
  for (int k = 0; k <= n; ++k) {
    const double t = k / c.rate;
    const Truth x = truth(t);
    ASSERT_EQ(f.Update(t, x.p + Gaussian3(rng, Lp), Wxyz(ExpQ(Gaussian3(rng, Lr)) * x.q)),
              MeasurementStatus::kAccepted);
    const Vector12d e = ErrorState(f.estimate(), x);
    if (k == 0) {
      for (int b = 0; b < 4; ++b) initial[b] = e.segment<3>(3 * b).norm();
    }
    if (t >= 5.0) {  // after convergence: the error stays within a few sigma
      const Vector12d sd = f.covariance().diagonal().cwiseSqrt();
      for (int b = 0; b < 4; ++b) {
        worst_sigmas[b] =
            std::max(worst_sigmas[b], e.segment<3>(3 * b).cwiseQuotient(sd.segment<3>(3 * b)).cwiseAbs().maxCoeff());
      }
    }
    if (t >= 8.0) {  // RMS error over the last 2 s
      for (int b = 0; b < 4; ++b) sq[b] += e.segment<3>(3 * b).squaredNorm();
      ++count;
    }
  }
  double rms[4];
  for (int b = 0; b < 4; ++b) rms[b] = std::sqrt(sq[b] / count);
  const Vector12d sd = f.covariance().diagonal().cwiseSqrt();
  std::printf(
      "[%s] initial errors |p| %.1e m, |v| %.2f m/s, |theta| %.1e rad, |w| %.2f rad/s; RMS over the last 2 s: "
      "|p| %.2e m, |v| %.2e m/s, |theta| %.2e rad (%.4f deg), |w| %.2e rad/s; final sd (max axis) %.1e m, %.1e m/s, "
      "%.1e rad, %.1e rad/s; worst |err|/sd over t >= 5 s: %.2f %.2f %.2f %.2f\n",
      c.name, initial[0], initial[1], initial[2], initial[3], rms[0], rms[1], rms[2], rms[2] / kDeg, rms[3],
      sd.segment<3>(0).maxCoeff(), sd.segment<3>(3).maxCoeff(), sd.segment<3>(6).maxCoeff(),
      sd.segment<3>(9).maxCoeff(), worst_sigmas[0], worst_sigmas[1], worst_sigmas[2], worst_sigmas[3]);
  for (double w : worst_sigmas) EXPECT_LT(w, 4.5);
  // 3-d error norms; a raw measurement's RMS error is sqrt(3) 1 mm and sqrt(3) 0.2 deg.
  EXPECT_LT(rms[0], 1e-3);  // m
  EXPECT_LT(rms[1], 1e-2);  // m/s
  EXPECT_LT(rms[2], 0.15 * kDeg);
  EXPECT_LT(rms[3], 1e-2);  // rad/s
}

// 1e5 noisy updates (1000 s tumbling at 2 rad/s, 100 Hz): the quaternion
// stays unit to 1e-12 throughout, and the estimate stays locked on.
TEST(PoseEkf, QuaternionStaysUnitOver1e5Steps) {
  const PoseEkfSettings s = MocapSettings(1e-3, 0.2 * kDeg, 1e-2, 1e-2);
  PoseEkf f(s);
  Rng rng(5);
  const Matrix3d Lp = 1e-3 * Matrix3d::Identity(), Lr = 0.2 * kDeg * Matrix3d::Identity();
  const Vector3d w = 2.0 * kTiltedAxis, v(0.1, 0.05, 0);
  Quaterniond qt = ExpQ(Vector3d(0.1, 0.2, 0.3));
  const Quaterniond step = ExpQ(0.01 * w);
  double worst_norm = 0, worst_angle = 0;
  for (int k = 0; k < 100000; ++k) {
    const double t = 0.01 * k;
    ASSERT_EQ(f.Update(t, t * v + Gaussian3(rng, Lp), Wxyz(ExpQ(Gaussian3(rng, Lr)) * qt)),
              MeasurementStatus::kAccepted);
    worst_norm = std::max(worst_norm, std::abs(f.quaternion().norm() - 1));
    if (k > 100)
      worst_angle = std::max(worst_angle, LogR(qt.toRotationMatrix() * f.estimate().rotation().transpose()).norm());
    qt = (step * qt).normalized();
  }
  const auto ahead = f.PredictAt(f.time() + 0.01);
  ASSERT_TRUE(ahead);
  worst_norm = std::max(worst_norm, std::abs(ahead->quaternion.norm() - 1));
  std::printf(
      "1e5 steps: worst | |q| - 1 | = %.2e, worst orientation error after 1 s = %.4f deg, |w err| = %.2e rad/s\n",
      worst_norm, worst_angle / kDeg, (f.angular_velocity() - w).norm());
  EXPECT_LT(worst_norm, 1e-12);
  EXPECT_LT(worst_angle, 1.0 * kDeg);
  EXPECT_LT((f.angular_velocity() - w).norm(), 0.05);
}

// ------------------------------------------------------------ Monte Carlo consistency
struct ConsistencyCase {
  const char* name;
  double dt;         // measurement period (s)
  double sigma_p;    // m
  double sigma_r;    // rad
  double speed;      // |w| of the prior mean (rad/s)
  bool anisotropic;  // correlated R_p, anisotropic R_r and q_w
};

class PoseEkfConsistency : public ::testing::TestWithParam<ConsistencyCase> {};

INSTANTIATE_TEST_SUITE_P(
    Cases, PoseEkfConsistency,
    ::testing::Values(ConsistencyCase{"mocap_100hz", 0.01, 1e-3, 0.2 * kDeg, 2.0, false},
                      ConsistencyCase{"mocap_100hz_anisotropic", 0.01, 1e-3, 0.3 * kDeg, 2.0, true},
                      ConsistencyCase{"camera_30hz_anisotropic", 1.0 / 30, 5e-3, 1.0 * kDeg, 4.0, true}),
    [](const auto& info) { return std::string(info.param.name); });

// Truth simulated from the continuous model (white linear and angular
// acceleration with the filter's densities; 20 substeps per period, each
// sampling the exact integrated Wiener increments), prior drawn from the
// filter's prior, measurements every dt with every 7th missing. At each step
// k, N * mean_runs(NEES_k) ~ chi2(12 N) and N * mean_runs(NIS_k) ~ chi2(6 N)
// for a consistent filter.
TEST_P(PoseEkfConsistency, NeesAndNisWithinChiSquareBounds) {
  const ConsistencyCase c = GetParam();
  constexpr int kRuns = 100, kSteps = 150, kSub = 20;
  PoseEkfSettings s;
  s.position_measurement_covariance = c.sigma_p * c.sigma_p * Matrix3d::Identity();
  s.rotation_measurement_covariance = c.sigma_r * c.sigma_r * Matrix3d::Identity();
  s.acceleration_noise_density = 0.5 * Matrix3d::Identity();
  s.angular_acceleration_noise_density = 0.5 * Matrix3d::Identity();
  if (c.anisotropic) {
    Matrix3d Rp;
    Rp << 1.0, 0.3, 0.1, 0.3, 0.8, -0.2, 0.1, -0.2, 0.5;
    s.position_measurement_covariance = c.sigma_p * c.sigma_p * Rp;
    // Rotation noise 3x larger about one tilted axis than about the others.
    const Matrix3d U = ExpQ(Vector3d(0.4, 0.9, -0.3)).toRotationMatrix();
    s.rotation_measurement_covariance =
        c.sigma_r * c.sigma_r * U * Vector3d(9.0, 1.0, 0.5).asDiagonal() * U.transpose();
    s.angular_acceleration_noise_density = Vector3d(2.0, 0.2, 0.6).asDiagonal();
    s.acceleration_noise_density = Vector3d(0.2, 1.0, 0.05).asDiagonal();
  }
  s.initial_velocity_std = 0.3;
  s.initial_angular_velocity_std = 0.5;
  const Matrix3d Lp = s.position_measurement_covariance.llt().matrixL();
  const Matrix3d Lr = s.rotation_measurement_covariance.llt().matrixL();
  const double h = c.dt / kSub;
  const Matrix6d L_trans = DiscreteQ(h, s.acceleration_noise_density).llt().matrixL();
  const Matrix6d L_rot = DiscreteQ(h, s.angular_acceleration_noise_density).llt().matrixL();
  const Vector3d v_prior(0.5, -0.3, 0.1), w_prior = c.speed * kTiltedAxis;

  testing::NeesNisStats stats(kRuns, kSteps);
  Rng rng(20240611 + static_cast<unsigned>(1000 * c.dt) + (c.anisotropic ? 7 : 0));
  std::normal_distribution<double> n01;
  auto noise6 = [&](const Matrix6d& L) {
    Vector6d n;
    for (int i = 0; i < 6; ++i) n(i) = n01(rng);
    return Vector6d(L * n);
  };
  for (int run = 0; run < kRuns; ++run) {
    PoseEkf f(s);
    Truth x;
    x.p = Vector3d(1.0, 2.0, 0.5);
    x.v = v_prior + Gaussian3(rng, s.initial_velocity_std * Matrix3d::Identity());
    x.q = ExpQ(Gaussian3(rng, Matrix3d::Identity()));  // random attitude
    x.w = w_prior + Gaussian3(rng, s.initial_angular_velocity_std * Matrix3d::Identity());
    ASSERT_EQ(f.Initialize(0.0, x.p + Gaussian3(rng, Lp), Wxyz(ExpQ(Gaussian3(rng, Lr)) * x.q), v_prior, w_prior),
              MeasurementStatus::kAccepted);
    stats.AddNees(0, Nees(f.estimate(), x));
    for (int k = 1; k <= kSteps; ++k) {
      for (int j = 0; j < kSub; ++j) {
        const Vector6d nt = noise6(L_trans), nr = noise6(L_rot);
        x.p += h * x.v + nt.head<3>();
        x.v += nt.tail<3>();
        x.q = (ExpQ(h * x.w + nr.head<3>()) * x.q).normalized();
        x.w += nr.tail<3>();
      }
      const double t = k * c.dt;
      ASSERT_NO_FATAL_FAILURE(stats.UpdateOrCoast(f, k, t, [&] {
        return f.Update(t, x.p + Gaussian3(rng, Lp), Wxyz(ExpQ(Gaussian3(rng, Lr)) * x.q));
      }));
      stats.AddNees(k, Nees(f.estimate(), x));
    }
  }
  stats.Check(c.name, 12, 6);
}

// ------------------------------------------------------------ sign ambiguity
TEST(PoseEkf, NegatedQuaternionGivesBitwiseTheSameResult) {
  const PoseEkfSettings s = MocapSettings();
  PoseEkf a(s), b(s);
  Rng rng(8);
  std::bernoulli_distribution coin(0.5);
  const Matrix3d Lr = 0.2 * kDeg * Matrix3d::Identity();
  const Vector3d w = 2.0 * kTiltedAxis;
  const Quaterniond q0 = ExpQ(Vector3d(2.0, -1.0, 0.5));
  for (int k = 0; k <= 300; ++k) {
    const double t = 0.01 * k;
    const Vector3d z_p(0.1 * t, 0, 1);
    const Vector4d z_q = Wxyz(ExpQ(Gaussian3(rng, Lr)) * ExpQ(t * w) * q0);
    // b gets -q for every other measurement (and at initialisation), both
    // signs of w occurring along the way.
    const Vector4d z_q_b = (k == 0 || coin(rng)) ? Vector4d(-z_q) : z_q;
    EXPECT_EQ(a.Update(t, z_p, z_q), MeasurementStatus::kAccepted);
    EXPECT_EQ(b.Update(t, z_p, z_q_b), MeasurementStatus::kAccepted);
    ASSERT_TRUE(SameState(a, b)) << "step " << k;
    EXPECT_TRUE(a.last_nis() == b.last_nis() || (k == 0 && std::isnan(a.last_nis()) && std::isnan(b.last_nis())));
    EXPECT_GE(a.quaternion()[0], 0.0);
  }
  // Initialize with -q too.
  PoseEkf c(s), d(s);
  c.Initialize(1.0, Vector3d(1, 2, 3), Vector4d(0.5, 0.5, -0.5, 0.5), Vector3d(0.1, 0, 0), w);
  d.Initialize(1.0, Vector3d(1, 2, 3), Vector4d(-0.5, -0.5, 0.5, -0.5), Vector3d(0.1, 0, 0), w);
  EXPECT_TRUE(SameState(c, d));
  // A measured quaternion is normalised: 3 q is the same measurement as q.
  PoseEkf e = a, g = a;
  const Vector4d zq = Wxyz(ExpQ(3.01 * w) * q0);
  e.Update(3.01, Vector3d(0.301, 0, 1), zq);
  g.Update(3.01, Vector3d(0.301, 0, 1), 3.0 * zq);
  EXPECT_LT((e.estimate().rotation() - g.estimate().rotation()).norm(), 1e-15);
}

// ------------------------------------------------------------ PredictAt
TEST(PoseEkf, PredictAtEqualsPredictOnACopy) {
  Rng rng(4);
  const PoseEkf f = TumblingFilter(MocapSettings(), rng);
  ASSERT_NO_FATAL_FAILURE(testing::ExpectPredictAtEqualsPredictOnACopy(
      f, SameState, [&](const PoseEstimate& p, const PoseEkf& copy, double ahead) {
        EXPECT_TRUE((p.position.array() == copy.position().array()).all());
        EXPECT_TRUE((p.quaternion.array() == copy.quaternion().array()).all());
        EXPECT_TRUE((p.covariance.array() == copy.covariance().array()).all());
        if (ahead == 0.0) {
          EXPECT_TRUE(SameState(copy, f));  // t == time(): a no-op
        }
      }));
  // The accessors agree with each other.
  const PoseEstimate& e = f.estimate();
  EXPECT_LT((e.pose().rotation() - e.rotation()).norm(), 1e-15);
  EXPECT_EQ(e.pose().translation(), e.position);
  EXPECT_LT((e.body_angular_velocity() - e.rotation().transpose() * e.angular_velocity).norm(), 1e-15);
  EXPECT_EQ(Matrix3d(e.pose_covariance().topRightCorner<3, 3>()), Matrix3d(e.covariance.block<3, 3>(0, 6)));
  EXPECT_EQ(Matrix3d(e.pose_covariance().bottomRightCorner<3, 3>()), e.rotation_covariance());
}

// ------------------------------------------------------------ runtime misuse
TEST(PoseEkf, InvalidAndOutOfOrderMeasurementsLeaveStateUnchanged) {
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  const Vector4d unit(1, 0, 0, 0);
  PoseEkf f(MocapSettings());
  // Uninitialised: invalid input does not initialise.
  EXPECT_EQ(f.Update(nan, Vector3d::Zero(), unit), MeasurementStatus::kRejectedInvalid);
  EXPECT_EQ(f.Update(0.0, Vector3d(0, nan, 0), unit), MeasurementStatus::kRejectedInvalid);
  EXPECT_EQ(f.Update(0.0, Vector3d::Zero(), Vector4d::Zero()), MeasurementStatus::kRejectedInvalid);
  EXPECT_EQ(f.Initialize(0.0, Vector3d::Zero(), unit, Vector3d(inf, 0, 0), Vector3d::Zero()),
            MeasurementStatus::kRejectedInvalid);
  EXPECT_EQ(f.Initialize(0.0, Vector3d::Zero(), unit, Vector3d::Zero(), Vector3d(0, 0, nan)),
            MeasurementStatus::kRejectedInvalid);
  EXPECT_FALSE(f.initialized());
  EXPECT_FALSE(f.Predict(1.0));

  Rng rng(6);
  f = TumblingFilter(MocapSettings(), rng, 50);  // time 0.5
  const PoseEkf before = f;
  const Vector4d q = f.quaternion();
  EXPECT_EQ(f.Update(0.45, f.position(), q), MeasurementStatus::kRejectedOutOfOrder);
  EXPECT_EQ(f.Update(-5.0, f.position(), q), MeasurementStatus::kRejectedOutOfOrder);
  EXPECT_EQ(f.Update(0.6, Vector3d(nan, 0, 0), q), MeasurementStatus::kRejectedInvalid);
  EXPECT_EQ(f.Update(0.6, Vector3d(0, 0, inf), q), MeasurementStatus::kRejectedInvalid);
  EXPECT_EQ(f.Update(0.6, f.position(), Vector4d(nan, 0, 0, 1)), MeasurementStatus::kRejectedInvalid);
  EXPECT_EQ(f.Update(0.6, f.position(), Vector4d(1, inf, 0, 0)), MeasurementStatus::kRejectedInvalid);
  EXPECT_EQ(f.Update(0.6, f.position(), Vector4d::Zero()), MeasurementStatus::kRejectedInvalid);
  EXPECT_EQ(f.Update(0.6, f.position(), Vector4d(1e-13, 0, 0, 0)), MeasurementStatus::kRejectedInvalid);
  EXPECT_EQ(f.Update(0.6, f.position(), Vector4d(1e300, 1e300, 0, 0)), MeasurementStatus::kRejectedInvalid);
  EXPECT_EQ(f.Update(nan, f.position(), q), MeasurementStatus::kRejectedInvalid);
  EXPECT_EQ(f.Update(inf, f.position(), q), MeasurementStatus::kRejectedInvalid);
  EXPECT_EQ(f.Initialize(2.0, Vector3d(nan, 0, 0), q), MeasurementStatus::kRejectedInvalid);
  EXPECT_EQ(f.Initialize(2.0, Vector3d::Zero(), Vector4d(0, 0, 0, 0)), MeasurementStatus::kRejectedInvalid);
  testing::ExpectRejectedPredictionsLeaveState(f, 0.49, before, SameState);
  EXPECT_EQ(f.Update(f.time(), f.position(), f.quaternion()), MeasurementStatus::kAccepted);
  // Re-initialising at an earlier time starts a new track; Reset forgets.
  EXPECT_EQ(f.Initialize(0.0, Vector3d::Zero(), Vector4d(0, 1, 0, 0)), MeasurementStatus::kAccepted);
  EXPECT_EQ(f.time(), 0.0);
  EXPECT_EQ(f.velocity(), Vector3d::Zero());
  EXPECT_EQ(f.angular_velocity(), Vector3d::Zero());
  EXPECT_TRUE(std::isnan(f.last_nis()));
  f.Reset();
  EXPECT_FALSE(f.initialized());
  EXPECT_FALSE(f.Predict(1.0));
}

// ------------------------------------------------------------ gating
TEST(PoseEkf, GateRejectsTenSigmaOutlierAndAcceptsNormalMeasurements) {
  PoseEkfSettings s = MocapSettings(1e-3, 0.2 * kDeg, 0.5, 0.5);
  s.gate_chi2 = 35.0;
  const double false_reject = 1 - ChiSquareCdf(35.0, 6);
  EXPECT_LT(false_reject, 5e-6);
  EXPECT_TRUE(std::isinf(PoseEkfSettings{}.gate_chi2));  // default: gating disabled
  PoseEkf gated(s);
  Rng rng(11);
  const Matrix3d Lp = 1e-3 * Matrix3d::Identity(), Lr = 0.2 * kDeg * Matrix3d::Identity();
  const Vector3d p0(1, 1, 1), v(0.3, 0.1, -0.2), w = 2.0 * kTiltedAxis;
  const Quaterniond q0 = ExpQ(Vector3d(0.3, 0.3, 0.3));
  auto measure = [&](double t) {
    return std::pair<Vector3d, Vector4d>(p0 + t * v + Gaussian3(rng, Lp),
                                         Wxyz(ExpQ(Gaussian3(rng, Lr)) * ExpQ(t * w) * q0));
  };
  // 10-sigma outliers in random 6-d directions: y = 10 L_S u, |u| = 1.
  std::uniform_real_distribution<double> u01(-1, 1);
  testing::ExpectGateRejectsOutliers(
      gated, 0.01, 12, SameState,
      [&](double t) {
        const auto [zp, zq] = measure(t);
        return gated.Update(t, zp, zq);
      },
      [&](int trial, double t, const PoseEstimate& pred) {
        Matrix6d S = pred.pose_covariance();
        S.topLeftCorner<3, 3>() += s.position_measurement_covariance;
        S.bottomRightCorner<3, 3>() += s.rotation_measurement_covariance;
        const Matrix6d L_S = S.llt().matrixL();
        Vector6d u;
        for (int i = 0; i < 6; ++i) u(i) = u01(rng);
        if (trial == 0) u << 1, 0, 0, 0, 0, 0;  // pure position outlier
        if (trial == 1) u << 0, 0, 0, 0, 0, 1;  // pure rotation outlier
        u.normalize();
        const Vector6d y = 10 * L_S * u;
        return gated.Update(t, pred.position + y.head<3>(), Wxyz(ExpQ(y.tail<3>()) * pred.rotation_quaternion()));
      },
      1e-6);
}

TEST(PoseEkf, WithoutGateOutlierIsAccepted) {
  Rng rng(12);
  PoseEkf f = TumblingFilter(MocapSettings(1e-3, 0.2 * kDeg, 0.5, 0.5), rng);
  const auto pred = f.PredictAt(f.time() + 0.01);
  ASSERT_TRUE(pred);
  const double sd = std::sqrt(pred->rotation_covariance()(2, 2) + std::pow(0.2 * kDeg, 2));
  const Vector4d zq = Wxyz(ExpQ(Vector3d(0, 0, 10 * sd)) * pred->rotation_quaternion());
  EXPECT_EQ(f.Update(pred->time, pred->position, zq), MeasurementStatus::kAccepted);
  EXPECT_GE(f.last_nis(), 100.0 - 1e-6);
}

// ------------------------------------------------------------ settings validation
TEST(PoseEkfSettings, ValidationNamesFieldAndValue) {
  EXPECT_NO_THROW(PoseEkf{});
  // Each field under the contract of its kind (tests/estimator_checks.h).
  using S = PoseEkfSettings;
  using testing::Definiteness;
  testing::ExpectCovarianceSettingValidated<PoseEkf>(&S::position_measurement_covariance,
                                                     "pose_ekf.position_measurement_covariance", Definiteness::kDefinite);
  testing::ExpectCovarianceSettingValidated<PoseEkf>(&S::rotation_measurement_covariance,
                                                     "pose_ekf.rotation_measurement_covariance", Definiteness::kDefinite);
  testing::ExpectCovarianceSettingValidated<PoseEkf>(&S::acceleration_noise_density, "pose_ekf.acceleration_noise_density",
                                                     Definiteness::kSemidefinite);
  testing::ExpectCovarianceSettingValidated<PoseEkf>(&S::angular_acceleration_noise_density,
                                                     "pose_ekf.angular_acceleration_noise_density",
                                                     Definiteness::kSemidefinite);
  testing::ExpectStdSettingValidated<PoseEkf>(&S::initial_velocity_std, "pose_ekf.initial_velocity_std");
  testing::ExpectStdSettingValidated<PoseEkf>(&S::initial_angular_velocity_std, "pose_ekf.initial_angular_velocity_std");
  testing::ExpectGateSettingValidated<PoseEkf>(&S::gate_chi2, "pose_ekf");
  // Valid edge cases: zero process noise (exactly constant twist), finite gate.
  PoseEkfSettings ok;
  ok.acceleration_noise_density.setZero();
  ok.angular_acceleration_noise_density.setZero();
  ok.gate_chi2 = 22.46;
  EXPECT_NO_THROW(PoseEkf{ok});
}

TEST(PoseEkf, ZeroProcessNoiseStaysFinite) {
  PoseEkfSettings s = MocapSettings(1e-3, 0.2 * kDeg, 0.0, 0.0);
  PoseEkf f(s);
  const Vector3d w = 2.0 * kTiltedAxis;
  for (int k = 0; k <= 2000; ++k) {
    const double t = 0.01 * k;
    ASSERT_EQ(f.Update(t, Vector3d(0.2 * t, 0, 0), Wxyz(ExpQ(t * w))), MeasurementStatus::kAccepted) << k;
  }
  EXPECT_TRUE(f.covariance().allFinite());
  EXPECT_TRUE(f.covariance().llt().info() == Eigen::Success);
  EXPECT_LT((f.angular_velocity() - w).norm(), 1e-6);
  EXPECT_LT((f.velocity() - Vector3d(0.2, 0, 0)).norm(), 1e-6);
}

}  // namespace
}  // namespace tvcbf

namespace tvcbf {
namespace {

// PredictMeanAt is PredictAt's mean and position covariance, bit for bit
// (the controller's shortcut), after updates that fill every covariance block.
TEST(PoseEkfPredictMean, EqualsTheFullPredictionBitForBit) {
  std::mt19937 rng(4);
  std::normal_distribution<double> g;
  PoseEkfSettings settings;
  settings.acceleration_noise_density = Eigen::Vector3d(2.0, 1.0, 0.5).asDiagonal();
  PoseEkf ekf(settings);
  PoseMeanPrediction m;
  EXPECT_FALSE(ekf.PredictMeanAt(0.0, m));  // uninitialised
  double t = 0;
  int compared = 0;
  for (int k = 0; k < 200; ++k) {
    t += 0.005;
    const Eigen::Vector3d p(std::sin(t) + 0.001 * g(rng), 0.3 * t, 0.2 + 0.001 * g(rng));
    const Eigen::Quaterniond q(Eigen::AngleAxisd(0.7 * t, Eigen::Vector3d(1, 2, 3).normalized()));
    ekf.Update(t, p, Eigen::Vector4d(q.w(), q.x(), q.y(), q.z()));
    for (double ahead : {0.0, 0.001, 0.01, 0.3}) {
      const auto full = ekf.PredictAt(t + ahead);
      ASSERT_TRUE(full.has_value());
      ASSERT_TRUE(ekf.PredictMeanAt(t + ahead, m));
      EXPECT_EQ(m.time, full->time);
      EXPECT_EQ(m.position, full->position);
      EXPECT_EQ(m.velocity, full->velocity);
      EXPECT_EQ(m.quaternion, full->quaternion);
      EXPECT_EQ(m.angular_velocity, full->angular_velocity);
      EXPECT_EQ(m.position_covariance, full->position_covariance()) << "ahead " << ahead;
      EXPECT_EQ(m.pose().rotation(), full->pose().rotation());
      ++compared;
    }
  }
  EXPECT_EQ(compared, 800);
  const PoseMeanPrediction before = m;
  EXPECT_FALSE(ekf.PredictMeanAt(t - 1, m));  // the past
  EXPECT_FALSE(ekf.PredictMeanAt(std::numeric_limits<double>::quiet_NaN(), m));
  EXPECT_EQ(m.position, before.position);  // unchanged on failure
}

}  // namespace
}  // namespace tvcbf
