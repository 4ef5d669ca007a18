// Proves that ForwardKinematics + ComputeRobotScalings (every FR3 primitive x
// four obstacles, with d alpha*/dq) and ScalingJointGradient allocate no heap
// memory after setup (the global allocation functions are counted,
// alloc_counter.h).
#include <cmath>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "tvcbf/io/robot_file.h"
#include "tvcbf/query/robot_scaling.h"
#include "alloc_counter.h"

namespace tvcbf {
namespace {

TEST(RobotScalingAllocation, NoHeapAllocationPerQuery) {
  const RobotModel model = io::LoadRobotFile(std::string(TVCBF_SOURCE_DIR) + "/models/fr3/collision.yaml");
  RobotData data(model);
  const std::vector<Shape> obstacles = {Shape::Box({0.9, 0.6, 0.02}), Shape::Capsule(0.05, 0.4), Shape::Sphere(0.1),
                                        Shape::Cylinder(0.08, 0.3)};
  std::vector<Pose> X_WO = {Pose(Eigen::Vector3d(0.35, 0, 0.9), Eigen::Matrix3d::Identity()),
                            Pose(Eigen::Vector3d(0.3, 0.4, 0.5), ExpSO3(Eigen::Vector3d(0.3, 0, 0))),
                            Pose(Eigen::Vector3d(0.7, 0, 0.4), Eigen::Matrix3d::Identity()),
                            Pose(Eigen::Vector3d(0.2, -0.4, 0.6), ExpSO3(Eigen::Vector3d(0, 0.5, 0.2)))};
  RobotScalingData out(model, static_cast<int>(obstacles.size()));
  Matrix6Xd J(6, model.chain.nq());
  Eigen::VectorXd g(model.chain.nq());
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0, 0.3);
  std::vector<Eigen::VectorXd> qs;
  for (int i = 0; i < 32; ++i) {
    Eigen::VectorXd q(7);
    q << 0, -M_PI / 4, 0, -3 * M_PI / 4, 0, M_PI / 2, M_PI / 4;
    for (int k = 0; k < 7; ++k) q[k] += n(rng);
    qs.push_back(q);
  }
  const RobotScalingSettings settings;
  double sum = 0;
  int solved = 0;
  g_allocations = 0;
  g_counting = true;
  for (const Eigen::VectorXd& q : qs) {
    ForwardKinematics(model, data, q);
    ComputeRobotScalings(model, data, obstacles, X_WO, settings, out);
    const RobotObstaclePair* c = out.closest();
    ScalingJointGradient(model, data, c->primitive, c->result.grad_A, J, g);
    for (const RobotObstaclePair& p : out.pairs) solved += p.result.ok();
    sum += c->h + g.sum() + out.pairs.back().dalpha_dq.sum();
  }
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_EQ(solved, 32 * 7 * 4);
  EXPECT_TRUE(std::isfinite(sum));
}

}  // namespace
}  // namespace tvcbf
