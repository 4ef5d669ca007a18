#include "tvcbf/estimation/cv_kalman.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "tvcbf/estimation/covariance_check.h"
#include "tvcbf/common/check.h"
#include "tvcbf/common/format.h"

namespace tvcbf {
namespace {

// Covariance settings: the shared check (tvcbf/estimation/covariance_check.h).
Eigen::Matrix3d ValidateSymmetric(std::string_view field, const Eigen::Matrix3d& M, bool definite) {
  return internal::ValidateCovariance("cv_kalman", field, M, definite);
}

void Symmetrize(Matrix6d& P) { P = (0.5 * (P + P.transpose())).eval(); }

}  // namespace

std::string_view MeasurementStatusName(MeasurementStatus status) { return EnumName(status); }

namespace internal {

void PredictConstantVelocity(const Vector6d& mean, const Matrix6d& covariance, double dt,
                             const Eigen::Matrix3d& q, Vector6d& mean_out, Matrix6d& covariance_out) {
  // Blockwise F P F^T + Q with F = [[I, dt I], [0, I]]; inputs are read in
  // full before the outputs are written, so they may alias.
  const Eigen::Matrix3d Ppp = covariance.topLeftCorner<3, 3>();
  const Eigen::Matrix3d Ppv = covariance.topRightCorner<3, 3>();
  const Eigen::Matrix3d Pvp = covariance.bottomLeftCorner<3, 3>();
  const Eigen::Matrix3d Pvv = covariance.bottomRightCorner<3, 3>();
  const double dt2 = dt * dt;
  const double dt3 = dt2 * dt;
  const Eigen::Vector3d p = mean.head<3>() + dt * mean.tail<3>();
  const Eigen::Vector3d v = mean.tail<3>();
  const Eigen::Matrix3d Ppp_new = Ppp + dt * (Ppv + Pvp) + dt2 * Pvv + (dt3 / 3.0) * q;
  const Eigen::Matrix3d Ppv_new = 0.5 * (Ppv + Pvp.transpose()) + dt * Pvv + (dt2 / 2.0) * q;
  const Eigen::Matrix3d Pvv_new = Pvv + dt * q;
  mean_out.head<3>() = p;
  mean_out.tail<3>() = v;
  covariance_out.topLeftCorner<3, 3>() = 0.5 * (Ppp_new + Ppp_new.transpose());
  covariance_out.topRightCorner<3, 3>() = Ppv_new;
  covariance_out.bottomLeftCorner<3, 3>() = Ppv_new.transpose();
  covariance_out.bottomRightCorner<3, 3>() = 0.5 * (Pvv_new + Pvv_new.transpose());
}

}  // namespace internal

CvKalmanFilter::CvKalmanFilter(const CvKalmanSettings& settings) : settings_(settings) {
  settings_.measurement_covariance =
      ValidateSymmetric("measurement_covariance", settings.measurement_covariance, /*definite=*/true);
  settings_.process_noise_density =
      ValidateSymmetric("process_noise_density", settings.process_noise_density, /*definite=*/false);
  internal::ValidateStd("cv_kalman", "initial_velocity_std", settings.initial_velocity_std);
  internal::ValidateGate("cv_kalman", settings.gate_chi2);
}

void CvKalmanFilter::Reset() {
  initialized_ = false;
  state_ = CvKalmanEstimate{};
  last_nis_ = std::numeric_limits<double>::quiet_NaN();
}

MeasurementStatus CvKalmanFilter::Initialize(double t, const Eigen::Vector3d& z) {
  return Initialize(t, z, Eigen::Vector3d::Zero());
}

MeasurementStatus CvKalmanFilter::Initialize(double t, const Eigen::Vector3d& z, const Eigen::Vector3d& v0) {
  if (!std::isfinite(t) || !z.allFinite() || !v0.allFinite()) return MeasurementStatus::kRejectedInvalid;
  const double var_v = settings_.initial_velocity_std * settings_.initial_velocity_std;
  state_.time = t;
  state_.mean << z, v0;
  state_.covariance.setZero();
  state_.covariance.topLeftCorner<3, 3>() = settings_.measurement_covariance;
  state_.covariance.bottomRightCorner<3, 3>() = var_v * Eigen::Matrix3d::Identity();
  initialized_ = true;
  last_nis_ = std::numeric_limits<double>::quiet_NaN();
  return MeasurementStatus::kAccepted;
}

std::optional<CvKalmanEstimate> CvKalmanFilter::PredictAt(double t) const {
  if (!initialized_ || !std::isfinite(t) || !(t >= state_.time)) return std::nullopt;
  std::optional<CvKalmanEstimate> out(std::in_place);
  out->time = t;
  internal::PredictConstantVelocity(state_.mean, state_.covariance, t - state_.time,
                                    settings_.process_noise_density, out->mean, out->covariance);
  if (!out->mean.allFinite() || !out->covariance.allFinite()) return std::nullopt;
  return out;
}

bool CvKalmanFilter::Predict(double t) {
  const std::optional<CvKalmanEstimate> predicted = PredictAt(t);
  if (!predicted) return false;
  state_ = *predicted;
  return true;
}

MeasurementStatus CvKalmanFilter::Update(double t, const Eigen::Vector3d& z) {
  if (!std::isfinite(t) || !z.allFinite()) return MeasurementStatus::kRejectedInvalid;
  if (!initialized_) return Initialize(t, z);
  if (!(t >= state_.time)) return MeasurementStatus::kRejectedOutOfOrder;
  const std::optional<CvKalmanEstimate> predicted = PredictAt(t);
  if (!predicted) return MeasurementStatus::kRejectedInvalid;  // overflow while predicting
  const Vector6d& x = predicted->mean;
  const Matrix6d& P = predicted->covariance;
  const Eigen::Matrix3d& R = settings_.measurement_covariance;

  // Innovation y = z - H x, S = H P H^T + R with H = [I 0].
  const Eigen::Vector3d y = z - x.head<3>();
  const Eigen::Matrix3d S = P.topLeftCorner<3, 3>() + R;
  const Eigen::LLT<Eigen::Matrix3d> llt(S);
  if (llt.info() != Eigen::Success) return MeasurementStatus::kRejectedInvalid;
  const double nis = y.dot(llt.solve(y));
  if (!std::isfinite(nis)) return MeasurementStatus::kRejectedInvalid;
  if (nis > settings_.gate_chi2) {
    last_nis_ = nis;
    return MeasurementStatus::kRejectedOutlier;
  }

  // Gain K = P H^T S^-1 (6x3), from S K^T = H P.
  const Eigen::Matrix<double, 6, 3> PHt = P.leftCols<3>();
  const Eigen::Matrix<double, 6, 3> K = llt.solve(PHt.transpose()).transpose();
  // Joseph form: P+ = (I - K H) P (I - K H)^T + K R K^T.
  Matrix6d A = Matrix6d::Identity();
  A.leftCols<3>() -= K;
  Matrix6d P_new = A * P * A.transpose() + K * R * K.transpose();
  Symmetrize(P_new);
  const Vector6d x_new = x + K * y;
  if (!x_new.allFinite() || !P_new.allFinite()) return MeasurementStatus::kRejectedInvalid;

  state_.time = t;
  state_.mean = x_new;
  state_.covariance = P_new;
  last_nis_ = nis;
  return MeasurementStatus::kAccepted;
}

}  // namespace tvcbf
