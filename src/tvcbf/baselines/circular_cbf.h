#pragma once
// The circular-CBF baseline of the paper's CBF comparison (docs/baselines.md):
// each obstacle covered by circles of radius R_c at fixed points of its frame,
// the robot a circle of radius R_r, one time-varying CBF per circle
//
//   h_c = |p_c - p_r|^2 - (R_r + R_c)^2,
//   dh_c/dp_r = -2 (p_c - p_r),   dh_c/dt = 2 (p_c - p_r)^T v_c,
//
// (v_c the circle centre's velocity from the obstacle's estimated twist) in
// the same CBF-QP as the TVCBF filter (input bounds, slack relaxation,
// fallback). Allocation-free per Step.

#include <vector>

#include <Eigen/Core>

#include "tvcbf/barrier/barrier.h"
#include "tvcbf/filter/cbf_qp.h"

namespace tvcbf::baselines {

struct CircleSet {
  double radius = 0.5;                   ///< R_c
  std::vector<Eigen::Vector3d> centres;  ///< in the obstacle frame
};

class CircularCbf {
 public:
  /// robot_radius: R_r; gamma: class-K gain; one CircleSet per obstacle.
  CircularCbf(const CbfQpSettings& qp, double robot_radius, double gamma, std::vector<CircleSet> obstacles);

  /// p_r: robot centre; obstacles: one estimate per obstacle (pose, twist).
  FilterStatus Step(const Eigen::Vector3d& p_r, const std::vector<ObstacleState>& obstacles,
                    const Eigen::VectorXd& u_ref);

  const Eigen::VectorXd& u() const { return qp_.u(); }
  const CbfQp& qp() const { return qp_; }
  /// h per circle (obstacle major), as used in the last Step.
  const Eigen::VectorXd& h() const { return h_; }
  int num_circles() const { return static_cast<int>(h_.size()); }

 private:
  double robot_radius_, gamma_;
  std::vector<CircleSet> obstacles_;
  CbfQp qp_;
  Eigen::MatrixXd C_;
  Eigen::VectorXd l_, h_;
};

}  // namespace tvcbf::baselines
