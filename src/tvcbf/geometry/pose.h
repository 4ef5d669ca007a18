#pragma once
// Rigid poses and the small-rotation conventions used throughout tvcbf.
//
// Conventions (docs/architecture.md):
//  * positions in metres, world frame W;
//  * quaternions as [w, x, y, z];
//  * a pose derivative is a 6-vector [d/dp (3), d/dtheta (3)] where theta is a
//    small rotation applied in the world frame: R <- exp([dtheta]x) R.

#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace tvcbf {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

/// A rigid transform X_AB: the pose of frame B in frame A, its translation
/// p_AB (the origin of B in A) and rotation R_AB. The frames are named by the
/// variables, never by the type: X_WB is a body in the world, X_OP a
/// primitive in its obstacle's frame, and X_WP = X_WO * X_OP composes them.
class Pose {
 public:
  Pose() = default;
  Pose(const Eigen::Vector3d& p_AB, const Eigen::Matrix3d& R_AB) : p_(p_AB), R_(R_AB) {}

  /// From a position and a quaternion [w, x, y, z]. The quaternion is
  /// normalised; a zero or non-finite quaternion throws std::invalid_argument.
  static Pose FromPositionQuaternion(const Eigen::Vector3d& p, const Eigen::Vector4d& wxyz);

  const Eigen::Vector3d& translation() const { return p_; }
  Eigen::Vector3d& translation() { return p_; }
  const Eigen::Matrix3d& rotation() const { return R_; }
  Eigen::Matrix3d& rotation() { return R_; }

  /// X_AC = X_AB * X_BC.
  Pose operator*(const Pose& X_BC) const { return Pose(p_ + R_ * X_BC.p_, R_ * X_BC.R_); }
  /// p_AQ = X_AB * p_BQ: a point given in B, expressed in A.
  Eigen::Vector3d operator*(const Eigen::Vector3d& p_BQ) const { return p_ + R_ * p_BQ; }
  /// X_BA (R_AB must be a rotation).
  Pose inverse() const { return Pose(-(R_.transpose() * p_), R_.transpose()); }

  /// Applies a perturbation [dp; dtheta] in frame A: p <- p + dp,
  /// R <- exp([dtheta]x) R.
  Pose Perturbed(const Vector6d& delta) const;

  /// The point of body-frame coordinates p_B expressed in A (= *this * p_B).
  Eigen::Vector3d ToWorld(const Eigen::Vector3d& p_B) const { return p_ + R_ * p_B; }

 private:
  Eigen::Vector3d p_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_ = Eigen::Matrix3d::Identity();
};

/// Rotation matrix exp([w]x) (Rodrigues), exact for any |w|.
Eigen::Matrix3d ExpSO3(const Eigen::Vector3d& w);

/// Throws InputError("<what> must be finite" / "<what> must be a rotation
/// (orthonormal, determinant +1), got an error of e") unless X is rigid:
/// finite, with |R^T R - I| < 1e-9 entrywise and det R > 0.
void RequireRigid(const Pose& X, const std::string& what);

}  // namespace tvcbf
