#pragma once
// Constant-velocity Kalman filter for the state of a moving obstacle.
//
// State x = [p; v] (6): position (m) and velocity (m/s) in the world frame.
// Model (continuous white-noise acceleration, per axis coupled by q):
//
//   p' = v,   v' = w(t),   E[w(t) w(s)^T] = q delta(t - s)   (q: 3x3, m^2/s^3)
//
// discretised exactly over dt >= 0:
//
//   F = [[I, dt I], [0, I]],   Q = [[dt^3/3, dt^2/2], [dt^2/2, dt]] kron q.
//
// Measurements z = p + n, n ~ N(0, R) (R: 3x3, m^2). Update in Joseph form,
// covariance re-symmetrised after every step. Time stamps are seconds
// (doubles) on a clock of the caller's choosing; the filter only ever moves
// forward in time.
//
// Per-tick calls (Initialize, Predict, Update, PredictAt and the queries)
// never throw and allocate no heap memory. Runtime misuse is reported through
// the return value and leaves the filter unchanged. Only the constructor
// throws (std::invalid_argument naming the settings field and its value).

#include <cstdint>
#include <limits>
#include <optional>
#include <string_view>

#include <Eigen/Core>

#include "tvcbf/estimation/defaults.h"

#include "tvcbf/geometry/pose.h"  // Vector6d
#include "tvcbf/common/enum_names.h"

namespace tvcbf {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

/// Outcome of offering a measurement to the filter.
enum class MeasurementStatus : std::uint8_t {
  kAccepted,            ///< used (also: used to initialise an uninitialised filter)
  kRejectedOutlier,     ///< innovation NIS above settings.gate_chi2; filter unchanged
  kRejectedInvalid,     ///< non-finite time / measurement / velocity, or a numerically
                        ///< unusable innovation covariance; filter unchanged
  kRejectedOutOfOrder,  ///< time stamp earlier than the filter's time; filter unchanged
};
std::string_view MeasurementStatusName(MeasurementStatus status);

inline constexpr EnumNames<MeasurementStatus, 4> kMeasurementStatusNames{{{MeasurementStatus::kAccepted, "accepted"}, {MeasurementStatus::kRejectedOutlier, "rejected_outlier"}, {MeasurementStatus::kRejectedInvalid, "rejected_invalid"}, {MeasurementStatus::kRejectedOutOfOrder, "rejected_out_of_order"}}};
constexpr const auto& NamesOf(MeasurementStatus) { return kMeasurementStatusNames; }

struct CvKalmanSettings {
  /// R: covariance of a position measurement (m^2), symmetric positive definite.
  Eigen::Matrix3d measurement_covariance = estimation_defaults::kPositionMeasurementStd *
                                           estimation_defaults::kPositionMeasurementStd * Eigen::Matrix3d::Identity();
  /// q: spectral density of the white-noise acceleration (m^2/s^3), symmetric
  /// positive semidefinite (0 = exactly constant velocity). Per-axis densities:
  /// `Eigen::Vector3d(qx, qy, qz).asDiagonal()`.
  Eigen::Matrix3d process_noise_density = estimation_defaults::kProcessNoise * Eigen::Matrix3d::Identity();
  /// Standard deviation (m/s, per axis, > 0) of the initial velocity about the
  /// initial velocity (0 unless given to Initialize).
  double initial_velocity_std = estimation_defaults::kInitialVelocityStd;
  /// Mahalanobis gate: a measurement whose normalised innovation squared
  /// y^T S^-1 y exceeds this (chi-square, 3 dof) is rejected as an outlier.
  /// > 0; +infinity (the default) disables gating. E.g. 16.27 rejects 0.1%
  /// of consistent measurements.
  double gate_chi2 = std::numeric_limits<double>::infinity();
};

/// Mean and covariance of the state at one time.
struct CvKalmanEstimate {
  double time = 0;                             ///< s
  Vector6d mean = Vector6d::Zero();            ///< [p (m); v (m/s)]
  Matrix6d covariance = Matrix6d::Identity();  ///< of [p; v]

  Eigen::Vector3d position() const { return mean.head<3>(); }
  Eigen::Vector3d velocity() const { return mean.tail<3>(); }
  Eigen::Matrix3d position_covariance() const { return covariance.topLeftCorner<3, 3>(); }
  Eigen::Matrix3d velocity_covariance() const { return covariance.bottomRightCorner<3, 3>(); }
};

class CvKalmanFilter {
 public:
  /// Validates the settings; throws std::invalid_argument naming the field
  /// (e.g. "cv_kalman.gate_chi2 must be > 0 (or +inf to disable), got -1").
  explicit CvKalmanFilter(const CvKalmanSettings& settings = {});

  const CvKalmanSettings& settings() const { return settings_; }

  /// Forgets the state (back to uninitialised).
  void Reset();

  /// (Re)initialises from a position measurement z at time t: p = z,
  /// P_pp = R, v = v0 (zero in the first overload), P_vv = sigma_v^2 I,
  /// P_pv = 0. Any finite t is allowed (this starts a new track).
  /// kRejectedInvalid if t, z or v0 is not finite (filter unchanged).
  MeasurementStatus Initialize(double t, const Eigen::Vector3d& z);
  MeasurementStatus Initialize(double t, const Eigen::Vector3d& z, const Eigen::Vector3d& v0);

  /// Propagates the state to time t >= time() (t == time() is a no-op).
  /// Returns false, leaving the filter unchanged, if the filter is
  /// uninitialised, t is not finite, t < time(), or the result would not be
  /// finite. Use it to coast through missing measurements.
  bool Predict(double t);

  /// Processes a position measurement z taken at time t: predicts to t, gates
  /// and updates. On an uninitialised filter this is Initialize(t, z).
  /// Rejections leave the filter unchanged (time included).
  MeasurementStatus Update(double t, const Eigen::Vector3d& z);

  /// The estimate Predict(t) would produce, without modifying the filter;
  /// std::nullopt where Predict(t) would return false.
  std::optional<CvKalmanEstimate> PredictAt(double t) const;

  bool initialized() const { return initialized_; }
  /// The current estimate (meaningless until initialized()).
  const CvKalmanEstimate& estimate() const { return state_; }
  double time() const { return state_.time; }
  const Vector6d& mean() const { return state_.mean; }
  const Matrix6d& covariance() const { return state_.covariance; }
  Eigen::Vector3d position() const { return state_.position(); }
  Eigen::Vector3d velocity() const { return state_.velocity(); }
  Eigen::Matrix3d position_covariance() const { return state_.position_covariance(); }

  /// Normalised innovation squared y^T S^-1 y of the last measurement that
  /// reached the gate (accepted or rejected as an outlier); NaN if none since
  /// the last (re)initialisation. A diagnostic only; not part of the state.
  double last_nis() const { return last_nis_; }

 private:
  CvKalmanSettings settings_;
  bool initialized_ = false;
  CvKalmanEstimate state_;
  double last_nis_ = std::numeric_limits<double>::quiet_NaN();
};

namespace internal {
/// x(t0 + dt) for the model above: mean F x, covariance F P F^T + Q(dt).
/// dt >= 0. Exposed for tests.
void PredictConstantVelocity(const Vector6d& mean, const Matrix6d& covariance, double dt,
                             const Eigen::Matrix3d& q, Vector6d& mean_out, Matrix6d& covariance_out);
}  // namespace internal

}  // namespace tvcbf
