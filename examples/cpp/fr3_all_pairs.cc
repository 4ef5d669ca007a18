// fr3_all_pairs: the all-pairs query on the FR3 (models/fr3/collision.yaml:
// six capsules and a hand sphere) against a board, a post and a ball:
// alpha*, h = alpha* - beta and d alpha*/dq = grad^T J (the chain rule) for
// every primitive x obstacle pair in one call (ComputeRobotScalings), the
// closest pair, and a central finite-difference check of its d alpha*/dq
// over the seven joints.
// Usage: example_fr3_all_pairs [ROBOT_FILE]   (default: the source tree's FR3)
// The Python twin is examples/python/fr3_all_pairs.py (same output).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "tvcbf/io/robot_file.h"
#include "tvcbf/query/robot_scaling.h"

#ifndef TVCBF_SOURCE_DIR
#define TVCBF_SOURCE_DIR "."
#endif

int main(int argc, char** argv) {
  using namespace tvcbf;
  const double pi = std::numbers::pi;
  const std::string file = argc > 1 ? argv[1] : TVCBF_SOURCE_DIR "/models/fr3/collision.yaml";
  const RobotModel model = io::LoadRobotFile(file);
  RobotData data(model);
  Eigen::VectorXd q(7);
  q << 0.1, -pi / 4, 0.05, -3 * pi / 4, 0, pi / 2, pi / 4;
  ForwardKinematics(model, data, q);

  const std::vector<Shape> obstacles = {Shape::Box({0.9, 0.6, 0.02}), Shape::Capsule(0.05, 0.8), Shape::Sphere(0.1)};
  const std::vector<std::string> names = {"board", "post", "ball"};
  const std::vector<Pose> X_WO = {Pose(Eigen::Vector3d(0.35, 0, 0.85), Eigen::Matrix3d::Identity()),
                                  Pose(Eigen::Vector3d(0.3, 0.45, 0.4), ExpSO3(Eigen::Vector3d(0, pi / 2, 0))),
                                  Pose(Eigen::Vector3d(0.65, -0.1, 0.35), Eigen::Matrix3d::Identity())};
  RobotScalingData out(model, static_cast<int>(obstacles.size()));
  ComputeRobotScalings(model, data, obstacles, X_WO, RobotScalingSettings{}, out);

  std::printf("FR3: %d primitives x %zu obstacles = %zu pairs\n", model.num_primitives(), obstacles.size(),
              out.pairs.size());
  for (size_t j = 0; j < obstacles.size(); ++j) {
    const RobotObstaclePair* best = nullptr;
    for (const RobotObstaclePair& p : out.pairs) {
      if (p.obstacle == static_cast<int>(j) && (!best || p.result.alpha < best->result.alpha)) best = &p;
    }
    std::printf("  %-5s closest to %-10s alpha* %.4f  h %.4f\n", names[j].c_str(),
                model.attachments[best->primitive].name.c_str(), best->result.alpha, best->h);
  }
  const RobotObstaclePair& c = *out.closest();
  std::printf("closest pair: %s x %s, d alpha*/dq =", model.attachments[c.primitive].name.c_str(),
              names[c.obstacle].c_str());
  for (int k = 0; k < 7; ++k) std::printf(" %.4f", c.dalpha_dq[k]);
  std::printf("\n");

  // Central differences of alpha* over each joint.
  double worst = 0;
  const double eps = 1e-6;
  RobotData d2(model);
  for (int k = 0; k < 7; ++k) {
    double a[2];
    for (int s = 0; s < 2; ++s) {
      Eigen::VectorXd qk = q;
      qk[k] += s == 0 ? eps : -eps;
      ForwardKinematics(model, d2, qk);
      a[s] = ComputeScaling(model.shapes[c.primitive], d2.X_WP[c.primitive], obstacles[c.obstacle], X_WO[c.obstacle])
                 .alpha;
    }
    const double fd = (a[0] - a[1]) / (2 * eps);
    worst = std::max(worst, std::abs(fd - c.dalpha_dq[k]) / (1 + std::abs(fd)));
  }
  const bool ok = worst < 1e-5;
  std::printf("finite-difference check of d alpha*/dq: %s (relative error < 1e-5)\n", ok ? "passed" : "FAILED");
  return ok ? 0 : 1;
}
