#pragma once
// Prescribed obstacle motions for the simulation harness.
//
// Every motion gives the obstacle's true pose X_WO(t) and twist [v; w] at
// any t >= 0. Rotation is a constant world-frame angular velocity applied to
// the initial orientation: R(t) = exp([w t]x) R_0.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "tvcbf/geometry/pose.h"

#include "tvcbf/common/enum_names.h"

namespace tvcbf::sim {

enum class MotionType {
  kConstantVelocity,  ///< p(t) = p0 + v t
  kWaypoints,         ///< piecewise linear through (times[i], points[i]); holds the last point after the last time
  kSinusoid,          ///< p(t) = p0 + v t + A sin(2 pi f t + phase) (per axis)
};

inline constexpr EnumNames<MotionType, 3> kMotionTypeNames{{{MotionType::kConstantVelocity, "constant_velocity"}, {MotionType::kWaypoints, "waypoints"}, {MotionType::kSinusoid, "sinusoid"}}};
constexpr const auto& NamesOf(MotionType) { return kMotionTypeNames; }

struct Motion {
  MotionType type = MotionType::kConstantVelocity;
  Eigen::Vector3d p0 = Eigen::Vector3d::Zero();
  Eigen::Vector4d q0 = Eigen::Vector4d(1, 0, 0, 0);  ///< initial orientation [w, x, y, z]
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();  ///< world frame, rad/s
  std::vector<double> times;                                   ///< kWaypoints: strictly increasing, times[0] = 0
  std::vector<Eigen::Vector3d> points;                         ///< kWaypoints: one per time
  Eigen::Vector3d amplitude = Eigen::Vector3d::Zero();         ///< kSinusoid (m)
  double frequency = 0;                                        ///< kSinusoid (Hz)
  double phase = 0;                                            ///< kSinusoid (rad)
};

/// Throws std::invalid_argument naming `where`.field and the value.
void Validate(const Motion& motion, const std::string& where);

/// True when the motion never moves its obstacle (scenario `type: static`,
/// or any type whose position and orientation stay put): no angular velocity,
/// and no velocity (constant velocity), one point (waypoints) or no
/// amplitude or frequency (sinusoid). The one definition of the static flag
/// in geometry.json, the figures and the examples.
bool IsStatic(const Motion& motion);

struct MotionState {
  Pose X_WO;
  Eigen::Vector3d v_WO = Eigen::Vector3d::Zero();
  Eigen::Vector3d w_WO = Eigen::Vector3d::Zero();
};

MotionState Evaluate(const Motion& motion, double t);

}  // namespace tvcbf::sim
