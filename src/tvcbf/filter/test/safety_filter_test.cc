#include "tvcbf/filter/safety_filter.h"

#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

namespace tvcbf {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A planar single integrator p_dot = [u_x, u_y, 0] (paper eq:circle_robot_dyn).
RobotPrimitiveState Planar(const Eigen::Vector3d& p, const Eigen::Vector2d& v) {
  RobotPrimitiveState r;
  r.state.X_WR = Pose(p, Eigen::Matrix3d::Identity());
  r.state.v_WR = Eigen::Vector3d(v.x(), v.y(), 0);
  r.J = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, 2);
  r.J(0, 0) = 1;
  r.J(1, 1) = 1;
  return r;
}

SafetyFilterConfig PlanarConfig(double umin_x, double umax_x, double umin_y, double umax_y) {
  SafetyFilterConfig c;
  c.num_inputs = 2;
  c.u_min = Eigen::Vector2d(umin_x, umin_y);
  c.u_max = Eigen::Vector2d(umax_x, umax_y);
  return c;
}

struct RunResult {
  double min_gap = kInf;  // min over time of |p_r - p_o| - (R_r + R_o)
  int relaxed = 0, fallback = 0;
};

// The paper's moving circles: robot R = 0.5 from (-5, -0.5), obstacle R = 1.5
// from (5, 0) at v_o = (-4, 0), u_ref = (2, 0), U = {u_x >= 0}. Perfect state.
RunResult MovingCircles(DhDtMode mode) {
  SafetyFilterConfig c = PlanarConfig(0, kInf, -kInf, kInf);
  c.dhdt = mode;
  ObstacleModel o;
  o.shapes = {Shape::Sphere(1.5)};
  SafetyFilter f(c, {Shape::Sphere(0.5)}, {o});
  Eigen::Vector3d p(-5, -0.5, 0), po(5, 0, 0);
  const Eigen::Vector3d vo(-4, 0, 0);
  Eigen::Vector2d u = Eigen::Vector2d::Zero();
  const double dt = 0.01;
  RunResult rr;
  std::vector<RobotPrimitiveState> robot{Planar(p, u)};
  std::vector<ObstacleState> obs(1);
  for (int t = 0; t < 500; ++t) {
    robot[0] = Planar(p, u);
    obs[0].X_WO = Pose(po, Eigen::Matrix3d::Identity());
    obs[0].v_WO = vo;
    const FilterOutput& out = f.Step(robot, obs, Eigen::Vector2d(2, 0));
    rr.relaxed += out.status == FilterStatus::kRelaxed;
    rr.fallback += out.status == FilterStatus::kFallback;
    u = out.u;
    p += dt * Eigen::Vector3d(u.x(), u.y(), 0);
    po += dt * vo;
    rr.min_gap = std::min(rr.min_gap, (p - po).norm() - 2.0);
  }
  return rr;
}

TEST(SafetyFilter, MovingCirclesTvcbfSafeStaticCollides) {
  const RunResult tv = MovingCircles(DhDtMode::kAnalytic);
  EXPECT_GT(tv.min_gap, 0) << "TVCBF collided";
  EXPECT_EQ(tv.fallback, 0);
  const RunResult fd = MovingCircles(DhDtMode::kFiniteDifference);  // no prediction given: analytic fallback
  EXPECT_GT(fd.min_gap, 0);
  // The paper's remark: the time-invariant CBF collides in this example.
  const RunResult st = MovingCircles(DhDtMode::kStatic);
  EXPECT_LT(st.min_gap, 0) << "static CBF was expected to collide";
}

TEST(SafetyFilter, SolutionSatisfiesRowsAndBounds) {
  SafetyFilterConfig c = PlanarConfig(-1, 1, -1, 1);
  ObstacleModel box;
  box.shapes = {Shape::Box({3, 0.4, 2})};
  c.params.k = 1;  // global parameters, used by obstacles that set none
  c.params.b = 1;
  SafetyFilter f(c, {Shape::Sphere(0.5)}, {box});
  std::vector<RobotPrimitiveState> robot{Planar({-1.5, -0.5, 0}, {0.5, 0})};
  std::vector<ObstacleState> obs(1);
  obs[0].X_WO = Pose(Eigen::Vector3d(1.5, 0, 0), Eigen::Matrix3d::Identity());
  obs[0].v_WO = Eigen::Vector3d(-4, 0, 0);
  obs[0].Sigma_p = 0.05 * 0.05 * Eigen::Matrix3d::Identity();
  const FilterOutput& out = f.Step(robot, obs, Eigen::Vector2d(2, 0));
  ASSERT_TRUE(out.status == FilterStatus::kOk || out.status == FilterStatus::kRelaxed) << FilterStatusName(out.status);
  EXPECT_TRUE(out.u.allFinite());
  EXPECT_LE(out.u.cwiseAbs().maxCoeff(), 1 + 1e-12);
  const PairBarrier& pb = out.pairs[0];
  const double lhs = (pb.grad_robot.transpose() * robot[0].J * out.u)(0);
  if (out.status == FilterStatus::kOk) {
    EXPECT_GE(lhs, -c.params.gamma * pb.h - pb.dhdt - 1e-7);
    // u_ref = (2, 0) is outside U, so the solution differs from it.
    EXPECT_GT((out.u - Eigen::Vector2d(2, 0)).norm(), 0.5);
  }
  EXPECT_GT(pb.s_a, 1.0);
}

TEST(SafetyFilter, InfeasibleUsesRelaxationWithinBounds) {
  // An obstacle overlapping and rushing at a robot that can barely move.
  SafetyFilterConfig c = PlanarConfig(-0.1, 0.1, -0.1, 0.1);
  ObstacleModel o;
  o.shapes = {Shape::Sphere(1.0)};
  SafetyFilter f(c, {Shape::Sphere(0.5)}, {o});
  std::vector<RobotPrimitiveState> robot{Planar({0, 0, 0}, {0, 0})};
  std::vector<ObstacleState> obs(1);
  obs[0].X_WO = Pose(Eigen::Vector3d(1.2, 0.1, 0), Eigen::Matrix3d::Identity());
  obs[0].v_WO = Eigen::Vector3d(-10, 0, 0);
  const FilterOutput& out = f.Step(robot, obs, Eigen::Vector2d(1, 0));
  EXPECT_EQ(out.status, FilterStatus::kRelaxed);
  EXPECT_GT(out.max_slack, 0);
  EXPECT_TRUE(out.u.allFinite());
  EXPECT_LE(out.u.cwiseAbs().maxCoeff(), 0.1 + 1e-12);
  // It flees: pushes away from the obstacle (negative x) as hard as allowed.
  EXPECT_LT(out.u.x(), -0.09);
}

TEST(SafetyFilter, NonFiniteInputGivesFallback) {
  SafetyFilterConfig c = PlanarConfig(-1, 1, 0.2, 1);
  ObstacleModel o;
  o.shapes = {Shape::Sphere(1.0)};
  SafetyFilter f(c, {Shape::Sphere(0.5)}, {o});
  EXPECT_TRUE(f.fallback_command().isApprox(Eigen::Vector2d(0, 0.2)));
  std::vector<RobotPrimitiveState> robot{Planar({0, 0, 0}, {0, 0})};
  std::vector<ObstacleState> obs(1);
  obs[0].X_WO = Pose(Eigen::Vector3d(3, 0, 0), Eigen::Matrix3d::Identity());
  const FilterOutput& out = f.Step(robot, obs, Eigen::Vector2d(std::nan(""), 0));
  EXPECT_EQ(out.status, FilterStatus::kInvalidInput);
  EXPECT_TRUE(out.u.isApprox(Eigen::Vector2d(0, 0.2)));
  obs[0].v_WO.x() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(f.Step(robot, obs, Eigen::Vector2d(1, 0)).status, FilterStatus::kInvalidInput);
  obs[0].v_WO.x() = 0;
  std::vector<ObstacleState> none;
  EXPECT_EQ(f.Step(robot, none, Eigen::Vector2d(1, 0)).status, FilterStatus::kInvalidInput);
  EXPECT_EQ(f.Step(robot, obs, Eigen::Vector2d(1, 0)).status, FilterStatus::kOk);
}

TEST(SafetyFilter, PerObstacleParamsOverrideGlobal) {
  SafetyFilterConfig c = PlanarConfig(-1, 1, -1, 1);
  c.params.beta = 1.03;
  ObstacleModel plain, strict;
  plain.shapes = strict.shapes = {Shape::Sphere(1.0)};
  strict.params = BarrierParams{};
  strict.params->beta = 2.0;
  SafetyFilter f(c, {Shape::Sphere(0.5)}, {plain, strict});
  std::vector<RobotPrimitiveState> robot{Planar({0, 0, 0}, {0, 0})};
  std::vector<ObstacleState> obs(2);
  obs[0].X_WO = obs[1].X_WO = Pose(Eigen::Vector3d(6, 0, 0), Eigen::Matrix3d::Identity());
  const FilterOutput& out = f.Step(robot, obs, Eigen::Vector2d(0, 0));
  ASSERT_EQ(out.num_pairs, 2);
  EXPECT_NEAR(out.pairs[0].h, 4.0 - 1.03, 1e-9);
  EXPECT_NEAR(out.pairs[1].h, 4.0 - 2.0, 1e-9);
}

TEST(SafetyFilter, ConfigValidationNamesField) {
  ObstacleModel o;
  o.shapes = {Shape::Sphere(1.0)};
  auto expect = [&](SafetyFilterConfig c, const std::string& needle) {
    try {
      SafetyFilter f(c, {Shape::Sphere(0.5)}, {o});
      ADD_FAILURE() << "no throw for " << needle;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  SafetyFilterConfig c = PlanarConfig(1, -1, 0, 1);
  expect(c, "u_min[0]");
  c = PlanarConfig(-1, 1, -1, 1);
  c.weights = Eigen::Vector2d(1, -2);
  expect(c, "weights[1]");
  c = PlanarConfig(-1, 1, -1, 1);
  c.u_max = Eigen::Vector3d(1, 1, 1);
  expect(c, "u_max");
  c = PlanarConfig(-1, 1, -1, 1);
  c.params.beta = 0;
  expect(c, "params.beta");
  c = PlanarConfig(-1, 1, -1, 1);
  o.params = BarrierParams{};
  o.params->gamma = -1;
  expect(c, "obstacles[0].gamma");
}

TEST(SafetyFilter, IterationLimitGivesFallbackCommandAndStatus) {
  // Solver non-convergence: a working-set cap of 1 cannot reach an optimum
  // with two active rows (two obstacles squeezing the robot) and an active
  // bound, so the QP stops at max_iterations and the filter falls back.
  SafetyFilterConfig c = PlanarConfig(-1, 1, 0.1, 1);
  c.qp.max_iterations = 1;
  c.qp.warm_start = false;
  ObstacleModel o;
  o.shapes = {Shape::Sphere(1.0)};
  SafetyFilter f(c, {Shape::Sphere(0.5)}, {o, o});
  std::vector<RobotPrimitiveState> robot{Planar({0, 0, 0}, {0, 0})};
  std::vector<ObstacleState> obs(2);
  obs[0].X_WO = Pose(Eigen::Vector3d(1.6, 0.4, 0), Eigen::Matrix3d::Identity());
  obs[0].v_WO = Eigen::Vector3d(-1, 0, 0);
  obs[1].X_WO = Pose(Eigen::Vector3d(1.6, -0.4, 0), Eigen::Matrix3d::Identity());
  obs[1].v_WO = Eigen::Vector3d(-1, 0, 0);
  const FilterOutput& out = f.Step(robot, obs, Eigen::Vector2d(3, 0));
  EXPECT_EQ(out.qp_status, QpStatus::kMaxIterations);
  EXPECT_EQ(out.status, FilterStatus::kFallback);
  EXPECT_TRUE(out.u.isApprox(f.fallback_command()));
  EXPECT_TRUE(out.u.isApprox(Eigen::Vector2d(0, 0.1)));  // the point of U nearest to zero
  EXPECT_EQ(out.max_slack, 0);
  // The same tick with the automatic cap is solved.
  SafetyFilterConfig c2 = c;
  c2.qp.max_iterations = 0;
  SafetyFilter g(c2, {Shape::Sphere(0.5)}, {o, o});
  EXPECT_NE(g.Step(robot, obs, Eigen::Vector2d(3, 0)).status, FilterStatus::kFallback);
}

TEST(SafetyFilter, ArbitraryInputNeverGivesNonFiniteCommand) {
  // 20000 ticks of random, partly non-finite, huge or degenerate input: the
  // command is always finite and inside U, and every non-finite input is
  // reported as invalid_input.
  SafetyFilterConfig c = PlanarConfig(-2, 2, -1, 3);
  c.params.k = 1.0;
  c.params.b = 1.0;
  ObstacleModel box;
  box.shapes = {Shape::Box(Eigen::Vector3d(1, 0.4, 2))};
  ObstacleModel ball;
  ball.shapes = {Shape::Sphere(0.7)};
  SafetyFilter f(c, {Shape::Sphere(0.5), Shape::Capsule(0.2, 1.0)}, {box, ball});
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(-1, 1);
  std::uniform_int_distribution<int> pick(0, 19);
  const double specials[] = {std::nan(""), kInf, -kInf, 1e300, -1e300, 1e-300, 0.0};
  auto value = [&](double scale, bool* nonfinite) {
    const int k = pick(rng);
    if (k < 7) {
      const double v = specials[k];
      if (!std::isfinite(v)) *nonfinite = true;
      return v;
    }
    return scale * U(rng);
  };
  int invalid = 0, seen_nonfinite = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    bool nonfinite = false;
    const bool garbage = trial % 2 == 0;  // half the ticks are clean, to reach the solver
    auto v = [&](double scale) {
      if (!garbage) return scale * U(rng);
      return value(scale, &nonfinite);
    };
    std::vector<RobotPrimitiveState> robot{Planar({v(3), v(3), 0}, {v(2), v(2)}), Planar({v(3), v(3), 0}, {0, 0})};
    std::vector<ObstacleState> obs(2);
    for (ObstacleState& o : obs) {
      o.X_WO = Pose(Eigen::Vector3d(v(3), v(3), 0), Eigen::Matrix3d::Identity());
      o.v_WO = Eigen::Vector3d(v(10), v(10), 0);
      const double a = v(0.5), b = v(0.5);
      o.Sigma_p << a * a, 0.3 * a * b, 0, 0.3 * a * b, b * b, 0, 0, 0, 1e-6;
      if (trial % 7 == 0) o.Sigma_p(0, 0) = -1;  // not a covariance
    }
    const Eigen::Vector2d u_ref(v(5), v(5));
    const FilterOutput& out = f.Step(robot, obs, u_ref);
    ASSERT_TRUE(out.u.allFinite()) << "trial " << trial;
    EXPECT_TRUE((out.u.array() >= Eigen::Array2d(-2, -1) - 1e-9).all() &&
                (out.u.array() <= Eigen::Array2d(2, 3) + 1e-9).all())
        << "trial " << trial << ": u = " << out.u.transpose();
    for (int p = 0; p < out.num_pairs; ++p) {
      EXPECT_FALSE(std::isnan(out.pairs[p].h)) << "trial " << trial;
    }
    if (nonfinite) {
      ++seen_nonfinite;
      EXPECT_EQ(out.status, FilterStatus::kInvalidInput) << "trial " << trial;
    }
    invalid += out.status == FilterStatus::kInvalidInput;
  }
  EXPECT_GT(seen_nonfinite, 5000);
  EXPECT_LT(invalid, 15000);  // the clean half is not rejected
}

}  // namespace
}  // namespace tvcbf
