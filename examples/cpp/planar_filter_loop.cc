// planar_filter_loop: the paper's moving circles with the TVCBF-QP safety
// filter in a hand-written control loop. A planar single integrator (disc,
// R = 0.5, from (-5, -0.5)) wants to drive right at u_ref = (2, 0) with
// u_x >= 0; a disc obstacle (R = 1.5) comes at it from (5, 0) at (-4, 0) m/s.
// With the time-varying barrier (dh/dt analytic) the robot stays clear; the
// time-invariant CBF (dh/dt = 0) collides, as the paper remarks.
// The Python twin is examples/python/planar_filter_loop.py (same output).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <string>

#include "tvcbf/filter/safety_filter.h"

namespace {

using namespace tvcbf;

constexpr double kInf = std::numeric_limits<double>::infinity();

// Returns true if the robot stayed clear of the obstacle.
bool Run(DhDtMode mode, const char* label) {
  SafetyFilterConfig config;
  config.num_inputs = 2;
  config.u_min = Eigen::Vector2d(0, -kInf);  // U = {u_x >= 0}
  config.u_max = Eigen::Vector2d(kInf, kInf);
  config.dhdt = mode;
  ObstacleModel circle;
  circle.shapes = {Shape::Sphere(1.5)};
  SafetyFilter filter(config, {Shape::Sphere(0.5)}, {circle});

  const double dt = 0.01;
  Eigen::Vector3d p(-5, -0.5, 0), p_o(5, 0, 0);
  const Eigen::Vector3d v_o(-4, 0, 0);
  const Eigen::Vector2d u_ref(2, 0);
  Eigen::Vector2d u = Eigen::Vector2d::Zero();
  std::vector<RobotPrimitiveState> robot(1);
  robot[0].J = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, 2);
  robot[0].J(0, 0) = 1;  // [v; w] = J u: the disc translates in x, y
  robot[0].J(1, 1) = 1;
  std::vector<ObstacleState> obstacles(1);
  std::map<std::string, int> counts;
  double min_gap = kInf, min_h = kInf, max_abs_y = 0;
  for (int tick = 0; tick < 500; ++tick) {
    robot[0].state.X_WR = Pose(p, Eigen::Matrix3d::Identity());
    robot[0].state.v_WR = Eigen::Vector3d(u.x(), u.y(), 0);
    obstacles[0].X_WO = Pose(p_o, Eigen::Matrix3d::Identity());
    obstacles[0].v_WO = v_o;  // exact obstacle state
    const FilterOutput& out = filter.Step(robot, obstacles, u_ref);
    ++counts[std::string(FilterStatusName(out.status))];
    min_h = std::min(min_h, out.pairs[0].h);
    u = out.u;
    p += dt * Eigen::Vector3d(u.x(), u.y(), 0);
    p_o += dt * v_o;
    min_gap = std::min(min_gap, (p - p_o).norm() - 2.0);
    max_abs_y = std::max(max_abs_y, std::abs(p.y() + 0.5));
  }
  std::printf("%s: %s, min gap %.4f m, min h %.4f, max |dy| %.4f m, final position (%.4f, %.4f)\n", label,
              min_gap > 0 ? "clear" : "COLLIDED", min_gap, min_h, max_abs_y, p.x(), p.y());
  std::printf("  ticks:");
  for (const auto& [status, n] : counts) std::printf(" %s %d", status.c_str(), n);
  std::printf("\n");
  return min_gap > 0;
}

}  // namespace

int main() {
  const bool tvcbf_clear = Run(DhDtMode::kAnalytic, "TVCBF (dhdt analytic)");
  const bool static_clear = Run(DhDtMode::kStatic, "static CBF (dhdt static)");
  // The expected outcome: the TVCBF stays clear, the static CBF collides.
  return tvcbf_clear && !static_clear ? 0 : 1;
}
