// Consumer of the installed core library (tvcbf::tvcbf): one scaling query
// and one safety-filter step, each checked against its closed form.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "tvcbf/collision/scaling.h"
#include "tvcbf/filter/safety_filter.h"

using namespace tvcbf;

int main() {
  // Two spheres, radii 0.5 and 1.5, centres 4 m apart: alpha* = 4 / (0.5 + 1.5) = 2.
  const Shape robot = Shape::Sphere(0.5);
  const Shape obstacle = Shape::Sphere(1.5);
  const Pose X_WR = Pose::FromPositionQuaternion({-2, 0, 0}, {1, 0, 0, 0});
  const Pose X_WO = Pose::FromPositionQuaternion({2, 0, 0}, {1, 0, 0, 0});
  const ScalingResult r = ComputeScaling(robot, X_WR, obstacle, X_WO);
  std::printf("scaling: status=%s alpha=%.9f\n", std::string(ScalingStatusName(r.status)).c_str(), r.alpha);
  if (!r.ok() || std::abs(r.alpha - 2.0) > 1e-9) return 1;

  // A planar single integrator (u = [v_x, v_y]) driving at 2 m/s towards the
  // obstacle, which comes at 4 m/s. h = alpha* - beta = 0.97, dh/dx u = -u_x / 2,
  // dh/dt = -4 / 2, so the constraint -u_x / 2 - 2 >= -gamma h leaves u_x <= -2.06.
  SafetyFilterConfig config;
  config.num_inputs = 2;
  config.u_min = Eigen::Vector2d(-10, -10);
  config.u_max = Eigen::Vector2d(10, 10);
  SafetyFilter filter(config, {robot}, {ObstacleModel{{obstacle}, {}, {}}});
  RobotPrimitiveState rs;
  rs.state.X_WR = X_WR;
  rs.J = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, 2);
  rs.J(0, 0) = 1;
  rs.J(1, 1) = 1;
  ObstacleState os;
  os.X_WO = X_WO;
  os.v_WO = Eigen::Vector3d(-4, 0, 0);
  const FilterOutput& out = filter.Step({rs}, {os}, Eigen::Vector2d(2, 0));
  std::printf("filter: status=%s u=[%.6f, %.6f] h=%.6f\n", std::string(FilterStatusName(out.status)).c_str(), out.u(0),
              out.u(1), out.pairs.at(0).h);
  if (out.status != FilterStatus::kOk || std::abs(out.u(0) + 2.06) > 1e-6 || std::abs(out.u(1)) > 1e-6) return 1;
  std::printf("consumer_core: OK\n");
  return 0;
}
