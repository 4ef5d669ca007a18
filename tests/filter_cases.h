#pragma once
// Two fixed safety-filter workloads shared by the allocation test and the
// benchmark: the paper's moving rectangle (one sphere vs one box, 2 inputs,
// with the estimator) and an arm-sized case (7 primitives x 2 boxes, 7 inputs,
// optionally with self-collision rows).

#include <cmath>
#include <limits>
#include <random>
#include <utility>
#include <vector>

#include "tvcbf/estimation/cv_kalman.h"
#include "tvcbf/filter/safety_filter.h"

namespace tvcbf::testing {

struct FilterCase {
  SafetyFilter filter;
  std::vector<RobotPrimitiveState> robot;
  std::vector<ObstacleState> obstacles;
  std::vector<CvKalmanFilter> estimators;
  Eigen::VectorXd u_ref;
  std::vector<Eigen::Vector3d> true_position, true_velocity;
  double t = 0, dt = 0.01;
  std::mt19937 rng{1};
  std::normal_distribution<double> noise{0.0, 1.0};
  double noise_std = 0.05;

  // One tick: measure (noisy), update each estimator, predict one step ahead
  // for psi and its covariance, run the filter.
  const FilterOutput& Tick() {
    t += dt;
    for (size_t j = 0; j < obstacles.size(); ++j) {
      true_position[j] += dt * true_velocity[j];
      const Eigen::Vector3d z = true_position[j] + noise_std * Eigen::Vector3d(noise(rng), noise(rng), 0);
      CvKalmanFilter& kf = estimators[j];
      if (!kf.initialized()) {
        kf.Initialize(t, z);
      } else {
        kf.Update(t, z);
      }
      const auto pred = kf.PredictAt(t + dt);
      const CvKalmanEstimate& e = pred ? *pred : kf.estimate();
      obstacles[j].X_WO.translation() = e.position();
      obstacles[j].v_WO = e.velocity();
      obstacles[j].Sigma_p = e.position_covariance();
    }
    const FilterOutput& out = filter.Step(robot, obstacles, u_ref);
    // Move every primitive by its twist J u over the tick (the plant).
    for (RobotPrimitiveState& r : robot) {
      Vector6d twist = r.J * out.u;
      r.state.v_WR = twist.head<3>();
      r.state.X_WR = r.state.X_WR.Perturbed(dt * twist);
    }
    return out;
  }
};

inline CvKalmanSettings PlanarKalman(double noise_std) {
  CvKalmanSettings s;
  s.measurement_covariance = noise_std * noise_std * Eigen::Matrix3d::Identity();
  s.measurement_covariance(2, 2) = 1e-6;  // planar: z is known
  s.process_noise_density = 0.1 * Eigen::Matrix3d::Identity();
  return s;
}

inline FilterCase RectangleCase(RelaxationMode relaxation, EscapeMode escape = EscapeMode::kNone) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  (void)kInf;
  SafetyFilterConfig c;
  c.relaxation = relaxation;
  c.escape.mode = escape;
  c.num_inputs = 2;
  c.u_min = Eigen::Vector2d(-1, -1);
  c.u_max = Eigen::Vector2d(1, 1);
  ObstacleModel box;
  box.shapes = {Shape::Box({3, 0.4, 2})};
  box.params = BarrierParams{};
  box.params->k = 1;  // the paper's rectangle: k = 1, b = 1
  box.params->b = 1;
  FilterCase fc{SafetyFilter(c, {Shape::Sphere(0.5)}, {box}), {}, {}, {}, Eigen::Vector2d(2, 0), {}, {}};
  RobotPrimitiveState r;
  r.state.X_WR = Pose(Eigen::Vector3d(-5.0, -0.5, 0), Eigen::Matrix3d::Identity());  // the paper's start
  r.J = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, 2);
  r.J(0, 0) = 1;
  r.J(1, 1) = 1;
  fc.robot = {r};
  fc.obstacles.resize(1);
  fc.estimators = {CvKalmanFilter(PlanarKalman(0.05))};
  fc.true_position = {Eigen::Vector3d(5.0, 0, 0)};
  fc.true_velocity = {Eigen::Vector3d(-4, 0, 0)};
  return fc;
}

inline FilterCase RectangleCase() { return RectangleCase(RelaxationMode::kHardBounds); }

inline FilterCase ArmSizedCase(std::vector<SelfCollisionPair> self_pairs = {}) {
  SafetyFilterConfig c;
  c.self_pairs = std::move(self_pairs);
  c.num_inputs = 7;
  c.u_min = -Eigen::VectorXd::Constant(7, 1.5);
  c.u_max = Eigen::VectorXd::Constant(7, 1.5);
  ObstacleModel a, b;
  a.shapes = {Shape::Box({0.23, 0.25, 0.21})};
  b.shapes = {Shape::Box({0.23, 0.25, 0.21})};
  c.params.k = 3;  // the paper's two-box case: k = 3, b = 1 (global)
  c.params.b = 1;
  std::vector<Shape> prims = {Shape::Capsule(0.09, 0.15), Shape::Capsule(0.09, 0.12), Shape::Capsule(0.09, 0.10),
                              Shape::Capsule(0.055, 0.14), Shape::Capsule(0.08, 0.06), Shape::Capsule(0.07, 0.14),
                              Shape::Sphere(0.12)};
  FilterCase fc{SafetyFilter(c, prims, {a, b}), {}, {}, {}, Eigen::VectorXd::Constant(7, 0.3), {}, {}};
  std::mt19937 rng(3);
  std::normal_distribution<double> n;
  for (int i = 0; i < 7; ++i) {
    RobotPrimitiveState r;
    const Eigen::Vector4d q(n(rng), n(rng), n(rng), n(rng));
    r.state.X_WR = Pose::FromPositionQuaternion(Eigen::Vector3d(0.3, 0.05 * i, 0.3 + 0.1 * i), q);
    r.J = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, 7);
    for (int k = 0; k <= i; ++k) r.J.col(k) << 0.3 * n(rng), 0.3 * n(rng), 0.3 * n(rng), n(rng), n(rng), n(rng);
    fc.robot.push_back(r);
  }
  fc.obstacles.resize(2);
  for (auto& o : fc.obstacles) o.X_WO = Pose(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity());
  CvKalmanSettings ks;
  ks.measurement_covariance = 0.002 * 0.002 * Eigen::Matrix3d::Identity();
  fc.estimators = {CvKalmanFilter(ks), CvKalmanFilter(ks)};
  fc.noise_std = 0.002;
  fc.true_position = {Eigen::Vector3d(1.0, -0.6, -0.3), Eigen::Vector3d(1.0, 0.6, -0.3)};
  fc.true_velocity = {Eigen::Vector3d(-0.2, 0.2, 0.3), Eigen::Vector3d(-0.2, -0.2, 0.3)};
  return fc;
}

/// A pinch (docs/safety.md, "Pinches"): `num` spheres of radius 0.6 spread
/// evenly over 270 degrees around the planar robot (a sphere of 0.4 m at the
/// origin, U = [-2, 2]^2), converging at 3 m/s, Kalman-estimated; the
/// one-step QP becomes infeasible about 0.4 s in. escape: the filter's
/// SafetyFilterConfig::escape.mode.
inline FilterCase PinchCase(EscapeMode escape, int num = 3) {
  SafetyFilterConfig c;
  c.num_inputs = 2;
  c.u_min = Eigen::Vector2d(-2, -2);
  c.u_max = Eigen::Vector2d(2, 2);
  c.escape.mode = escape;
  std::vector<ObstacleModel> obs(static_cast<size_t>(num));
  for (auto& o : obs) o.shapes = {Shape::Sphere(0.6)};
  FilterCase fc{SafetyFilter(c, {Shape::Sphere(0.4)}, obs), {}, {}, {}, Eigen::Vector2d(0.5, 0), {}, {}};
  RobotPrimitiveState r;
  r.J = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, 2);
  r.J(0, 0) = 1;
  r.J(1, 1) = 1;
  fc.robot = {r};
  fc.obstacles.resize(static_cast<size_t>(num));
  for (int j = 0; j < num; ++j) {
    const double a = num == 1 ? 0.0 : 1.5 * 3.14159265358979323846 * j / (num - 1);
    const Eigen::Vector3d d(std::cos(a), std::sin(a), 0);
    fc.estimators.emplace_back(PlanarKalman(0.05));
    fc.true_position.push_back(4.0 * d);
    fc.true_velocity.push_back(-3.0 * d);
  }
  return fc;
}

}  // namespace tvcbf::testing
