// ComputeRobotScalings / ScalingJointGradient against independent references:
// alpha* of each pair against ComputeScaling on the primitive's pose, d alpha*/dq
// against central finite differences of alpha* over the joints (forward
// kinematics at q +- eps e_k), d alpha*/d X_WO against finite differences of
// the obstacle's pose (world-frame small rotations), and d alpha*/dt along a
// joint motion against a finite difference in time. Plus the preconditions.
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "tvcbf/common/check.h"
#include "tvcbf/io/robot_file.h"
#include "tvcbf/query/robot_scaling.h"

namespace tvcbf {
namespace {

RobotModel Fr3() { return io::LoadRobotFile(std::string(TVCBF_SOURCE_DIR) + "/models/fr3/collision.yaml"); }

Eigen::VectorXd Qbar() {
  Eigen::VectorXd q(7);
  q << 0, -M_PI / 4, 0, -3 * M_PI / 4, 0, M_PI / 2, M_PI / 4;
  return q;
}

// A box above the wrist, a capsule beside the arm, a sphere in front, a cone-free polytope.
std::vector<Shape> Obstacles() {
  return {Shape::Box({0.9, 0.6, 0.02}), Shape::Capsule(0.05, 0.4), Shape::Sphere(0.1),
          Shape::Cylinder(0.08, 0.3)};
}

std::vector<Pose> ObstaclePoses(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  const auto R = [&] { return ExpSO3(Eigen::Vector3d(u(rng), u(rng), u(rng))); };
  return {Pose(Eigen::Vector3d(0.35 + 0.1 * u(rng), 0.1 * u(rng), 0.85 + 0.05 * u(rng)), R()),
          Pose(Eigen::Vector3d(0.3, 0.4 + 0.1 * u(rng), 0.5), R()),
          Pose(Eigen::Vector3d(0.7 + 0.1 * u(rng), 0.0, 0.4), R()),
          Pose(Eigen::Vector3d(0.2, -0.4, 0.6 + 0.1 * u(rng)), R())};
}

TEST(RobotScaling, EveryPairMatchesComputeScalingAndFiniteDifferences) {
  const RobotModel model = Fr3();
  RobotData data(model);
  const std::vector<Shape> obstacles = Obstacles();
  RobotScalingData out(model, static_cast<int>(obstacles.size()));
  RobotScalingSettings settings;
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0, 0.3);
  int checked = 0;
  for (int trial = 0; trial < 12; ++trial) {
    Eigen::VectorXd q = Qbar();
    for (int k = 0; k < 7; ++k) q[k] += n(rng);
    const std::vector<Pose> X_WO = ObstaclePoses(rng);
    ForwardKinematics(model, data, q);
    ComputeRobotScalings(model, data, obstacles, X_WO, settings, out);
    ASSERT_EQ(out.pairs.size(), static_cast<size_t>(model.num_primitives()) * obstacles.size());
    for (const RobotObstaclePair& p : out.pairs) {
      const ScalingResult ref = ComputeScaling(model.shapes[static_cast<size_t>(p.primitive)],
                                               data.X_WP[static_cast<size_t>(p.primitive)],
                                               obstacles[static_cast<size_t>(p.obstacle)],
                                               X_WO[static_cast<size_t>(p.obstacle)]);
      ASSERT_TRUE(p.result.ok());
      EXPECT_EQ(p.result.alpha, ref.alpha);
      EXPECT_EQ(p.h, ref.alpha - settings.beta);
      EXPECT_EQ(&out.pair(p.primitive, p.obstacle), &p);
      // d alpha*/dq: central differences over every joint.
      const double eps = 1e-5;
      RobotData d2(model);
      for (int k = 0; k < 7; ++k) {
        Eigen::VectorXd qp = q, qm = q;
        qp[k] += eps;
        qm[k] -= eps;
        ForwardKinematics(model, d2, qp);
        const double ap = ComputeScaling(model.shapes[static_cast<size_t>(p.primitive)],
                                         d2.X_WP[static_cast<size_t>(p.primitive)],
                                         obstacles[static_cast<size_t>(p.obstacle)],
                                         X_WO[static_cast<size_t>(p.obstacle)]).alpha;
        ForwardKinematics(model, d2, qm);
        const double am = ComputeScaling(model.shapes[static_cast<size_t>(p.primitive)],
                                         d2.X_WP[static_cast<size_t>(p.primitive)],
                                         obstacles[static_cast<size_t>(p.obstacle)],
                                         X_WO[static_cast<size_t>(p.obstacle)]).alpha;
        const double fd = (ap - am) / (2 * eps);
        EXPECT_NEAR(p.dalpha_dq[k], fd, 1e-5 * (1 + std::abs(fd)))
            << "primitive " << p.primitive << " obstacle " << p.obstacle << " joint " << k;
      }
      // d alpha*/d X_WO (grad_B): translation and world-frame rotation of the obstacle.
      for (int c = 0; c < 6; ++c) {
        Eigen::Vector3d dp = Eigen::Vector3d::Zero(), dth = Eigen::Vector3d::Zero();
        (c < 3 ? dp : dth)[c % 3] = eps;
        const Pose& X = X_WO[static_cast<size_t>(p.obstacle)];
        const Pose Xp(X.translation() + dp, ExpSO3(dth) * X.rotation());
        const Pose Xm(X.translation() - dp, ExpSO3(-dth) * X.rotation());
        const Shape& A = model.shapes[static_cast<size_t>(p.primitive)];
        const Shape& B = obstacles[static_cast<size_t>(p.obstacle)];
        const Pose& X_A = data.X_WP[static_cast<size_t>(p.primitive)];
        const double fd = (ComputeScaling(A, X_A, B, Xp).alpha - ComputeScaling(A, X_A, B, Xm).alpha) / (2 * eps);
        EXPECT_NEAR(p.result.grad_B[c], fd, 1e-5 * (1 + std::abs(fd)));
      }
      ++checked;
    }
  }
  EXPECT_EQ(checked, 12 * 7 * 4);
}

TEST(RobotScaling, OnePairHelperAndTimeDerivative) {
  const RobotModel model = Fr3();
  RobotData data(model);
  const Shape board = Shape::Box({0.9, 0.6, 0.02});
  const Eigen::VectorXd q = Qbar();
  Eigen::VectorXd qdot(7);
  qdot << 0.3, -0.2, 0.1, 0.4, -0.3, 0.2, 0.5;
  const Eigen::Vector3d v_WO(0.05, 0, -0.6), w_WO(0.2, -0.1, 0.3);
  const Pose X_WO(Eigen::Vector3d(0.35, 0, 0.9), ExpSO3(Eigen::Vector3d(0.1, 0.2, 0)));
  ForwardKinematics(model, data, q);
  const int hand = model.num_primitives() - 1;
  const ScalingResult r = ComputeScaling(model.shapes[static_cast<size_t>(hand)], data.X_WP[static_cast<size_t>(hand)],
                                         board, X_WO);
  ASSERT_TRUE(r.ok());
  Matrix6Xd J(6, 7);
  Eigen::VectorXd g(7);
  ScalingJointGradient(model, data, hand, r.grad_A, J, g);
  Matrix6Xd J_ref(6, 7);
  PrimitiveJacobian(model, data, hand, J_ref);
  EXPECT_EQ(J, J_ref);
  EXPECT_TRUE(g.isApprox(J_ref.topRows<3>().transpose() * r.grad_A.head<3>() +
                         J_ref.bottomRows<3>().transpose() * r.grad_A.tail<3>(), 1e-14));
  // d alpha*/dt = (d alpha*/dq) qdot + grad_B . [v; w] against a central difference in time.
  const double dt = 1e-5;
  RobotData d2(model);
  const auto alpha_at = [&](double t) {
    ForwardKinematics(model, d2, q + t * qdot);
    const Pose X(X_WO.translation() + t * v_WO, ExpSO3(t * w_WO) * X_WO.rotation());
    return ComputeScaling(model.shapes[static_cast<size_t>(hand)], d2.X_WP[static_cast<size_t>(hand)], board, X).alpha;
  };
  const double fd = (alpha_at(dt) - alpha_at(-dt)) / (2 * dt);
  Vector6d twist;
  twist << v_WO, w_WO;
  EXPECT_NEAR(g.dot(qdot) + r.grad_B.dot(twist), fd, 1e-5 * (1 + std::abs(fd)));
}

TEST(RobotScaling, ClosestPair) {
  const RobotModel model = Fr3();
  RobotData data(model);
  ForwardKinematics(model, data, Qbar());
  std::mt19937 rng(3);
  const std::vector<Shape> obstacles = Obstacles();
  RobotScalingData out(model, 4);
  ComputeRobotScalings(model, data, obstacles, ObstaclePoses(rng), {}, out);
  const RobotObstaclePair* c = out.closest();
  ASSERT_NE(c, nullptr);
  for (const RobotObstaclePair& p : out.pairs) EXPECT_LE(c->result.alpha, p.result.alpha);
  RobotScalingData none(model, 0);
  ComputeRobotScalings(model, data, {}, {}, {}, none);
  EXPECT_TRUE(none.pairs.empty());
  EXPECT_EQ(none.closest(), nullptr);
}

TEST(RobotScaling, PreconditionsAreLoud) {
  const RobotModel model = Fr3();
  RobotData data(model);
  RobotScalingData out(model, 1);
  const std::vector<Shape> one = {Shape::Sphere(0.1)};
  const std::vector<Pose> at = {Pose(Eigen::Vector3d(1, 0, 0), Eigen::Matrix3d::Identity())};
  // Before forward kinematics: every query of the data throws, saying what to call.
  try {
    ComputeRobotScalings(model, data, one, at, {}, out);
    FAIL() << "no throw before ForwardKinematics";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("ForwardKinematics"), std::string::npos) << e.what();
  }
  Matrix6Xd J(6, 7);
  Eigen::VectorXd g(7);
  EXPECT_THROW(PrimitiveJacobian(model, data, 0, J), std::logic_error);
  EXPECT_THROW(PrimitivePoses(model, data), std::logic_error);
  EXPECT_THROW(ScalingJointGradient(model, data, 0, Vector6d::Zero(), J, g), std::logic_error);
  Eigen::VectorXd diag(7);
  EXPECT_THROW(JointInertiaDiagonal(model.chain, data.chain, diag), std::logic_error);
  EXPECT_FALSE(data.has_primitive_poses);
  ForwardKinematics(model, data, Qbar());
  EXPECT_TRUE(data.chain.has_kinematics && data.has_primitive_poses);
  const auto expect_field = [&](auto f, const std::string& field) {
    try {
      f();
      FAIL() << "no throw for " << field;
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(field, 0), 0u) << e.what();
    }
  };
  expect_field([&] { ComputeRobotScalings(model, data, one, {}, {}, out); }, "X_WO");
  RobotScalingData two(model, 2);
  expect_field([&] { ComputeRobotScalings(model, data, one, at, {}, two); }, "obstacles");
  RobotScalingSettings bad;
  bad.beta = std::nan("");
  expect_field([&] { ComputeRobotScalings(model, data, one, at, bad, out); }, "beta");
  Eigen::VectorXd g6(6);
  expect_field([&] { ScalingJointGradient(model, data, 0, Vector6d::Zero(), J, g6); }, "dalpha_dq");
  expect_field([&] { (void)out.pair(0, 1); }, "obstacle");
  expect_field([&] { (void)out.pair(7, 0); }, "primitive");
  expect_field([&] { RobotScalingData neg(model, -1); }, "num_obstacles");
}

}  // namespace
}  // namespace tvcbf
