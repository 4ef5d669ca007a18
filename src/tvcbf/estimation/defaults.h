#pragma once
// The estimators' default tuning, defined once: CvKalmanSettings and
// PoseEkfSettings start from these, the scenario loader's `estimator:` and
// `sensor:` keys default to them, and the Python settings take them as
// their keyword defaults (docs/estimation.md, "Defaults", has the table).

namespace tvcbf::estimation_defaults {

/// Standard deviation of a position measurement (m): R = sigma^2 I.
inline constexpr double kPositionMeasurementStd = 0.05;
/// Standard deviation of an orientation measurement (rad, world-frame small rotation).
inline constexpr double kRotationMeasurementStd = 0.05;
/// Spectral density of the white-noise acceleration, per axis (m^2/s^3).
inline constexpr double kProcessNoise = 0.1;
/// Spectral density of the white-noise angular acceleration, per axis (rad^2/s^3).
inline constexpr double kAngularProcessNoise = 0.1;
/// Standard deviation of the initial velocity about the given one (m/s).
inline constexpr double kInitialVelocityStd = 5.0;
/// Standard deviation of the initial angular velocity (rad/s).
inline constexpr double kInitialAngularVelocityStd = 2.0;

}  // namespace tvcbf::estimation_defaults
