#pragma once
// Error-state (multiplicative) extended Kalman filter for the full pose of a
// moving obstacle: position, velocity, orientation and angular velocity from
// noisy pose measurements (e.g. motion capture).
//
// State (all in the world frame W):
//   p (m), v (m/s), R = R(q) (unit quaternion [w, x, y, z] at the interface),
//   w (rad/s): the angular velocity expressed in the WORLD frame, so that
//   R' = [w]x R and, for constant w, R(t) = exp([w t]x) R(0) (the library's
//   world-frame convention; the body-frame rate is R^T w).
// Model: constant velocity, driven by white linear and angular accelerations
//   v' = a(t),  w' = alpha(t),  E[a a^T] = q_a delta,  E[alpha alpha^T] = q_w delta
//   (q_a: m^2/s^3, q_w: rad^2/s^3; symmetric positive semidefinite 3x3).
// Error state (12): e = [dp, dv, dtheta, dw] with
//   p_true = p + dp, v_true = v + dv, R_true = exp([dtheta]x) R (world-frame
//   small rotation, as Pose::Perturbed), w_true = w + dw.
// Prediction over dt >= 0:
//   p <- p + v dt,  q <- exp(w dt) q,  v, w unchanged;
//   P <- F P F^T + Q(dt) with the exact discretisation of the linearised error
//   dynamics  dp' = dv, dv' = a, dtheta' = [w]x dtheta + dw, dw' = alpha:
//     F = [[I, dt I, 0, 0], [0, I, 0, 0], [0, 0, Exp(w dt), Gamma], [0, 0, 0, I]],
//     Gamma = J_l(w dt) dt  (J_l the left Jacobian of SO(3)),
//   and Q(dt) = int_0^dt Phi(s) G q G^T Phi(s)^T ds: the constant-velocity
//   blocks [[dt^3/3, dt^2/2], [dt^2/2, dt]] kron q_a for (dp, dv), and for
//   (dtheta, dw) the same integral with the rotating Phi (closed form; it
//   tends to the constant-velocity blocks of q_w as |w| dt -> 0).
// Measurement: a pose (z_p, z_q) with z_p = p + n_p, R(z_q) = exp([n_r]x) R,
//   n_p ~ N(0, R_p), n_r ~ N(0, R_r) (world-frame small angle). Innovation
//   y = [z_p - p; log(R(z_q) R^T)] (the quaternion sign is irrelevant: q and
//   -q give bitwise the same update), H = [[I 0 0 0], [0 0 I 0]]. Joseph-form
//   update, then injection p += dp, v += dv, q <- exp(dtheta) q (renormalised,
//   sign chosen with w >= 0), w += dw, and the covariance reset
//   P <- G P G^T with G = I except G_theta = J_l(dtheta).
//
// Per-tick calls (Initialize, Predict, Update, PredictAt and the queries)
// never throw and allocate no heap memory. Runtime misuse is reported through
// the return value and leaves the filter unchanged. Only the constructor
// throws (std::invalid_argument naming the settings field and its value).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <limits>
#include <optional>

#include "tvcbf/estimation/cv_kalman.h"  // MeasurementStatus
#include "tvcbf/estimation/defaults.h"
#include "tvcbf/geometry/pose.h"

namespace tvcbf {

using Matrix12d = Eigen::Matrix<double, 12, 12>;

struct PoseEkfSettings {
  /// R_p: covariance of a measured position (m^2), symmetric positive definite.
  Eigen::Matrix3d position_measurement_covariance = estimation_defaults::kPositionMeasurementStd *
                                                    estimation_defaults::kPositionMeasurementStd *
                                                    Eigen::Matrix3d::Identity();
  /// R_r: covariance of a measured orientation as a world-frame small rotation
  /// (rad^2): R(z_q) = exp([n]x) R_true, n ~ N(0, R_r). Symmetric positive definite.
  Eigen::Matrix3d rotation_measurement_covariance = estimation_defaults::kRotationMeasurementStd *
                                                    estimation_defaults::kRotationMeasurementStd *
                                                    Eigen::Matrix3d::Identity();
  /// q_a: spectral density of the white linear acceleration (m^2/s^3),
  /// symmetric positive semidefinite (0 = exactly constant velocity).
  Eigen::Matrix3d acceleration_noise_density = estimation_defaults::kProcessNoise * Eigen::Matrix3d::Identity();
  /// q_w: spectral density of the white angular acceleration, world frame
  /// (rad^2/s^3), symmetric positive semidefinite (0 = exactly constant w).
  Eigen::Matrix3d angular_acceleration_noise_density =
      estimation_defaults::kAngularProcessNoise * Eigen::Matrix3d::Identity();
  /// Standard deviation (m/s, per axis, > 0) of the initial velocity.
  double initial_velocity_std = estimation_defaults::kInitialVelocityStd;
  /// Standard deviation (rad/s, per axis, > 0) of the initial angular velocity.
  double initial_angular_velocity_std = estimation_defaults::kInitialAngularVelocityStd;
  /// Mahalanobis gate on the 6-dof innovation: a measurement with
  /// y^T S^-1 y above this (chi-square, 6 dof) is rejected as an outlier.
  /// > 0; +infinity (the default) disables gating. E.g. 22.46 rejects 0.1%
  /// of consistent measurements.
  double gate_chi2 = std::numeric_limits<double>::infinity();
};

/// Mean and covariance of the obstacle's pose and twist at one time.
struct PoseEstimate {
  double time = 0;                                             ///< s
  Eigen::Vector3d position = Eigen::Vector3d::Zero();          ///< p_WO (m)
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();          ///< v_WO (m/s)
  Eigen::Vector4d quaternion = Eigen::Vector4d(1, 0, 0, 0);    ///< R_WO as [w, x, y, z], unit, w >= 0
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();  ///< w_WO, world frame (rad/s)
  /// Covariance of the error state [dp, dv, dtheta, dw] (dtheta world frame).
  Matrix12d covariance = Matrix12d::Identity();

  Eigen::Quaterniond rotation_quaternion() const {
    return Eigen::Quaterniond(quaternion[0], quaternion[1], quaternion[2], quaternion[3]);
  }
  Eigen::Matrix3d rotation() const { return rotation_quaternion().toRotationMatrix(); }
  /// The mean pose X_WO.
  Pose pose() const { return Pose(position, rotation()); }
  /// Body-frame angular velocity R^T w.
  Eigen::Vector3d body_angular_velocity() const { return rotation().transpose() * angular_velocity; }
  Eigen::Matrix3d position_covariance() const { return covariance.block<3, 3>(0, 0); }
  Eigen::Matrix3d velocity_covariance() const { return covariance.block<3, 3>(3, 3); }
  Eigen::Matrix3d rotation_covariance() const { return covariance.block<3, 3>(6, 6); }
  Eigen::Matrix3d angular_velocity_covariance() const { return covariance.block<3, 3>(9, 9); }
  /// Covariance of the pose error [dp; dtheta] (the library's pose 6-vector).
  Matrix6d pose_covariance() const;
};

/// The mean and the position covariance of a prediction: the fields a safety
/// filter reads (PoseEkf::PredictMeanAt).
struct PoseMeanPrediction {
  double time = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Vector4d quaternion = Eigen::Vector4d(1, 0, 0, 0);  ///< [w, x, y, z]
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();
  Eigen::Matrix3d position_covariance = Eigen::Matrix3d::Identity();
  Pose pose() const;
};

class PoseEkf {
 public:
  /// Validates the settings; throws std::invalid_argument naming the field
  /// (e.g. "pose_ekf.gate_chi2 must be > 0 (or +inf to disable gating), got -1").
  explicit PoseEkf(const PoseEkfSettings& settings = {});

  const PoseEkfSettings& settings() const { return settings_; }

  /// Forgets the state (back to uninitialised).
  void Reset();

  /// (Re)initialises from a pose measurement (z_p, z_q [w, x, y, z]) at time
  /// t: p = z_p, q = z_q normalised, P_pp = R_p, P_thth = R_r, v = v0 and
  /// w = w0 (zero in the first overload), P_vv = sigma_v^2 I,
  /// P_ww = sigma_w^2 I, no cross-covariances. Any finite t is allowed.
  /// kRejectedInvalid if an input is not finite or z_q is (numerically) zero.
  MeasurementStatus Initialize(double t, const Eigen::Vector3d& z_p, const Eigen::Vector4d& z_q);
  MeasurementStatus Initialize(double t, const Eigen::Vector3d& z_p, const Eigen::Vector4d& z_q,
                               const Eigen::Vector3d& v0, const Eigen::Vector3d& w0);

  /// Propagates the state to time t >= time() (t == time() is a no-op).
  /// Returns false, leaving the filter unchanged, if the filter is
  /// uninitialised, t is not finite, t < time(), or the result would not be
  /// finite. Use it to coast through missing measurements.
  bool Predict(double t);

  /// Processes a pose measurement taken at time t (z_q any non-zero finite
  /// quaternion [w, x, y, z]; normalised; q and -q are the same measurement):
  /// predicts to t, gates and updates. On an uninitialised filter this is
  /// Initialize(t, z_p, z_q). Rejections leave the filter unchanged.
  MeasurementStatus Update(double t, const Eigen::Vector3d& z_p, const Eigen::Vector4d& z_q);

  /// The estimate Predict(t) would produce, without modifying the filter;
  /// std::nullopt where Predict(t) would return false.
  std::optional<PoseEstimate> PredictAt(double t) const;

  /// PredictAt(t)'s mean and position covariance, bit for bit, without the
  /// full 12 x 12 covariance propagation (the position block of F P F^T + Q
  /// involves only the position and velocity blocks of P): about a tenth of
  /// the arithmetic, for a controller that predicts every obstacle every
  /// tick. Returns false, leaving `out` unchanged, if the filter is
  /// uninitialised, t is not finite, t < time(), or the result is not finite.
  bool PredictMeanAt(double t, PoseMeanPrediction& out) const;

  bool initialized() const { return initialized_; }
  /// The current estimate (meaningless until initialized()).
  const PoseEstimate& estimate() const { return state_; }
  double time() const { return state_.time; }
  const Matrix12d& covariance() const { return state_.covariance; }
  const Eigen::Vector3d& position() const { return state_.position; }
  const Eigen::Vector3d& velocity() const { return state_.velocity; }
  const Eigen::Vector4d& quaternion() const { return state_.quaternion; }
  const Eigen::Vector3d& angular_velocity() const { return state_.angular_velocity; }
  Pose pose() const { return state_.pose(); }
  Eigen::Matrix3d position_covariance() const { return state_.position_covariance(); }

  /// Normalised innovation squared y^T S^-1 y (6 dof) of the last measurement
  /// that reached the gate (accepted or rejected as an outlier); NaN if none
  /// since the last (re)initialisation. A diagnostic only.
  double last_nis() const { return last_nis_; }

 private:
  PoseEkfSettings settings_;
  bool initialized_ = false;
  PoseEstimate state_;
  double last_nis_ = std::numeric_limits<double>::quiet_NaN();
};

namespace internal {
/// Left Jacobian of SO(3): J_l(phi) = sum_k [phi]x^k / (k + 1)!, so that
/// exp([phi + d]x) = exp([J_l(phi) d]x) exp([phi]x) to first order in d.
Eigen::Matrix3d LeftJacobianSO3(const Eigen::Vector3d& phi);
/// Unit quaternion of exp([phi]x) (any |phi|), with w >= 0 for |phi| <= pi.
Eigen::Quaterniond QuaternionExp(const Eigen::Vector3d& phi);
/// phi with exp([phi]x) = R(q), |phi| <= pi (q and -q give the same phi);
/// q must be unit.
Eigen::Vector3d QuaternionLog(const Eigen::Quaterniond& q);
/// The rotational blocks of the discretised error dynamics over dt >= 0 at
/// angular velocity w: F_thth = Exp(w dt), F_thw = J_l(w dt) dt, and the
/// process noise Q_thth, Q_thw (Q_wth = Q_thw^T), Q_ww = dt q_w.
void RotationalTransition(const Eigen::Vector3d& w, double dt, const Eigen::Matrix3d& q_w, Eigen::Matrix3d& F_thth,
                          Eigen::Matrix3d& F_thw, Eigen::Matrix3d& Q_thth, Eigen::Matrix3d& Q_thw);
/// The full prediction of the filter (mean and covariance) over dt >= 0.
/// Inputs are read before outputs are written, so they may alias.
void PredictPose(const PoseEstimate& in, double dt, const Eigen::Matrix3d& q_a, const Eigen::Matrix3d& q_w,
                 PoseEstimate& out);
}  // namespace internal

}  // namespace tvcbf
