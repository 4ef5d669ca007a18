#include "tvcbf/baselines/circular_cbf.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include "tvcbf/common/check.h"
#include "tvcbf/common/format.h"

namespace tvcbf::baselines {
namespace {

int CountCircles(const std::vector<CircleSet>& sets) {
  int n = 0;
  for (const CircleSet& s : sets) n += static_cast<int>(s.centres.size());
  return n;
}

}  // namespace

CircularCbf::CircularCbf(const CbfQpSettings& qp, double robot_radius, double gamma, std::vector<CircleSet> obstacles)
    : robot_radius_(robot_radius),
      gamma_(gamma),
      obstacles_(std::move(obstacles)),
      qp_(static_cast<int>(qp.u_min.size()), CountCircles(obstacles_), qp, "circular_cbf") {
  TVCBF_THROW_UNLESS(std::isfinite(robot_radius) && robot_radius > 0, "circular_cbf.robot_radius",
                     "must be finite and > 0, got " + FormatNumber(robot_radius));
  TVCBF_THROW_UNLESS(std::isfinite(gamma) && gamma > 0, "circular_cbf.gamma", "must be finite and > 0, got " + FormatNumber(gamma));
  for (size_t j = 0; j < obstacles_.size(); ++j) {
    const std::string where = "circular_cbf.circles[" + std::to_string(j) + "]";
    const double r = obstacles_[j].radius;
    TVCBF_THROW_UNLESS(std::isfinite(r) && r > 0, where + ".radius", "must be finite and > 0, got " + FormatNumber(r));
    for (const auto& c : obstacles_[j].centres) TVCBF_THROW_UNLESS(c.allFinite(), where + ".centres", "must be finite");
  }
  const int m = CountCircles(obstacles_);
  C_ = Eigen::MatrixXd::Zero(m, qp_.num_inputs());
  l_.resize(m);
  h_ = Eigen::VectorXd::Zero(m);
}

FilterStatus CircularCbf::Step(const Eigen::Vector3d& p_r, const std::vector<ObstacleState>& obstacles,
                               const Eigen::VectorXd& u_ref) {
  if (obstacles.size() != obstacles_.size() || !p_r.allFinite()) {
    qp_.SetFallback(FilterStatus::kInvalidInput);
    return qp_.status();
  }
  const int n = qp_.num_inputs();
  int k = 0;
  for (size_t j = 0; j < obstacles_.size(); ++j) {
    const ObstacleState& o = obstacles[j];
    const double R = robot_radius_ + obstacles_[j].radius;
    for (const Eigen::Vector3d& c_O : obstacles_[j].centres) {
      const Eigen::Vector3d r = o.X_WO.rotation() * c_O;
      const Eigen::Vector3d p_c = o.X_WO.translation() + r;
      const Eigen::Vector3d v_c = o.v_WO + o.w_WO.cross(r);
      const Eigen::Vector3d d = p_c - p_r;
      h_[k] = d.squaredNorm() - R * R;
      // dh/dp_r u + dh/dt >= -gamma h, with the robot's velocity [u_x, u_y, 0, ...].
      C_.row(k).setZero();
      for (int i = 0; i < std::min(n, 3); ++i) C_(k, i) = -2 * d[i];
      l_[k] = -gamma_ * h_[k] - 2 * d.dot(v_c);
      ++k;
    }
  }
  return qp_.Solve(u_ref, C_, l_);
}

}  // namespace tvcbf::baselines
