#pragma once
// alpha* between a robot's collision primitives and obstacles, with its
// derivative with respect to the joints: the chain rule the safety filter
// uses, as a query (in the spirit of Pinocchio's computeDistances).
//
// Chain rule. For robot primitive A with world pose X_WA(q) and world-aligned
// geometric Jacobian J_A = [J_v; J_w] (PrimitiveJacobian: [v; w] = J_A qdot),
// and alpha*'s pose gradient grad_A = [d/dp (3), d/dtheta (3)] (world-frame
// small rotations, ScalingResult::grad_A):
//
//   d alpha*/dq = grad_A^T J_A = grad_p^T J_v + grad_theta^T J_w      (1 x nq)
//
// and d alpha*/dt along a motion = d alpha*/dq qdot + grad_B . [v_WO; w_WO]
// (grad_B: the obstacle's pose gradient). h = alpha* - beta is the barrier
// without the noise (psi_D) and actuation (s_a) terms of the filter.
//
// Preconditions: ForwardKinematics(model, data, q) on `data` (else
// std::logic_error); the data and the query data made for `model`.
// Allocation: RobotScalingData is sized once; ScalingJointGradient and
// ComputeRobotScalings allocate nothing.

#include <vector>

#include <Eigen/Core>

#include "tvcbf/collision/scaling.h"
#include "tvcbf/geometry/pose.h"
#include "tvcbf/geometry/shape.h"
#include "tvcbf/kinematics/serial_chain.h"

namespace tvcbf {

struct RobotScalingSettings {
  ScalingSettings scaling;  ///< compute_gradients is forced on
  double beta = 1.03;       ///< h = alpha* - beta (the paper's beta), finite
};

/// One robot primitive x obstacle pair.
struct RobotObstaclePair {
  int primitive = -1;  ///< index in the RobotModel
  int obstacle = -1;   ///< index in the obstacle list
  /// alpha*, status, witness point, grad_A (d alpha*/d X_WA) and grad_B
  /// (d alpha*/d X_WO, the obstacle's pose).
  ScalingResult result;
  double h = 0;               ///< alpha* - beta
  Eigen::VectorXd dalpha_dq;  ///< (nq) grad_A^T J_A; zero unless result.ok()
};

/// The results of ComputeRobotScalings (made for one model and a number of
/// obstacles): pairs[i * num_obstacles + j] is primitive i x obstacle j.
struct RobotScalingData {
  RobotScalingData(const RobotModel& model, int num_obstacles);

  int num_obstacles = 0;
  std::vector<RobotObstaclePair> pairs;
  Matrix6Xd J;  ///< workspace: a primitive's Jacobian

  const RobotObstaclePair& pair(int primitive, int obstacle) const;
  /// The pair with the smallest alpha* among the solved ones (nullptr if none).
  const RobotObstaclePair* closest() const;
};

/// d alpha*/dq = grad_A^T J_A for robot primitive `primitive` at the
/// configuration of the last ForwardKinematics. J (6 x nq) is a workspace
/// (left holding J_A); dalpha_dq has size nq.
void ScalingJointGradient(const RobotModel& model, const RobotData& data, int primitive, const Vector6d& grad_A,
                          Eigen::Ref<Matrix6Xd> J, Eigen::Ref<Eigen::VectorXd> dalpha_dq);

/// alpha*, h and the derivatives of every robot primitive x obstacle pair,
/// obstacles[j] at X_WO[j] (sizes equal to out.num_obstacles).
void ComputeRobotScalings(const RobotModel& model, const RobotData& data, const std::vector<Shape>& obstacles,
                          const std::vector<Pose>& X_WO, const RobotScalingSettings& settings, RobotScalingData& out);

}  // namespace tvcbf
