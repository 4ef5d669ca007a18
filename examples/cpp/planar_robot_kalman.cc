// planar_robot_kalman: a custom two-primitive planar robot (two discs, a
// "dumbbell" 0.6 m long) driving right through the path of a disc obstacle
// that crosses from above, in a hand-written loop: the obstacle's position is
// measured with a deterministic 5 cm wobble (so that the C++ and Python twins
// print the same), a constant-velocity Kalman filter estimates it,
// ObstacleStateFrom hands the estimate (mean, velocity and covariance) to the
// filter, PlanarRobotStates gives both primitives' states and Jacobians, and
// the TVCBF-QP (k = 2: the estimate's covariance matters) filters u_ref.
// Ground truth: alpha* at the true pose (> 1: no contact).
// The Python twin is examples/python/planar_robot_kalman.py (same output).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "tvcbf/barrier/states.h"
#include "tvcbf/estimation/cv_kalman.h"
#include "tvcbf/filter/safety_filter.h"

int main() {
  using namespace tvcbf;
  const std::vector<Eigen::Vector3d> offsets = {Eigen::Vector3d(0.3, 0, 0), Eigen::Vector3d(-0.3, 0, 0)};
  const std::vector<Shape> robot_shapes = {Shape::Sphere(0.25), Shape::Sphere(0.25)};
  const Shape disc = Shape::Sphere(0.6);

  SafetyFilterConfig config;
  config.num_inputs = 2;
  config.u_min = Eigen::Vector2d(-1.5, -1.5);
  config.u_max = Eigen::Vector2d(1.5, 1.5);
  config.params.k = 2.0;
  ObstacleModel obstacle;
  obstacle.shapes = {disc};
  SafetyFilter filter(config, robot_shapes, {obstacle});

  CvKalmanSettings kf_settings;  // the library's defaults, but R for 5 cm and an exact z
  kf_settings.measurement_covariance = Eigen::Vector3d(0.05 * 0.05, 0.05 * 0.05, 1e-6).asDiagonal();
  CvKalmanFilter kf(kf_settings);

  const double dt = 0.01;
  Eigen::Vector3d p(-4, 0, 0), v = Eigen::Vector3d::Zero();
  const Eigen::Vector3d p_o0(0.5, 4, 0), v_o(0, -1.2, 0);
  std::vector<RobotPrimitiveState> robot;
  std::vector<ObstacleState> obstacles(1);
  std::map<std::string, int> counts;
  double min_h = std::numeric_limits<double>::infinity(), min_alpha_true = min_h, max_sigma = 0;
  for (int tick = 0; tick < 700; ++tick) {
    const double t = tick * dt;
    const Eigen::Vector3d p_o = p_o0 + t * v_o;
    const Eigen::Vector3d z = p_o + 0.05 * Eigen::Vector3d(std::sin(7.0 * t), std::cos(5.0 * t), 0);
    kf.Update(t, z);
    obstacles[0] = ObstacleStateFrom(*kf.PredictAt(t + dt));
    max_sigma = std::max(max_sigma, std::sqrt(obstacles[0].Sigma_p(0, 0)));
    PlanarRobotStates(offsets, p, v, robot);
    const Eigen::Vector2d u_ref(1.0 * (4.0 - p.x()), -1.0 * p.y());
    const FilterOutput& out = filter.Step(robot, obstacles, u_ref);
    ++counts[std::string(FilterStatusName(out.status))];
    for (const PairBarrier& pb : out.pairs) min_h = std::min(min_h, pb.h);
    v = Eigen::Vector3d(out.u.x(), out.u.y(), 0);
    p += dt * v;
    for (size_t i = 0; i < offsets.size(); ++i) {
      const Pose X_R(p + offsets[i], Eigen::Matrix3d::Identity());
      const Pose X_O(p_o0 + (t + dt) * v_o, Eigen::Matrix3d::Identity());
      min_alpha_true = std::min(min_alpha_true, ComputeScaling(robot_shapes[i], X_R, disc, X_O).alpha);
    }
  }
  std::printf("two-disc robot, Kalman-estimated disc crossing at 1.2 m/s, 700 ticks of 10 ms\n");
  std::printf("TVCBF (k = 2): min h %.4f, min alpha* at the true pose %.4f (%s)\n", min_h, min_alpha_true,
              min_alpha_true > 1 ? "clear" : "COLLIDED");
  std::printf("  largest position std of the estimate %.4f m; final position (%.4f, %.4f); ticks:", max_sigma, p.x(),
              p.y());
  for (const auto& [status, c] : counts) std::printf(" %s %d", status.c_str(), c);
  std::printf("\n");
  return min_alpha_true > 1 ? 0 : 1;
}
