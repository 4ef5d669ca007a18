#pragma once
// Rigid poses and the small-rotation conventions used throughout tvcbf.
//
// Conventions (DEVELOPERS.md):
//  * positions in metres, world frame W;
//  * quaternions as [w, x, y, z];
//  * a pose derivative is a 6-vector [d/dp (3), d/dtheta (3)] where theta is a
//    small rotation applied in the world frame: R <- exp([dtheta]x) R.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace tvcbf {

using Vector6d = Eigen::Matrix<double, 6, 1>;

/// Pose X_WB of a body B in the world W: p_WB (origin of B) and R_WB.
struct Pose {
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_WB = Eigen::Matrix3d::Identity();

  Pose() = default;
  Pose(const Eigen::Vector3d& p, const Eigen::Matrix3d& R) : p_WB(p), R_WB(R) {}

  /// From a position and a quaternion [w, x, y, z]. The quaternion is
  /// normalised; a zero or non-finite quaternion throws std::invalid_argument.
  static Pose FromPositionQuaternion(const Eigen::Vector3d& p, const Eigen::Vector4d& wxyz);

  /// Applies a world-frame perturbation [dp; dtheta]: p <- p + dp,
  /// R <- exp([dtheta]x) R.
  Pose Perturbed(const Vector6d& delta) const;

  /// The point of body frame coordinates p_B expressed in the world.
  Eigen::Vector3d ToWorld(const Eigen::Vector3d& p_B) const { return p_WB + R_WB * p_B; }
};

/// Rotation matrix exp([w]x) (Rodrigues), exact for any |w|.
Eigen::Matrix3d ExpSO3(const Eigen::Vector3d& w);

}  // namespace tvcbf
