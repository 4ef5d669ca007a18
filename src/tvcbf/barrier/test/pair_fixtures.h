#pragma once
// Shared set-ups of the barrier tests: poses at a point, the obstacle's twist
// step, and a random robot primitive / moving obstacle pair.
#include <Eigen/Core>

#include "tvcbf/barrier/barrier.h"
#include "test_shapes.h"

namespace tvcbf::testing {

inline Pose At(double x, double y, double z) { return Pose(Eigen::Vector3d(x, y, z), Eigen::Matrix3d::Identity()); }

/// The obstacle's estimated twist over time dt, [v dt; w dt].
inline Vector6d TwistStep(const ObstacleState& os, double dt) {
  Vector6d step;
  step << os.v_WO * dt, os.w_WO * dt;
  return step;
}

/// A robot primitive near the origin at rest and an obstacle near `centre`,
/// both randomly oriented, the obstacle moving with Gaussian v (std 1) and w
/// (std w_std).
struct MovingPair {
  PrimitiveState robot;
  ObstacleState obstacle;
};
inline MovingPair RandomMovingPair(PoseSampler& rng, const Eigen::Vector3d& centre, double w_std) {
  MovingPair p;
  p.robot = PrimitiveState{rng.Random(Eigen::Vector3d::Zero(), 0.3), Eigen::Vector3d::Zero()};
  p.obstacle.X_WO = rng.Random(centre, 0.3);
  p.obstacle.v_WO = rng.Gaussian3(1.0);
  p.obstacle.w_WO = rng.Gaussian3(w_std);
  return p;
}

}  // namespace tvcbf::testing
