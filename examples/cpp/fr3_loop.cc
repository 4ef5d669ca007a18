// fr3_loop: the FR3 arm (models/fr3/collision.yaml: URDF chain + six capsules
// and a hand sphere) under joint-velocity control, a board coming down onto
// the wrist, in a hand-written loop: pose EKF on the board's measured pose,
// forward kinematics and primitive Jacobians, PD reference towards qbar, the
// joint-velocity and joint-position limits as input bounds, and the TVCBF-QP
// over every primitive x board pair (k = 3 on the EKF's covariance); the
// ground truth alpha* of every primitive x the board at its true pose from the
// all-pairs query (ComputeRobotScalings). The plant is an ideal integrator
// q += dt u.
// Usage: example_fr3_loop [ROBOT_FILE]   (default: the source tree's FR3)
// The Python twin is examples/python/fr3_loop.py (same output).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <numbers>
#include <string>

#include "tvcbf/estimation/pose_ekf.h"
#include "tvcbf/filter/safety_filter.h"
#include "tvcbf/kinematics/serial_chain.h"
#include "tvcbf/io/robot_file.h"
#include "tvcbf/query/robot_scaling.h"

#ifndef TVCBF_SOURCE_DIR
#define TVCBF_SOURCE_DIR "."
#endif

int main(int argc, char** argv) {
  using namespace tvcbf;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const double pi = std::numbers::pi;
  const std::string file = argc > 1 ? argv[1] : TVCBF_SOURCE_DIR "/models/fr3/collision.yaml";
  const RobotModel model = io::LoadRobotFile(file);
  RobotData data(model);
  const int n = model.chain.nq(), P = model.num_primitives();

  Eigen::VectorXd qbar(n);
  qbar << 0, -pi / 4, 0, -3 * pi / 4, 0, pi / 2, pi / 4;
  ForwardKinematics(model, data, qbar);
  const Eigen::Vector3d hand0 = data.X_WP[P - 1].translation();
  std::printf("FR3: %d joints, %d primitives; %s at qbar: (%.4f, %.4f, %.4f)\n", n, P,
              model.attachments[P - 1].name.c_str(), hand0.x(), hand0.y(), hand0.z());

  // The board: horizontal, x = 0.35, coming down from z = 1.4 at 0.6 m/s onto
  // the wrist and stopping at z = 0.75 (as scenarios/fr3_board_top.yaml).
  const Shape board = Shape::Box({0.9, 0.6, 0.02});
  const Eigen::Vector4d board_q(1, 0, 0, 0);

  PoseEkfSettings ekf_settings;
  ekf_settings.position_measurement_covariance = 1e-6 * Eigen::Matrix3d::Identity();
  ekf_settings.rotation_measurement_covariance = 1e-4 * Eigen::Matrix3d::Identity();
  ekf_settings.acceleration_noise_density = 2.0 * Eigen::Matrix3d::Identity();
  ekf_settings.angular_acceleration_noise_density = 0.5 * Eigen::Matrix3d::Identity();
  PoseEkf ekf(ekf_settings);

  SafetyFilterConfig config;
  config.num_inputs = n;
  config.params.gamma = 1.0;
  config.params.beta = 1.03;
  config.params.k = 3.0;  // noise-aware pose on the EKF's position covariance
  config.u_min = -model.chain.VelocityLimits();
  config.u_max = model.chain.VelocityLimits();
  ObstacleModel board_model;
  board_model.shapes = {board};
  SafetyFilter filter(config, model.shapes, {board_model});

  const double dt = 0.01, kp = 2.0, kd = 0.1, g = 5.0;
  const Eigen::VectorXd q_min = model.chain.PositionLowerLimits(), q_max = model.chain.PositionUpperLimits();
  const Eigen::VectorXd v_max = model.chain.VelocityLimits();
  Eigen::VectorXd q = qbar, qdot = Eigen::VectorXd::Zero(n), lb(n), ub(n);
  std::vector<RobotPrimitiveState> robot(P);
  for (auto& r : robot) r.J = Matrix6Xd::Zero(6, n);
  std::vector<ObstacleState> obstacles(1);
  const std::vector<Shape> board_shapes = {board};
  std::vector<Pose> X_true(1);
  RobotScalingData truth(model, 1);
  std::map<std::string, int> counts;
  double min_h = kInf, min_alpha_true = kInf, max_dev = 0;
  int min_h_primitive = -1;
  const int ticks = 200;
  for (int tick = 0; tick < ticks; ++tick) {
    const double t = tick * dt;
    // Motion capture (exact here) -> EKF -> the estimate one period ahead.
    const Eigen::Vector3d board_p(0.35, 0, std::max(0.75, 1.4 - 0.6 * t));
    ekf.Update(t, board_p, board_q);
    const PoseEstimate e = *ekf.PredictAt(t + dt);
    obstacles[0].X_WO = e.pose();
    obstacles[0].v_WO = e.velocity;
    obstacles[0].w_WO = e.angular_velocity;
    obstacles[0].Sigma_p = e.position_covariance();
    // Kinematics of every primitive.
    ForwardKinematics(model, data, q);
    for (int i = 0; i < P; ++i) {
      PrimitiveJacobian(model, data, i, robot[i].J);
      robot[i].state.X_WR = data.X_WP[i];
      robot[i].state.v_WR = robot[i].J.topRows<3>() * qdot;
    }
    // Ground truth: every primitive x the board at its true pose in one call (the all-pairs query).
    X_true[0] = Pose(board_p, Eigen::Matrix3d::Identity());
    ComputeRobotScalings(model, data, board_shapes, X_true, RobotScalingSettings{}, truth);
    for (const RobotObstaclePair& p : truth.pairs) min_alpha_true = std::min(min_alpha_true, p.result.alpha);
    // PD reference and input bounds (velocity limits, position limits as g (q_lim - q)).
    const Eigen::VectorXd u_ref = kp * (qbar - q) - kd * qdot;
    for (int j = 0; j < n; ++j) {
      lb[j] = std::max(-v_max[j], g * (q_min[j] - q[j]));
      ub[j] = std::min(v_max[j], g * (q_max[j] - q[j]));
    }
    const FilterOutput& out = filter.Step(robot, obstacles, u_ref, lb, ub);
    ++counts[std::string(FilterStatusName(out.status))];
    for (int i = 0; i < P; ++i) {
      if (out.pairs[i].h < min_h) {
        min_h = out.pairs[i].h;
        min_h_primitive = i;
      }
    }
    qdot = out.u;
    q += dt * qdot;
    max_dev = std::max(max_dev, (q - qbar).cwiseAbs().maxCoeff());
  }
  ForwardKinematics(model, data, q);
  const Eigen::Vector3d hand = data.X_WP[P - 1].translation();
  std::printf("board from z = 1.40 m down to 0.75 m at 0.60 m/s, %d ticks of %.0f ms\n", ticks, 1e3 * dt);
  std::printf("TVCBF: min h %.4f (%s), min alpha* at the true pose %.4f (%s), max |q - qbar| %.4f rad\n", min_h,
              model.attachments[min_h_primitive].name.c_str(), min_alpha_true,
              min_alpha_true > 1 ? "clear" : "COLLIDED", max_dev);
  std::printf("  %s at the end: (%.4f, %.4f, %.4f); ticks:", model.attachments[P - 1].name.c_str(), hand.x(), hand.y(),
              hand.z());
  for (const auto& [status, c] : counts) std::printf(" %s %d", status.c_str(), c);
  std::printf("\n");
  return min_alpha_true > 1 ? 0 : 1;  // alpha* > 1: no contact
}
