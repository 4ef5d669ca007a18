#pragma once
// The inputs of the barrier and the safety filter from what a control loop
// has: an ObstacleState from either estimator's estimate (its mean, twist and
// covariances, so that k > 0 sees them) and the primitive states of a planar
// robot (a body translating in the plane with inputs u = (v_x, v_y)).
//
// Allocation: ObstacleStateFrom allocates nothing; PlanarRobotStates sizes
// `states` on the first call (setup) and allocates nothing after it.

#include <vector>

#include <Eigen/Core>

#include "tvcbf/barrier/barrier.h"
#include "tvcbf/estimation/cv_kalman.h"
#include "tvcbf/estimation/pose_ekf.h"

namespace tvcbf {

/// From a constant-velocity Kalman estimate (position and velocity only):
/// X_WO = (mean position, R_WO), v_WO = mean velocity, Sigma_p = its position
/// covariance, w_WO as given (the filter estimates no orientation: pass the
/// known or assumed one). With fd_dt > 0, X_WO_next is the pose advanced by
/// fd_dt at the constant twist (for DhDtMode::kFiniteDifference).
ObstacleState ObstacleStateFrom(const CvKalmanEstimate& estimate,
                                const Eigen::Matrix3d& R_WO = Eigen::Matrix3d::Identity(),
                                const Eigen::Vector3d& w_WO = Eigen::Vector3d::Zero(), double fd_dt = 0);

/// From a pose EKF estimate: the mean pose and twist, the position covariance,
/// the orientation covariance and the position-orientation cross covariance
/// (world-frame dtheta, used by the pose danger modes). fd_dt as above.
ObstacleState ObstacleStateFrom(const PoseEstimate& estimate, double fd_dt = 0);

/// The primitive states of a planar robot: primitive i rigidly attached to
/// the body at `offsets[i]` (world-aligned, the body does not rotate), the
/// body at p_WB with velocity v_WB (z = 0 for a planar robot). Pose
/// (p_WB + offsets[i], identity), origin velocity v_WB and the 6 x 2 Jacobian
/// [v; w] = J u with J = [e_x e_y; 0] (u = (v_x, v_y)). `states` is resized to
/// offsets.size() (the allocation happens once). Throws InputError naming
/// offsets[i] when it is not finite (configuration); a non-finite p_WB or
/// v_WB is copied into the states as it is, so that SafetyFilter::Step
/// reports it (FilterStatus::kInvalidInput with the fallback command), as
/// for any non-finite state in the control loop.
void PlanarRobotStates(const std::vector<Eigen::Vector3d>& offsets, const Eigen::Vector3d& p_WB,
                       const Eigen::Vector3d& v_WB, std::vector<RobotPrimitiveState>& states);

}  // namespace tvcbf
