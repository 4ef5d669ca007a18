#include "tvcbf/filter/safety_filter.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "tvcbf/barrier/states.h"
#include "tvcbf/common/check.h"
#include "tvcbf/kinematics/serial_chain.h"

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
  // A non-finite robot state through PlanarRobotStates: a status, not an exception.
  PlanarRobotStates({Eigen::Vector3d::Zero()}, Eigen::Vector3d(std::nan(""), 0, 0), Eigen::Vector3d::Zero(), robot);
  const FilterOutput& bad = f.Step(robot, obs, Eigen::Vector2d(1, 0));
  EXPECT_EQ(bad.status, FilterStatus::kInvalidInput);
  EXPECT_TRUE(bad.u.isApprox(Eigen::Vector2d(0, 0.2)));
  PlanarRobotStates({Eigen::Vector3d(0, 0, 0)}, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, std::nan("")), robot);
  EXPECT_EQ(f.Step(robot, obs, Eigen::Vector2d(1, 0)).status, FilterStatus::kInvalidInput);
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

// k > 0 with a zero covariance does nothing (psi_D is the mean): the output counts
// such obstacles, per obstacle's own k, and the rows equal those of k = 0.
TEST(SafetyFilter, CountsKWithoutCovariance) {
  SafetyFilterConfig c = PlanarConfig(-1, 1, -1, 1);
  c.params.k = 1.0;
  ObstacleModel a, b;
  a.shapes = b.shapes = {Shape::Sphere(1.0)};
  b.params = BarrierParams{};
  b.params->k = 0;  // k = 0 on the second obstacle: never counted
  SafetyFilter f(c, {Shape::Sphere(0.5)}, {a, b});
  std::vector<RobotPrimitiveState> robot{Planar({0, 0, 0}, {0, 0})};
  std::vector<ObstacleState> obs(2);
  obs[0].X_WO = Pose(Eigen::Vector3d(3, 0, 0), Eigen::Matrix3d::Identity());
  obs[1].X_WO = Pose(Eigen::Vector3d(-3, 0, 0), Eigen::Matrix3d::Identity());
  obs[0].v_WO = Eigen::Vector3d(-1, 0, 0);
  EXPECT_EQ(f.Step(robot, obs, Eigen::Vector2d(1, 0)).num_k_without_covariance, 1);
  const double h_zero = f.output().pairs[0].h;
  obs[0].Sigma_p = 0.01 * Eigen::Matrix3d::Identity();
  EXPECT_EQ(f.Step(robot, obs, Eigen::Vector2d(1, 0)).num_k_without_covariance, 0);
  EXPECT_LT(f.output().pairs[0].h, h_zero);  // the covariance moves psi_D towards the robot
  // Invalid input resets the count (fallback tick).
  obs[0].Sigma_p.setZero();
  obs[0].v_WO.x() = NAN;
  EXPECT_EQ(f.Step(robot, obs, Eigen::Vector2d(1, 0)).num_k_without_covariance, 0);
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

// 20000 ticks of random, partly non-finite, huge or degenerate input: the
// command is always finite and inside U, and every non-finite input is
// reported as invalid_input. with_self_pair: plus a self-collision row
// between the two robot primitives.
void ArbitraryInputNeverGivesNonFiniteCommand(bool with_self_pair) {
  SafetyFilterConfig c = PlanarConfig(-2, 2, -1, 3);
  if (with_self_pair) c.self_pairs = {{1, 0}};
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
    for (const SelfPairBarrier& sb : out.self) {
      EXPECT_FALSE(std::isnan(sb.h)) << "trial " << trial;
      EXPECT_TRUE(sb.grad_a.allFinite() && sb.grad_b.allFinite()) << "trial " << trial;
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

TEST(SafetyFilter, ArbitraryInputNeverGivesNonFiniteCommand) { ArbitraryInputNeverGivesNonFiniteCommand(false); }

TEST(SafetyFilterSelfCollision, ArbitraryInputNeverGivesNonFiniteCommand) {
  ArbitraryInputNeverGivesNonFiniteCommand(true);
}

// ------------------------------------------------------------------ self-collision rows

// A 3-joint serial chain with links of length 1 along their frame x (frame
// k + 1 sits at x = 1 of frame k), revolute about the given axes.
ChainModel ThreeJointChain(const std::array<Eigen::Vector3d, 3>& axes) {
  ChainModel chain("base");
  int parent = 0;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d offset = i == 0 ? Eigen::Vector3d::Zero() : Eigen::Vector3d(1, 0, 0);
    ChainJoint j{"j" + std::to_string(i), JointType::kRevolute, axes[static_cast<size_t>(i)], {}, -1};
    parent = chain.AddJointFrame("l" + std::to_string(i + 1), parent, Pose(offset, Eigen::Matrix3d::Identity()), j);
  }
  return chain;
}

Pose At(double x, double y, double z) { return Pose(Eigen::Vector3d(x, y, z), Eigen::Matrix3d::Identity()); }

// Primitive states (pose, origin velocity J u_prev, Jacobian) at q.
void RobotStates(const RobotModel& model, RobotData& data, const Eigen::VectorXd& q,
                 std::vector<RobotPrimitiveState>& robot) {
  ForwardKinematics(model, data, q);
  robot.resize(static_cast<size_t>(model.num_primitives()));
  for (int i = 0; i < model.num_primitives(); ++i) {
    RobotPrimitiveState& r = robot[static_cast<size_t>(i)];
    r.J.resize(6, model.chain.nq());
    PrimitiveJacobian(model, data, i, r.J);
    r.state.X_WR = data.X_WP[static_cast<size_t>(i)];
    r.state.v_WR.setZero();
  }
}

double SelfAlpha(const RobotModel& model, RobotData& data, const Eigen::VectorXd& q, const SelfCollisionPair& sp) {
  ForwardKinematics(model, data, q);
  const ScalingResult r = ComputeScaling(model.shapes[static_cast<size_t>(sp.a)], data.X_WP[static_cast<size_t>(sp.a)],
                                         model.shapes[static_cast<size_t>(sp.b)], data.X_WP[static_cast<size_t>(sp.b)]);
  EXPECT_TRUE(r.ok());
  return r.alpha;
}

SafetyFilterConfig BoxConfig(int n, double u_abs) {
  SafetyFilterConfig c;
  c.num_inputs = n;
  c.u_min = Eigen::VectorXd::Constant(n, -u_abs);
  c.u_max = Eigen::VectorXd::Constant(n, u_abs);
  return c;
}

// The self row's dh/dq (the filter's QP row) against central differences of
// alpha* over q on a spatial 3-joint chain, for capsule-capsule and
// sphere-capsule pairs in both orders; the rows follow the obstacle rows.
TEST(SafetyFilterSelfCollision, RowIsFiniteDifferenceGradientOfAlpha) {
  RobotModel model(ThreeJointChain({Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY(), Eigen::Vector3d(0.3, 0.5, 0.8)}));
  const Eigen::Matrix3d tilt = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  model.AddPrimitive(Shape::Capsule(0.1, 0.8), 1, At(0.5, 0, 0), "link1");
  model.AddPrimitive(Shape::Capsule(0.08, 0.8), 2, At(0.5, 0, 0), "link2");
  model.AddPrimitive(Shape::Capsule(0.1, 0.7), 3, Pose(Eigen::Vector3d(0.5, 0.05, 0), tilt), "link3");
  model.AddPrimitive(Shape::Sphere(0.15), 3, At(1.0, 0, 0.1), "tip");
  RobotData data(model);
  SafetyFilterConfig c = BoxConfig(3, 1.0);
  c.self_pairs = {{0, 2}, {3, 0}, {1, 3}};
  c.self_gamma = 2.5;
  c.self_beta = 1.1;
  ObstacleModel far;
  far.shapes = {Shape::Sphere(0.3)};
  SafetyFilter f(c, model.shapes, {far});
  ASSERT_EQ(f.num_pairs(), 4);
  ASSERT_EQ(f.num_self_pairs(), 3);
  ASSERT_EQ(f.num_rows(), 7);
  // The same filter without self pairs: the obstacle rows must be untouched.
  SafetyFilter plain(BoxConfig(3, 1.0), model.shapes, {far});
  std::vector<ObstacleState> obs(1);
  obs[0].X_WO = At(10, 10, 10);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-2.5, 2.5);
  std::vector<RobotPrimitiveState> robot;
  int checked = 0;
  // Folded configurations with link 3 or the tip near link 1 (alpha* of
  // about 1.06, 1.14 / 1.21, 1.32 / 0.91: overlapping), then random ones.
  const Eigen::Vector3d folded[] = {{0.3, -3.0, -0.5}, {-0.5, -1.75, -3.0}, {0.1, -2.25, -2.5}};
  for (int trial = 0; trial < 15; ++trial) {
    const Eigen::VectorXd q = trial < 3 ? folded[trial] : Eigen::Vector3d(U(rng), U(rng), U(rng));
    RobotStates(model, data, q, robot);
    const Eigen::VectorXd u_ref = Eigen::Vector3d(0.2, -0.1, 0.3);
    const FilterOutput& out = f.Step(robot, obs, u_ref);
    ASSERT_TRUE(out.status == FilterStatus::kOk || out.status == FilterStatus::kRelaxed) << FilterStatusName(out.status);
    ASSERT_EQ(out.num_self_pairs, 3);
    ASSERT_EQ(out.self.size(), 3u);
    ASSERT_EQ(out.active.size(), 7u);
    const FilterOutput& ref = plain.Step(robot, obs, u_ref);
    ASSERT_EQ(ref.num_pairs, out.num_pairs);
    EXPECT_EQ(ref.active.size(), 4u);
    for (int p = 0; p < out.num_pairs; ++p) EXPECT_EQ(ref.pairs[p].h, out.pairs[p].h);
    for (int s = 0; s < 3; ++s) {
      const SelfCollisionPair& sp = c.self_pairs[static_cast<size_t>(s)];
      const SelfPairBarrier& sb = out.self[static_cast<size_t>(s)];
      ASSERT_EQ(sb.status, PairStatus::kOk);
      EXPECT_NEAR(sb.h, sb.alpha - 1.1, 1e-15);
      const int row = f.num_pairs() + s;
      EXPECT_NEAR(f.barrier_bounds()[row], -2.5 * sb.h, 1e-12);
      const Eigen::RowVectorXd C = f.barrier_rows().row(row);
      const Eigen::RowVectorXd expected = sb.grad_a.transpose() * robot[static_cast<size_t>(sp.a)].J +
                                          sb.grad_b.transpose() * robot[static_cast<size_t>(sp.b)].J;
      EXPECT_LE((C - expected).cwiseAbs().maxCoeff(), 1e-12);
      if (sb.alpha < 0.2) continue;  // near coincident origins alpha* is not smooth
      const double eps = 1e-5;
      Eigen::RowVectorXd fd(3);
      for (int j = 0; j < 3; ++j) {
        Eigen::VectorXd qp = q, qm = q;
        qp[j] += eps;
        qm[j] -= eps;
        fd[j] = (SelfAlpha(model, data, qp, sp) - SelfAlpha(model, data, qm, sp)) / (2 * eps);
      }
      EXPECT_NEAR(C[0], 0, 1e-9) << "a base rotation moves both primitives rigidly";
      EXPECT_LE((C - fd).cwiseAbs().maxCoeff(), 1e-6 * std::max(1.0, fd.cwiseAbs().maxCoeff()))
          << "trial " << trial << " pair " << s << "\nrow " << C << "\nfd  " << fd;
      ++checked;
    }
  }
  EXPECT_GE(checked, 40);
  // Unset self_gamma / self_beta take the global parameters.
  SafetyFilterConfig d = BoxConfig(3, 1.0);
  d.params.gamma = 3.0;
  d.params.beta = 1.2;
  d.self_pairs = {{0, 2}};
  SafetyFilter g(d, model.shapes, {});
  EXPECT_EQ(*g.config().self_gamma, 3.0);
  EXPECT_EQ(*g.config().self_beta, 1.2);
}

struct FoldResult {
  double min_alpha = kInf;
  double min_h = kInf;
  double final_q2 = 0;
  int relaxed = 0, fallback = 0, active = 0;
};

// A 3-link planar arm (revolute about z, links of length 1 in the x-y plane)
// with capsules on links 1 and 3, driven by u_ref = 2 (q_goal - q) from an
// open pose towards a fold that lays link 3 across link 1. q += dt u.
FoldResult FoldArm(bool with_self_pairs) {
  RobotModel model(ThreeJointChain({Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitZ()}));
  model.AddPrimitive(Shape::Capsule(0.1, 0.8), 1, At(0.5, 0, 0), "link1");
  model.AddPrimitive(Shape::Capsule(0.1, 0.8), 3, At(0.5, 0, 0), "link3");
  RobotData data(model);
  SafetyFilterConfig c = BoxConfig(3, 1.0);
  if (with_self_pairs) c.self_pairs = {{0, 1}};
  c.self_gamma = 5.0;  // a fast approach, so that the barrier is reached within the run
  SafetyFilter f(c, model.shapes, {});
  const Eigen::Vector3d q_goal(0, 2.5, 2.5);
  Eigen::VectorXd q = Eigen::Vector3d(0, 0.5, 0.5);
  std::vector<RobotPrimitiveState> robot;
  const std::vector<ObstacleState> none;
  const double dt = 0.01;
  FoldResult fr;
  for (int t = 0; t < 400; ++t) {
    RobotStates(model, data, q, robot);
    const Eigen::VectorXd u_ref = (2.0 * (q_goal - q)).cwiseMax(-1.0).cwiseMin(1.0);
    const FilterOutput& out = f.Step(robot, none, u_ref);
    fr.relaxed += out.status == FilterStatus::kRelaxed;
    fr.fallback += out.status == FilterStatus::kFallback || out.status == FilterStatus::kInvalidInput;
    if (with_self_pairs) {
      fr.min_h = std::min(fr.min_h, out.self[0].h);
      fr.active += out.active.at(0) != 0;
    }
    q += dt * out.u;
    fr.min_alpha = std::min(fr.min_alpha, SelfAlpha(model, data, q, {0, 1}));
  }
  fr.final_q2 = q[2];
  return fr;
}

TEST(SafetyFilterSelfCollision, FoldingArmStaysSeparatedOnlyWithSelfRows) {
  const FoldResult free = FoldArm(false);
  EXPECT_LT(free.min_alpha, 1.0) << "without self rows link 3 was expected to pass through link 1";
  const FoldResult safe = FoldArm(true);
  EXPECT_GE(safe.min_alpha, 1.0) << "self rows let link 3 touch link 1";
  EXPECT_GE(safe.min_h, -1e-3);
  EXPECT_GT(safe.active, 50) << "the self row should bind for much of the run";
  EXPECT_LT(safe.min_alpha, 1.1) << "the arm should come close to the barrier (h -> 0)";
  EXPECT_EQ(safe.relaxed, 0);
  EXPECT_EQ(safe.fallback, 0);
  EXPECT_GT(safe.final_q2, 1.0) << "the arm should still fold as far as the barrier allows";
}

// A failed alpha* solve on a self pair is treated as the obstacle pairs'
// failures are: kScalingFailed, alpha = 0, h = -beta, zero gradients, a
// finite command, never NaN.
TEST(SafetyFilterSelfCollision, ScalingFailureIsConservativeAndFinite) {
  SafetyFilterConfig c = PlanarConfig(-1, 1, -1, 1);
  c.scaling.max_iterations = 1;
  c.scaling.fallback_to_interior_point = false;
  c.scaling.closed_form = false;  // the closed form would solve the box pair exactly
  c.self_pairs = {{0, 1}};
  SafetyFilter f(c, {Shape::Box({1, 0.5, 0.3}), Shape::Box({0.4, 0.7, 0.2})}, {});
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 1, 1).normalized()).toRotationMatrix();
  std::vector<RobotPrimitiveState> robot{Planar({0, 0, 0}, {0, 0}), Planar({2.1, 0.3, 0.1}, {0, 0})};
  robot[1].state.X_WR = Pose(robot[1].state.X_WR.translation(), R);
  robot[1].J.setZero();
  const FilterOutput& out = f.Step(robot, {}, Eigen::Vector2d(0.5, 0.2));
  ASSERT_EQ(out.self.size(), 1u);
  ASSERT_EQ(out.self[0].status, PairStatus::kScalingFailed)
      << "the check needs a failing solve: raise the difficulty if the ray cast converged in one iteration";
  EXPECT_EQ(out.self[0].alpha, 0);
  EXPECT_EQ(out.self[0].h, -c.params.beta);
  EXPECT_TRUE(out.self[0].grad_a.isZero() && out.self[0].grad_b.isZero());
  EXPECT_TRUE(out.u.allFinite());
  EXPECT_TRUE(f.barrier_rows().allFinite());
  EXPECT_FALSE(std::isnan(f.barrier_bounds()[0]));
  EXPECT_EQ(out.status, FilterStatus::kRelaxed);  // 0 >= gamma beta: only the slack meets it
  EXPECT_EQ(out.active.size(), 1u);
}

TEST(SafetyFilterSelfCollision, ConfigValidationExactMessages) {
  auto message = [](const SafetyFilterConfig& c) -> std::string {
    try {
      SafetyFilter f(c, {Shape::Sphere(0.5), Shape::Capsule(0.1, 0.5)}, {});
    } catch (const InputError& e) {
      return e.what();
    }
    return "no throw";
  };
  SafetyFilterConfig c = PlanarConfig(-1, 1, -1, 1);
  c.self_pairs = {{0, 2}};
  EXPECT_EQ(message(c), "safety_filter.self_pairs[0].b must be in [0, 2) (a robot primitive), got 2");
  c.self_pairs = {{0, 1}, {-1, 0}};
  EXPECT_EQ(message(c), "safety_filter.self_pairs[1].a must be in [0, 2) (a robot primitive), got -1");
  c.self_pairs = {{1, 0}, {1, 1}};
  EXPECT_EQ(message(c), "safety_filter.self_pairs[1] must pair two different primitives, got a = b = 1");
  c.self_pairs = {{0, 1}};
  c.self_gamma = 0.0;
  EXPECT_EQ(message(c), "safety_filter.self_gamma must be finite and > 0, got 0");
  c.self_gamma.reset();
  c.self_beta = -1.0;
  EXPECT_EQ(message(c), "safety_filter.self_beta must be finite and > 0, got -1");
  c.self_beta = std::nan("");
  EXPECT_EQ(message(c), "safety_filter.self_beta must be finite and > 0, got nan");
  c.self_beta.reset();
  EXPECT_EQ(message(c), "no throw");
}

}  // namespace
}  // namespace tvcbf
