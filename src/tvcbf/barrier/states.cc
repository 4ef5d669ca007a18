#include "tvcbf/barrier/states.h"

#include <cmath>
#include <string>

#include "tvcbf/common/check.h"
#include "tvcbf/common/format.h"
#include "tvcbf/geometry/pose.h"

namespace tvcbf {
namespace {

void FillNext(double fd_dt, ObstacleState& o) {
  TVCBF_THROW_UNLESS(std::isfinite(fd_dt) && fd_dt >= 0, "fd_dt", "must be finite and >= 0, got " + FormatNumber(fd_dt));
  o.fd_dt = fd_dt;
  o.X_WO_next = fd_dt > 0 ? Pose(o.X_WO.translation() + fd_dt * o.v_WO, ExpSO3(fd_dt * o.w_WO) * o.X_WO.rotation())
                          : o.X_WO;
}

}  // namespace

ObstacleState ObstacleStateFrom(const CvKalmanEstimate& estimate, const Eigen::Matrix3d& R_WO,
                                const Eigen::Vector3d& w_WO, double fd_dt) {
  TVCBF_THROW_UNLESS(estimate.mean.allFinite() && estimate.covariance.allFinite(), "estimate",
                     "must be finite, got mean " + FormatVector(estimate.mean));
  TVCBF_THROW_UNLESS(w_WO.allFinite(), "w_WO", "must be finite, got " + FormatVector(w_WO));
  ObstacleState o;
  o.X_WO = Pose(estimate.position(), R_WO);
  RequireRigid(o.X_WO, "R_WO");
  o.v_WO = estimate.velocity();
  o.w_WO = w_WO;
  o.Sigma_p = estimate.position_covariance();
  FillNext(fd_dt, o);
  return o;
}

ObstacleState ObstacleStateFrom(const PoseEstimate& estimate, double fd_dt) {
  TVCBF_THROW_UNLESS(estimate.position.allFinite() && estimate.velocity.allFinite() &&
                         estimate.angular_velocity.allFinite() && estimate.quaternion.allFinite() &&
                         estimate.covariance.allFinite(),
                     "estimate", "must be finite, got position " + FormatVector(estimate.position));
  ObstacleState o;
  o.X_WO = estimate.pose();
  o.v_WO = estimate.velocity;
  o.w_WO = estimate.angular_velocity;
  o.Sigma_p = estimate.position_covariance();
  o.Sigma_theta = estimate.rotation_covariance();
  o.Sigma_ptheta = estimate.covariance.block<3, 3>(0, 6);
  FillNext(fd_dt, o);
  return o;
}

void PlanarRobotStates(const std::vector<Eigen::Vector3d>& offsets, const Eigen::Vector3d& p_WB,
                       const Eigen::Vector3d& v_WB, std::vector<RobotPrimitiveState>& states) {
  // p_WB and v_WB go through as they are: a non-finite robot state is a
  // numerical failure of the loop, which SafetyFilter::Step reports
  // (invalid_input, the fallback command) rather than an exception here.
  if (states.size() != offsets.size()) states.resize(offsets.size());
  for (size_t i = 0; i < offsets.size(); ++i) {
    TVCBF_THROW_UNLESS(offsets[i].allFinite(), "offsets[" + std::to_string(i) + "]",
                       "must be finite, got " + FormatVector(offsets[i]));
    RobotPrimitiveState& r = states[i];
    if (r.J.cols() != 2) r.J.resize(6, 2);
    r.J.setZero();
    r.J(0, 0) = 1;
    r.J(1, 1) = 1;
    r.state.X_WR.translation() = p_WB + offsets[i];
    r.state.X_WR.rotation().setIdentity();
    r.state.v_WR = v_WB;
  }
}

}  // namespace tvcbf
