#include "tvcbf/query/robot_scaling.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "tvcbf/common/check.h"
#include "tvcbf/common/format.h"

namespace tvcbf {

RobotScalingData::RobotScalingData(const RobotModel& model, int num_obstacles)
    : num_obstacles(num_obstacles), J(Matrix6Xd::Zero(6, model.chain.nq())) {
  TVCBF_THROW_UNLESS(num_obstacles >= 0, "num_obstacles", "must be >= 0, got " + std::to_string(num_obstacles));
  pairs.resize(static_cast<size_t>(model.num_primitives()) * static_cast<size_t>(num_obstacles));
  for (int i = 0; i < model.num_primitives(); ++i) {
    for (int j = 0; j < num_obstacles; ++j) {
      RobotObstaclePair& p = pairs[static_cast<size_t>(i) * static_cast<size_t>(num_obstacles) + static_cast<size_t>(j)];
      p.primitive = i;
      p.obstacle = j;
      p.dalpha_dq = Eigen::VectorXd::Zero(model.chain.nq());
    }
  }
}

const RobotObstaclePair& RobotScalingData::pair(int primitive, int obstacle) const {
  const int num_primitives = num_obstacles > 0 ? static_cast<int>(pairs.size()) / num_obstacles : 0;
  TVCBF_THROW_UNLESS(primitive >= 0 && primitive < num_primitives, "primitive",
                     "must be in [0, " + std::to_string(num_primitives) + "), got " + std::to_string(primitive));
  TVCBF_THROW_UNLESS(obstacle >= 0 && obstacle < num_obstacles, "obstacle",
                     "must be in [0, " + std::to_string(num_obstacles) + "), got " + std::to_string(obstacle));
  return pairs[static_cast<size_t>(primitive) * static_cast<size_t>(num_obstacles) + static_cast<size_t>(obstacle)];
}

const RobotObstaclePair* RobotScalingData::closest() const {
  const RobotObstaclePair* best = nullptr;
  for (const RobotObstaclePair& p : pairs) {
    if (p.result.ok() && (best == nullptr || p.result.alpha < best->result.alpha)) best = &p;
  }
  return best;
}

void ScalingJointGradient(const RobotModel& model, const RobotData& data, int primitive, const Vector6d& grad_A,
                          Eigen::Ref<Matrix6Xd> J, Eigen::Ref<Eigen::VectorXd> dalpha_dq) {
  TVCBF_THROW_UNLESS(dalpha_dq.size() == model.chain.nq(), "dalpha_dq",
                     "must have size nq = " + std::to_string(model.chain.nq()) + ", got " +
                         std::to_string(dalpha_dq.size()));
  TVCBF_THROW_UNLESS(grad_A.allFinite(), "grad_A", "must be finite, got " + FormatVector(grad_A));
  PrimitiveJacobian(model, data, primitive, J);  // checks the index, J's size and the kinematics
  dalpha_dq.noalias() = J.transpose() * grad_A;
}

void ComputeRobotScalings(const RobotModel& model, const RobotData& data, const std::vector<Shape>& obstacles,
                          const std::vector<Pose>& X_WO, const RobotScalingSettings& settings, RobotScalingData& out) {
  TVCBF_THROW_UNLESS(std::isfinite(settings.beta), "beta", "must be finite, got " + FormatNumber(settings.beta));
  TVCBF_THROW_UNLESS(obstacles.size() == X_WO.size(), "X_WO",
                     "must have one pose per obstacle (" + std::to_string(obstacles.size()) + "), got " +
                         std::to_string(X_WO.size()));
  TVCBF_THROW_UNLESS(static_cast<int>(obstacles.size()) == out.num_obstacles, "obstacles",
                     "must number " + std::to_string(out.num_obstacles) + " (the RobotScalingData's), got " +
                         std::to_string(obstacles.size()));
  TVCBF_THROW_UNLESS(out.pairs.size() == static_cast<size_t>(model.num_primitives()) * obstacles.size() &&
                         out.J.cols() == model.chain.nq(),
                     "out", "was made for a different model (" + std::to_string(out.pairs.size()) + " pairs)");
  if (!data.has_primitive_poses) {
    throw std::logic_error("ComputeRobotScalings: no configuration yet; call ForwardKinematics(model, data, q) first");
  }
  TVCBF_THROW_UNLESS(data.X_WP.size() == static_cast<size_t>(model.num_primitives()), "data",
                     "was made for a different model");
  ScalingSettings s = settings.scaling;
  s.compute_gradients = true;
  const size_t m = obstacles.size();
  for (int i = 0; i < model.num_primitives(); ++i) {
    const bool any = m > 0;
    if (any) PrimitiveJacobian(model, data, i, out.J);
    for (size_t j = 0; j < m; ++j) {
      RobotObstaclePair& p = out.pairs[static_cast<size_t>(i) * m + j];
      p.result = ComputeScaling(model.shapes[static_cast<size_t>(i)], data.X_WP[static_cast<size_t>(i)], obstacles[j],
                                X_WO[j], s);
      p.h = p.result.alpha - settings.beta;
      if (p.result.ok()) {
        p.dalpha_dq.noalias() = out.J.transpose() * p.result.grad_A;
      } else {
        p.dalpha_dq.setZero();
      }
    }
  }
}

}  // namespace tvcbf
