// Proves that forward kinematics, primitive poses and every primitive
// Jacobian allocate no heap memory, by counting calls to the global
// allocation functions (replaced in alloc_counter.h for this test binary only).
#include <chrono>
#include <cmath>
#include <iostream>
#include <random>

#include <gtest/gtest.h>

#include "tvcbf/kinematics/serial_chain.h"
#include "tvcbf/io/urdf_loader.h"
#include "alloc_counter.h"

namespace tvcbf {
namespace {

RobotModel Fr3Robot() {
  RobotModel robot(io::ChainFromUrdfFile(std::string(TVCBF_SOURCE_DIR) + "/models/fr3/fr3.urdf", "fr3_link0", "fr3_hand_tcp"));
  const Eigen::Matrix3d x_to_z = Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const char* links[6] = {"fr3_link3", "fr3_link4", "fr3_link5", "fr3_link5", "fr3_link6", "fr3_link7"};
  const double z[6] = {-0.145, 0, -0.26, -0.13, -0.03, 0.01};
  for (int i = 0; i < 6; ++i) {
    robot.AddPrimitive(Shape::Capsule(0.09, 0.12), robot.chain.FrameIndex(links[i]),
                       Pose(Eigen::Vector3d(0, i == 3 ? 0.08 : 0, z[i]), x_to_z));
  }
  robot.AddPrimitive(Shape::Sphere(0.12), robot.chain.FrameIndex("fr3_hand"),
                     Pose(Eigen::Vector3d(0, 0, 0.04), Eigen::Matrix3d::Identity()));
  return robot;
}

TEST(SerialChainAllocation, NoHeapAllocationPerCall) {
  const RobotModel robot = Fr3Robot();
  RobotData data(robot);
  std::vector<Matrix6Xd> J(static_cast<size_t>(robot.num_primitives()), Matrix6Xd(6, robot.chain.nq()));
  Matrix6Xd Jf(6, robot.chain.nq());
  std::mt19937 rng(4);
  std::vector<Eigen::VectorXd> qs;
  for (int i = 0; i < 64; ++i) qs.push_back(Eigen::VectorXd::NullaryExpr(7, [&] { return std::uniform_real_distribution<double>(-2, 2)(rng); }));
  const int tcp = robot.chain.FrameIndex("fr3_hand_tcp");
  double sum = 0;
  g_allocations = 0;
  g_counting = true;
  for (const Eigen::VectorXd& q : qs) {
    ForwardKinematics(robot, data, q);
    for (int i = 0; i < robot.num_primitives(); ++i) PrimitiveJacobian(robot, data, i, J[static_cast<size_t>(i)]);
    ForwardKinematics(robot.chain, data.chain, q.segment(0, 7));  // a Ref to a segment
    PrimitivePoses(robot, data);
    FrameJacobian(robot.chain, data.chain, tcp, Jf);
    PointJacobian(robot.chain, data.chain, tcp, data.X_WP[0].translation(), Jf);
    sum += J.back()(0, 0) + data.X_WP[3].translation().x() + Jf(1, 1);
  }
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_TRUE(std::isfinite(sum));
}

// Not a benchmark (see bench/), a rough figure printed for the record: one
// FK (chain + primitive poses) and the Jacobians of all primitives.
TEST(SerialChainAllocation, RoughTiming) {
  const RobotModel robot = Fr3Robot();
  RobotData data(robot);
  std::vector<Matrix6Xd> J(static_cast<size_t>(robot.num_primitives()), Matrix6Xd(6, robot.chain.nq()));
  Eigen::VectorXd q(7);
  q << 0, -0.785, 0, -2.356, 0, 1.571, 0.785;
  // At most 200000 calls or about 0.2 s (sanitizer builds are slow).
  double sum = 0;
  long reps = 0;
  const auto t0 = std::chrono::steady_clock::now();
  double elapsed = 0;
  while (reps < 200000 && elapsed < 0.2) {
    for (int r = 0; r < 1000; ++r, ++reps) {
      q[0] = 1e-6 * static_cast<double>(reps);
      ForwardKinematics(robot, data, q);
      for (int i = 0; i < robot.num_primitives(); ++i) PrimitiveJacobian(robot, data, i, J[static_cast<size_t>(i)]);
      sum += J[6](0, 0);
    }
    elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  const double ns = 1e9 * elapsed / static_cast<double>(reps);
  std::cout << "FK + " << robot.num_primitives() << " primitive Jacobians: " << ns << " ns per call (" << reps << " calls, sum " << sum << ")\n";
  EXPECT_TRUE(std::isfinite(sum));
}

}  // namespace
}  // namespace tvcbf
