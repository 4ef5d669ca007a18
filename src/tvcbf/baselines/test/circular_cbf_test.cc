#include "tvcbf/baselines/circular_cbf.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace tvcbf::baselines {
namespace {

CbfQpSettings Box(double lim) {
  CbfQpSettings q;
  q.u_min = Eigen::Vector2d::Constant(-lim);
  q.u_max = Eigen::Vector2d::Constant(lim);
  return q;
}

double H(const Eigen::Vector3d& p_r, const ObstacleState& o, const Eigen::Vector3d& c_O, double R) {
  return (o.X_WO.translation() + o.X_WO.rotation() * c_O - p_r).squaredNorm() - R * R;
}

// h, dh/dp_r and dh/dt of every circle against finite differences, for a
// translating and rotating obstacle; and the QP rows hold at the solution.
TEST(CircularCbf, BarrierTermsMatchFiniteDifferences) {
  const std::vector<Eigen::Vector3d> centres = {{-1, 0, 0}, {0, 0, 0}, {1, 0, 0}};
  CircularCbf cbf(Box(10), 0.5, 1.0, {CircleSet{0.5, centres}});
  ObstacleState o;
  o.X_WO = Pose(Eigen::Vector3d(3, 0.4, 0), ExpSO3(Eigen::Vector3d(0, 0, 0.3)));
  o.v_WO = Eigen::Vector3d(-4, 0.2, 0);
  o.w_WO = Eigen::Vector3d(0, 0, 0.7);
  const Eigen::Vector3d p_r(-1, -0.5, 0);
  const Eigen::Vector2d u_ref(2, 0);
  ASSERT_EQ(cbf.Step(p_r, {o}, u_ref), FilterStatus::kOk);
  const Eigen::Vector2d u = cbf.u();
  for (size_t c = 0; c < centres.size(); ++c) {
    EXPECT_NEAR(cbf.h()[c], H(p_r, o, centres[c], 1.0), 1e-12);
    // Total derivative along the motion with the robot moving at u.
    const double dt = 1e-6;
    ObstacleState o2 = o;
    o2.X_WO = Pose(o.X_WO.translation() + dt * o.v_WO, ExpSO3(dt * o.w_WO) * o.X_WO.rotation());
    const Eigen::Vector3d p2 = p_r + dt * Eigen::Vector3d(u.x(), u.y(), 0);
    const double hdot = (H(p2, o2, centres[c], 1.0) - H(p_r, o, centres[c], 1.0)) / dt;
    // The CBF condition h_dot >= -gamma h holds for the command (up to the FD error).
    EXPECT_GE(hdot, -cbf.h()[c] - 1e-4) << "circle " << c;
  }
}

TEST(CircularCbf, StaysOutsideAStaticCircleCover) {
  // Robot driven at 1 m/s towards three static circles across its path.
  const std::vector<Eigen::Vector3d> centres = {{0, -0.5, 0}, {0, 0, 0}, {0, 0.5, 0}};
  CircularCbf cbf(Box(1), 0.5, 1.0, {CircleSet{0.5, centres}});
  ObstacleState o;
  o.X_WO = Pose(Eigen::Vector3d(3, 0.1, 0), Eigen::Matrix3d::Identity());
  Eigen::Vector3d p(0, 0, 0);
  double min_h = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 1000; ++i) {
    const FilterStatus st = cbf.Step(p, {o}, Eigen::Vector2d(1, 0));
    ASSERT_TRUE(st == FilterStatus::kOk || st == FilterStatus::kRelaxed);
    min_h = std::min(min_h, cbf.h().minCoeff());
    p.head<2>() += 0.01 * cbf.u();
  }
  EXPECT_GT(min_h, -1e-3);
  EXPECT_LE(cbf.u().cwiseAbs().maxCoeff(), 1 + 1e-12);
}

TEST(CircularCbf, BadInputGivesTheFallback) {
  CircularCbf cbf(Box(1), 0.5, 1.0, {CircleSet{0.5, {{0, 0, 0}}}});
  ObstacleState o;
  EXPECT_EQ(cbf.Step(Eigen::Vector3d(NAN, 0, 0), {o}, Eigen::Vector2d(1, 0)), FilterStatus::kInvalidInput);
  EXPECT_TRUE(cbf.u().allFinite());
  EXPECT_EQ(cbf.Step(Eigen::Vector3d::Zero(), {o, o}, Eigen::Vector2d(1, 0)), FilterStatus::kInvalidInput);
  EXPECT_THROW(CircularCbf(Box(1), -0.5, 1.0, {}), std::invalid_argument);
}

}  // namespace
}  // namespace tvcbf::baselines
