// Exact culling of far pairs (SafetyFilterConfig::cull_far_pairs): the bounds
// it relies on hold for random pairs, and on random cluttered scenes the
// culled filter's command and status equal the unculled filter's.
#include "tvcbf/filter/safety_filter.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <gtest/gtest.h>

#include "test_rng.h"

namespace tvcbf {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

using testing::Rng;
using testing::ScenesFor;

Shape RandomShape(Rng& r, int type) {
  switch (type) {
    case 0: return Shape::Sphere(r.U(0.05, 0.6));
    case 1: return Shape::Capsule(r.U(0.03, 0.3), r.U(0.1, 1.0));
    case 2: return Shape::Box({r.U(0.1, 1.2), r.U(0.1, 1.2), r.U(0.1, 1.2)});
    case 3: return Shape::Cylinder(r.U(0.05, 0.5), r.U(0.1, 1.0));
    case 4: return Shape::Ellipsoid({r.U(0.1, 0.7), r.U(0.1, 0.7), r.U(0.1, 0.7)});
    case 5: return Shape::Cone(r.U(0.2, 1.0), r.U(0.2, 1.2));
    case 6: {
      // A random polytope around the origin: the box's faces tilted.
      Eigen::MatrixXd A(8, 3);
      Eigen::VectorXd b(8);
      const Eigen::Vector3d dirs[8] = {{1, 1, 1}, {1, 1, -1}, {1, -1, 1}, {1, -1, -1},
                                       {-1, 1, 1}, {-1, 1, -1}, {-1, -1, 1}, {-1, -1, -1}};
      for (int i = 0; i < 8; ++i) {
        A.row(i) = (dirs[i] + 0.3 * r.Vec(1.0)).transpose();
        b[i] = r.U(0.1, 0.6);
      }
      return Shape::Polytope(A, b);
    }
    default: {
      Eigen::MatrixXd C(4, 2);
      C << 1, 0, 0, 1, -1, 0, 0, -1;
      C += 0.2 * Eigen::MatrixXd::Random(4, 2);
      Eigen::VectorXd d(4);
      for (int i = 0; i < 4; ++i) d[i] = r.U(0.1, 0.5);
      return Shape::PaddedPolygon(C, d, r.U(0.02, 0.2));
    }
  }
}

// ---------------------------------------------------------------------------
// 1. The bounds: alpha* in [|z| / R(s), |z| / rho(s)], |n| <= 1 / rho(s), the
//    rotational gradient parts <= |n| alpha tau, and the inscribed radius.

TEST(CullBounds, InscribedRadiusOfRandomShapes) {
  Rng r(11);
  for (int type = 0; type < 8; ++type) {
    for (int trial = 0; trial < 20; ++trial) {
      const Shape s = RandomShape(r, type);
      const double rho = s.inscribed_radius();
      ASSERT_GT(rho, 0) << s.type_name();
      ASSERT_LE(rho, s.bounding_radius() * (1 + 1e-12)) << s.type_name();
      // Every point of the ball is inside (gauge <= 1); the minimum of the
      // support function over sampled directions comes down to rho.
      double min_support = kInf;
      for (int k = 0; k < 4000; ++k) {
        const Eigen::Vector3d u = r.Dir();
        EXPECT_LE(s.Gauge(rho * u), 1 + 1e-9) << s.type_name();
        min_support = std::min(min_support, u.dot(s.Support(u)));
      }
      // Axis and face-normal directions (where the minimum sits for most types).
      std::vector<Eigen::Vector3d> dirs = {Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitX(),
                                           Eigen::Vector3d::UnitY(), -Eigen::Vector3d::UnitY(),
                                           Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitZ()};
      for (const auto& nrm : s.normals()) dirs.push_back(nrm.normalized());
      if (s.type() == ShapeType::kCone) {
        // The lateral normal: (sin(a), cos(a)) in (axis, radial), pointing back.
        const double a = s.half_angle();
        dirs.push_back(Eigen::Vector3d(-std::sin(a), std::cos(a), 0));
      }
      for (const auto& u : dirs) min_support = std::min(min_support, u.dot(s.Support(u)));
      EXPECT_NEAR(min_support, rho, 1e-6 * s.bounding_radius() + 0.02 * rho) << s.type_name();
      EXPECT_GE(min_support, rho * (1 - 1e-9)) << s.type_name();
    }
  }
  // Closed forms.
  EXPECT_DOUBLE_EQ(Shape::Sphere(0.7).inscribed_radius(), 0.7);
  EXPECT_DOUBLE_EQ(Shape::Capsule(0.2, 1.0).inscribed_radius(), 0.2);
  EXPECT_DOUBLE_EQ(Shape::Cylinder(0.5, 0.4).inscribed_radius(), 0.2);
  EXPECT_DOUBLE_EQ(Shape::Box({0.4, 1.0, 2.0}).inscribed_radius(), 0.2);
  EXPECT_NEAR(Shape::Ellipsoid({0.3, 0.9, 0.5}).inscribed_radius(), 0.3, 1e-12);
  EXPECT_NEAR(Shape::Cone(1.0, 0.3).inscribed_radius(), std::min(0.25, 0.75 * std::sin(0.3)), 1e-15);
}

TEST(CullBounds, ScalingAndGradientBoundsHoldForRandomPairs) {
  Rng r(12);
  int checked = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const Shape A = RandomShape(r, r.I(0, 7));
    const Shape B = RandomShape(r, r.I(0, 7));
    const double s = r.I(0, 1) ? 1.0 : r.U(1.0, 3.0);
    const Pose X_A(r.Vec(1.0), r.Rot());
    const double dist = r.U(0.05, 1.0) * std::pow(10.0, r.U(0, 1.5));
    const Pose X_B(X_A.translation() + dist * r.Dir(), r.Rot());
    const ScalingResult res = ComputeScaling(A, X_A, 1.0, B, X_B, s);
    if (!res.ok()) continue;
    ++checked;
    const double z = (X_B.translation() - X_A.translation()).norm();
    const double R = A.bounding_radius() + s * B.bounding_radius();
    const double rho = A.inscribed_radius() + s * B.inscribed_radius();
    const std::string what = std::string(A.type_name()) + " x " + std::string(B.type_name());
    EXPECT_GE(res.alpha, z / R * (1 - 1e-9)) << what;
    EXPECT_LE(res.alpha, z / rho * (1 + 1e-9)) << what;
    const double n = res.grad_B.head<3>().norm();
    EXPECT_LE(n, (1 + 1e-6) / rho) << what;
    EXPECT_LE(res.grad_A.head<3>().norm(), (1 + 1e-6) / rho) << what;
    EXPECT_LE(res.grad_A.tail<3>().norm(), n * res.alpha * internal::TorqueArm(A) * (1 + 1e-9) + 1e-12) << what;
    EXPECT_LE(res.grad_B.tail<3>().norm(), n * res.alpha * s * internal::TorqueArm(B) * (1 + 1e-9) + 1e-12) << what;
  }
  EXPECT_GT(checked, 2900);
}

TEST(CullBounds, LambdaMaxBoundIsAnUpperBound) {
  Rng r(13);
  for (int t = 0; t < 1000; ++t) {
    Eigen::Matrix3d M = Eigen::Matrix3d::Random();
    const Eigen::Matrix3d S = 0.1 * (M * M.transpose());
    const double lmax = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(S).eigenvalues().maxCoeff();
    EXPECT_GE(internal::LambdaMaxBound(S), lmax * (1 - 1e-12));
  }
  EXPECT_DOUBLE_EQ(internal::LambdaMaxBound(Eigen::Vector3d(1, 4, 2).asDiagonal()), 4.0);
  EXPECT_EQ(internal::LambdaMaxBound(-Eigen::Matrix3d::Identity()), 0.0);
}

// The whole row bound of the header comment against EvaluatePair, including
// psi_D (k > 0) and the inflation (b > 0) in both modes.
TEST(CullBounds, RowBoundHoldsAgainstEvaluatePair) {
  Rng r(14);
  int checked = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const Shape A = RandomShape(r, r.I(0, 2));
    const Shape B = RandomShape(r, r.I(0, 7));
    PairOptions opt;
    opt.params.k = r.I(0, 1) ? 0.0 : r.U(0.5, 3.0);
    opt.params.b = r.I(0, 1) ? 0.0 : r.U(0.5, 2.0);
    opt.params.gamma = r.U(0.3, 3.0);
    opt.inflation = r.I(0, 1) ? InflationMode::kRightHandSide : InflationMode::kWholeConstraint;
    opt.danger = r.I(0, 1) ? DangerMode::kPaper : DangerMode::kExact;
    opt.dhdt = r.I(0, 1) ? DhDtMode::kAnalytic : DhDtMode::kStatic;
    opt.rotation = r.I(0, 1) ? RotationMode::kFull : RotationMode::kClearance;
    PrimitiveState rs;
    rs.X_WR = Pose(r.Vec(1.0), r.Rot());
    rs.v_WR = r.Vec(1.0);
    ObstacleState os;
    os.X_WO = Pose(rs.X_WR.translation() + r.U(0.5, 15.0) * r.Dir(), r.Rot());
    os.v_WO = r.Vec(2.0);
    os.w_WO = r.Vec(1.0);
    const Eigen::Matrix3d M = r.U(0.0, 0.3) * Eigen::Matrix3d::Random();
    os.Sigma_p = M * M.transpose() + 1e-4 * Eigen::Matrix3d::Identity();
    const PairBarrier pb = EvaluatePair(A, rs, B, os, opt);
    if (pb.status != PairStatus::kOk) continue;
    ++checked;
    const double z0 = (os.X_WO.translation() - rs.X_WR.translation()).norm();
    const double delta = opt.params.k * std::sqrt(internal::LambdaMaxBound(os.Sigma_p));
    const double s_l = opt.inflation == InflationMode::kWholeConstraint ? pb.s_a : 1.0;
    const double zl = std::max(0.0, z0 - delta), zu = z0 + delta;
    const double alpha_lb = zl / (A.bounding_radius() + pb.s_a * B.bounding_radius());
    const double N = 1.0 / (A.inscribed_radius() + s_l * B.inscribed_radius());
    EXPECT_LE((pb.p_D - os.X_WO.translation()).norm(), delta * (1 + 1e-12) + 1e-15);
    EXPECT_GE(pb.alpha, alpha_lb * (1 - 1e-9));
    EXPECT_LE(pb.alpha_lhs, zu * N * (1 + 1e-9));
    // kClearance scales the rotational term by min(1, beta / alpha_l).
    const double a_rot = opt.rotation == RotationMode::kClearance ? std::min(zu * N, opt.params.beta) : zu * N;
    const double dhdt_ub = opt.dhdt == DhDtMode::kStatic
                               ? 0.0
                               : N * (os.v_WO.norm() + a_rot * s_l * internal::TorqueArm(B) * os.w_WO.norm());
    EXPECT_LE(std::abs(pb.dhdt), dhdt_ub * (1 + 1e-6) + 1e-15);
    EXPECT_LE(pb.grad_robot.head<3>().norm(), N * (1 + 1e-6));
    EXPECT_LE(pb.grad_robot.tail<3>().norm(), N * zu * N * internal::TorqueArm(A) * (1 + 1e-6) + 1e-15);
  }
  EXPECT_GT(checked, 2500);
}

// ---------------------------------------------------------------------------
// 2. Random cluttered scenes: culled vs unculled filter.

struct Scene {
  SafetyFilterConfig config;
  std::vector<Shape> robot_shapes;
  std::vector<ObstacleModel> models;
  std::vector<RobotPrimitiveState> robot;
  std::vector<ObstacleState> obstacles;
  std::vector<Eigen::Vector3d> robot_offsets;
  Eigen::VectorXd u_ref;
};

enum class RobotKind { kPlanar, kArm };

struct SceneOptions {
  RobotKind robot = RobotKind::kPlanar;
  bool far = true;        // obstacles at 2..25 m (else 0.3..8 m)
  bool bounded = true;    // all input bounds finite
  bool threat = false;    // one obstacle close and fast: relaxed ticks
  bool far_field = false; // random class_k, rotation, gamma2 and faster spin (docs/spinning.md)
  bool pose = false;      // danger pose / pose_exact with orientation covariances (drawn last)
  RelaxationMode relaxation = RelaxationMode::kHardBounds;
};

Scene MakeScene(Rng& r, const SceneOptions& so) {
  Scene sc;
  SafetyFilterConfig& c = sc.config;
  const bool planar = so.robot == RobotKind::kPlanar;
  const int n = planar ? 2 : 7;
  c.num_inputs = n;
  c.relaxation = so.relaxation;
  const double ub = r.U(0.5, 2.0);
  c.u_min = Eigen::VectorXd::Constant(n, -ub);
  c.u_max = Eigen::VectorXd::Constant(n, ub);
  if (!so.bounded) {
    c.u_min[0] = -kInf;
    c.u_max[n - 1] = kInf;
  }
  c.params.gamma = r.U(0.5, 3.0);
  c.params.k = r.I(0, 1) ? 0.0 : r.U(0.5, 2.0);
  c.params.b = r.I(0, 1) ? 0.0 : r.U(0.5, 1.5);
  c.inflation = r.I(0, 1) ? InflationMode::kRightHandSide : InflationMode::kWholeConstraint;
  c.danger = r.I(0, 3) == 0 ? DangerMode::kExact : DangerMode::kPaper;
  c.dhdt = r.I(0, 4) == 0 ? DhDtMode::kStatic : DhDtMode::kAnalytic;
  if (so.far_field) {
    c.class_k = static_cast<ClassKMode>(r.I(0, 2));
    c.rotation = r.I(0, 1) ? RotationMode::kClearance : RotationMode::kFull;
    c.params.gamma2 = std::pow(10.0, r.U(-2.0, 1.0));
  }
  // Robot.
  const int P = planar ? r.I(1, 3) : r.I(3, 7);
  for (int i = 0; i < P; ++i) {
    sc.robot_shapes.push_back(planar ? Shape::Sphere(r.U(0.2, 0.6)) : RandomShape(r, r.I(0, 2)));
    RobotPrimitiveState rp;
    const Eigen::Vector3d off = planar ? Eigen::Vector3d(r.U(-0.5, 0.5), r.U(-0.5, 0.5), 0) : r.Vec(0.5);
    sc.robot_offsets.push_back(off);
    rp.state.X_WR = Pose(off, planar ? Eigen::Matrix3d::Identity() : r.Rot());
    rp.J = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, n);
    if (planar) {
      rp.J(0, 0) = 1;
      rp.J(1, 1) = 1;
    } else {
      for (int a = 0; a < 6; ++a) {
        for (int b = 0; b < n; ++b) rp.J(a, b) = 0.3 * r.N();
      }
    }
    rp.state.v_WR = rp.J.topRows<3>() * Eigen::VectorXd::Constant(n, 0.2);
    sc.robot.push_back(rp);
  }
  // Obstacles: 20..200 primitives in bodies of 1..5.
  const int target = r.I(20, 200);
  int prims = 0;
  while (prims < target) {
    ObstacleModel m;
    const int count = std::min(r.I(1, 5), target - prims);
    for (int l = 0; l < count; ++l) {
      m.shapes.push_back(RandomShape(r, r.I(0, 7)));
      m.X_OP.push_back(Pose(r.Vec(0.4), r.Rot()));
    }
    prims += count;
    ObstacleState os;
    const double dist = so.far ? r.U(2.0, 25.0) : r.U(0.3, 8.0);
    Eigen::Vector3d dir = r.Dir();
    if (planar) dir.z() = 0.2 * dir.z();
    os.X_WO = Pose(dist * dir.normalized(), r.Rot());
    os.v_WO = r.Vec(r.U(0.0, 1.5));
    os.w_WO = r.Vec(so.far_field ? r.U(0.0, 3.0) : r.U(0.0, 1.0));
    const Eigen::Matrix3d M = r.U(0.0, 0.2) * Eigen::Matrix3d::Random();
    os.Sigma_p = M * M.transpose();
    os.Sigma_p = 0.5 * (os.Sigma_p + os.Sigma_p.transpose()).eval();
    sc.models.push_back(m);
    sc.obstacles.push_back(os);
  }
  if (so.threat) {
    ObstacleModel m;
    m.shapes = {Shape::Sphere(0.5)};
    ObstacleState os;
    const Eigen::Vector3d dir = Eigen::Vector3d(1, 0.1, 0).normalized();
    os.X_WO = Pose(1.4 * dir, Eigen::Matrix3d::Identity());
    os.v_WO = -12.0 * dir;
    sc.models.push_back(m);
    sc.obstacles.push_back(os);
  }
  sc.u_ref = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < n; ++i) sc.u_ref[i] = 1.5 * r.N();
  if (so.pose) {
    // The pose danger modes: a joint 6-D covariance per body (position ~0.1 m,
    // orientation up to ~0.3 rad, correlated), primitives offset by X_OP so
    // the lever arm enlarges their position uncertainty.
    c.danger = r.I(0, 2) == 0 ? DangerMode::kPoseExact : DangerMode::kPose;
    c.params.k = r.U(0.5, 2.0);
    for (ObstacleState& os : sc.obstacles) {
      Eigen::Matrix<double, 6, 6> B;
      for (int a = 0; a < 6; ++a) {
        for (int b = 0; b < 6; ++b) B(a, b) = (a < 3 ? 0.08 : 0.2) * r.N();
      }
      const Eigen::Matrix<double, 6, 6> S = B * B.transpose();
      os.Sigma_p = S.topLeftCorner<3, 3>();
      os.Sigma_ptheta = S.topRightCorner<3, 3>();
      os.Sigma_theta = S.bottomRightCorner<3, 3>();
    }
  }
  return sc;
}

struct Tally {
  long culled = 0, pairs = 0, relaxed = 0, resolves = 0, ticks = 0;
};

// Runs the scene for a few ticks with both filters and compares them.
void CompareOnScene(Scene sc, Tally* tally, const std::string& what) {
  SafetyFilterConfig on = sc.config, off = sc.config;
  on.cull_far_pairs = true;
  off.cull_far_pairs = false;
  SafetyFilter f_on(on, sc.robot_shapes, sc.models);
  SafetyFilter f_off(off, sc.robot_shapes, sc.models);
  const double dt = 0.02;
  for (int tick = 0; tick < 4; ++tick) {
    const FilterOutput& a = f_on.Step(sc.robot, sc.obstacles, sc.u_ref);
    const FilterOutput& b = f_off.Step(sc.robot, sc.obstacles, sc.u_ref);
    const std::string at = what + " tick " + std::to_string(tick);
    ASSERT_EQ(a.status, b.status) << at;
    ASSERT_EQ(b.num_culled, 0);
    for (int i = 0; i < a.u.size(); ++i) EXPECT_NEAR(a.u[i], b.u[i], 1e-9 * (1 + std::abs(b.u[i]))) << at;
    EXPECT_NEAR(a.max_slack, b.max_slack, 1e-9 * (1 + b.max_slack)) << at;
    int culled = 0;
    for (int k = 0; k < a.num_pairs; ++k) {
      const PairBarrier& pa = a.pairs[k];
      const PairBarrier& pb = b.pairs[k];
      if (pa.status == PairStatus::kCulled) {
        ++culled;
        ASSERT_EQ(pb.status, PairStatus::kOk) << at << " pair " << k;
        EXPECT_GE(pb.h, pa.h - 1e-9 * (1 + std::abs(pa.h))) << at << " pair " << k;  // a lower bound
        EXPECT_EQ(pa.s_a, pb.s_a) << at << " pair " << k;
        // The unculled row holds at the command with room to spare.
        const double row = f_off.barrier_rows().row(k).dot(a.u) - f_off.barrier_bounds()[k];
        EXPECT_GT(row, 0) << at << " pair " << k;
        EXPECT_EQ(b.active[k], 0) << at << " pair " << k;
        EXPECT_EQ(a.active[k], 0);
        EXPECT_EQ(f_on.barrier_bounds()[k], -kInf);
      } else {
        // Kept pairs are evaluated exactly as without culling.
        EXPECT_EQ(pa.status, pb.status) << at;
        EXPECT_EQ(pa.h, pb.h) << at;
        EXPECT_EQ(f_on.barrier_bounds()[k], f_off.barrier_bounds()[k]) << at;
      }
    }
    EXPECT_EQ(culled, a.num_culled) << at;
    tally->culled += a.num_culled;
    tally->pairs += a.num_pairs;
    tally->relaxed += a.status == FilterStatus::kRelaxed;
    tally->resolves += a.num_solves > 1;
    ++tally->ticks;
    // Move: robot primitives by their twists, obstacles by their velocity.
    for (RobotPrimitiveState& rp : sc.robot) {
      const Vector6d tw = rp.J * b.u;
      rp.state.v_WR = tw.head<3>();
      rp.state.X_WR = rp.state.X_WR.Perturbed(dt * tw);
    }
    for (ObstacleState& os : sc.obstacles) os.X_WO.translation() += dt * os.v_WO;
  }
}

void RunScenes(const SceneOptions& so, int num_scenes, unsigned seed, const char* name, double min_fraction) {
  Rng r(seed);
  Tally t;
  for (int s = 0; s < ScenesFor(num_scenes); ++s) {
    CompareOnScene(MakeScene(r, so), &t, std::string(name) + " scene " + std::to_string(s));
    if (::testing::Test::HasFatalFailure()) return;
  }
  const double frac = t.pairs > 0 ? static_cast<double>(t.culled) / static_cast<double>(t.pairs) : 0.0;
  std::printf("[cull] %-28s ticks %4ld  pairs/tick %6.1f  culled fraction %.3f  relaxed ticks %ld  re-solve ticks %ld\n",
              name, t.ticks, static_cast<double>(t.pairs) / static_cast<double>(t.ticks), frac, t.relaxed,
              t.resolves);
  ::testing::Test::RecordProperty(std::string(name) + "_culled_fraction", std::to_string(frac));
  EXPECT_GE(frac, min_fraction) << name;
}

TEST(SafetyFilterCull, PlanarFarBoundedMatchesUnculled) {
  RunScenes({RobotKind::kPlanar, true, true, false}, 30, 21, "planar far bounded", 0.3);
}
TEST(SafetyFilterCull, PlanarFarUnboundedMatchesUnculled) {
  RunScenes({RobotKind::kPlanar, true, false, false}, 30, 22, "planar far unbounded", 0.3);
}
TEST(SafetyFilterCull, PlanarClutteredMatchesUnculled) {
  RunScenes({RobotKind::kPlanar, false, true, false}, 30, 23, "planar cluttered bounded", 0.0);
  RunScenes({RobotKind::kPlanar, false, false, false}, 30, 24, "planar cluttered unbounded", 0.0);
}
TEST(SafetyFilterCull, PlanarRelaxedTicksMatchUnculled) {
  RunScenes({RobotKind::kPlanar, true, true, true}, 20, 25, "planar far + threat bounded", 0.1);
  RunScenes({RobotKind::kPlanar, false, true, true}, 20, 26, "planar cluttered + threat", 0.0);
}
// The least-squares relaxations: soft_bounds' command may leave U, so rows
// certified over U are only dropped tentatively (checked at the command).
TEST(SafetyFilterCull, SoftRelaxationsMatchUnculled) {
  for (RelaxationMode mode : {RelaxationMode::kSoftBounds, RelaxationMode::kSoftBoundsClip}) {
    const std::string m(EnumName(mode));
    RunScenes({RobotKind::kPlanar, true, true, true, false, false, mode}, 8, 27, ("planar far + threat " + m).c_str(), 0.1);
    RunScenes({RobotKind::kPlanar, false, true, true, false, false, mode}, 8, 28, ("planar cluttered + threat " + m).c_str(), 0.0);
    RunScenes({RobotKind::kArm, false, true, true, false, false, mode}, 2, 35, ("arm cluttered + threat " + m).c_str(), 0.0);
  }
}
TEST(SafetyFilterCull, ArmFarBoundedMatchesUnculled) {
  RunScenes({RobotKind::kArm, true, true, false}, 14, 31, "arm far bounded", 0.05);
}
TEST(SafetyFilterCull, ArmFarUnboundedMatchesUnculled) {
  RunScenes({RobotKind::kArm, true, false, false}, 14, 32, "arm far unbounded", 0.05);
}
TEST(SafetyFilterCull, ArmClutteredMatchesUnculled) {
  RunScenes({RobotKind::kArm, false, true, false}, 6, 33, "arm cluttered bounded", 0.0);
  RunScenes({RobotKind::kArm, false, false, true}, 6, 34, "arm cluttered unbounded + threat", 0.0);
}
// The far-field modes (class_k quadratic / log, rotation clearance; docs/spinning.md).
TEST(SafetyFilterCull, PlanarFarFieldModesMatchUnculled) {
  RunScenes({RobotKind::kPlanar, true, true, false, true}, 6, 41, "planar far-field far bounded", 0.3);
  RunScenes({RobotKind::kPlanar, true, false, false, true}, 6, 42, "planar far-field far unbounded", 0.1);
  RunScenes({RobotKind::kPlanar, true, true, true, true}, 6, 43, "planar far-field far + threat", 0.1);
  RunScenes({RobotKind::kPlanar, false, true, false, true}, 6, 44, "planar far-field cluttered", 0.0);
}
TEST(SafetyFilterCull, ArmFarFieldModesMatchUnculled) {
  RunScenes({RobotKind::kArm, true, true, false, true}, 6, 45, "arm far-field far bounded", 0.05);
  RunScenes({RobotKind::kArm, false, false, true, true}, 3, 46, "arm far-field cluttered + threat", 0.0);
}

// The min over alpha >= alpha_lb of kappa(alpha - beta) - c alpha that the
// alpha-wise culling bound uses, against a dense grid (an independent
// reference: no stationary-point formula).
TEST(CullBounds, ClassKMinusLinearMinMatchesGrid) {
  Rng r(47);
  for (int trial = 0; trial < 300; ++trial) {
    BarrierParams p;
    p.gamma = r.U(0.2, 3.0);
    p.beta = r.U(1.0, 1.5);
    p.gamma2 = r.I(0, 4) == 0 ? 0.0 : std::pow(10.0, r.U(-2.0, 1.0));
    const ClassKMode mode = static_cast<ClassKMode>(r.I(0, 2));
    const double a_lb = r.U(0.0, 10.0);
    const double c = r.U(0.0, 3.0) * p.gamma;
    const double m = ClassKMinusLinearMin(mode, p, a_lb, c);
    double grid = kInf;
    for (int g = 0; g <= 20000; ++g) {
      const double a = a_lb + 400.0 * std::pow(g / 20000.0, 3);
      grid = std::min(grid, ClassK(mode, p, a - p.beta) - c * a);
    }
    if (std::isinf(m)) {
      EXPECT_LT(m, 0);
      // Unbounded below: linear slope beaten by c. The grid keeps falling.
      EXPECT_LT(grid, ClassK(mode, p, a_lb - p.beta) - c * a_lb - 1.0) << trial;
      continue;
    }
    EXPECT_LE(m, grid + 1e-9 * (1 + std::abs(grid))) << trial;  // a true lower bound on the grid
    EXPECT_NEAR(m, grid, 1e-4 * (1 + std::abs(grid))) << trial;  // and attained
  }
}

// A 3 m bar spinning at 1.5 rad/s 30 m away: under rotation = full its
// alpha-proportional rotational term keeps it from being culled; under
// clearance (or class_k quadratic) it is culled, with the command unchanged.
TEST(SafetyFilterCull, FarSpinningBarCulledUnderFarFieldModes) {
  for (int mode = 0; mode < 3; ++mode) {
    SafetyFilterConfig c;
    c.num_inputs = 2;
    c.u_min = Eigen::Vector2d(-1, -1);
    c.u_max = Eigen::Vector2d(1, 1);
    if (mode == 1) c.rotation = RotationMode::kClearance;
    if (mode == 2) c.class_k = ClassKMode::kQuadratic;
    ObstacleModel bar;
    bar.shapes = {Shape::Box({3.0, 0.3, 1.0})};
    std::vector<RobotPrimitiveState> robot(1);
    robot[0].J = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, 2);
    robot[0].J(0, 0) = robot[0].J(1, 1) = 1;
    std::vector<ObstacleState> obs(1);
    obs[0].X_WO = Pose(Eigen::Vector3d(0, 30, 0), Eigen::Matrix3d::Identity());
    obs[0].w_WO = Eigen::Vector3d(0, 0, 1.5);
    const Eigen::Vector2d u_ref(1, 0);
    SafetyFilterConfig off = c;
    off.cull_far_pairs = false;
    SafetyFilter on_f(c, {Shape::Sphere(0.4)}, {bar}), off_f(off, {Shape::Sphere(0.4)}, {bar});
    const FilterOutput& a = on_f.Step(robot, obs, u_ref);
    const FilterOutput& b = off_f.Step(robot, obs, u_ref);
    EXPECT_EQ(a.num_culled, mode == 0 ? 0 : 1) << mode;
    EXPECT_EQ(a.status, b.status) << mode;
    EXPECT_NEAR((a.u - b.u).norm(), 0, 1e-9) << mode;
  }
}

// The pose danger modes: psi_D also rotates the obstacle, and an offset
// primitive's position moves by the lever arm; the per-primitive bound keeps
// the culled command the unculled one.
TEST(SafetyFilterCull, PoseDangerMatchesUnculled) {
  RunScenes({RobotKind::kPlanar, true, true, false, false, true}, 2, 41, "planar far bounded pose", 0.2);
  RunScenes({RobotKind::kPlanar, false, false, true, false, true}, 1, 42, "planar cluttered + threat pose", 0.0);
  RunScenes({RobotKind::kArm, true, true, false, false, true}, 1, 43, "arm far bounded pose", 0.02);
}

// The lever arm: a primitive 3 m from its body's tracked origin, a precise
// position and a 0.16 rad orientation uncertainty about z. psi_D (k = 2)
// swings the primitive ~1 m into the robot (h < 0 there), although the body's
// Sigma_p alone would put it far: the per-primitive bound must keep the row.
TEST(SafetyFilterCull, PoseDangerLeverArmIsNotCulled) {
  SafetyFilterConfig c;
  c.num_inputs = 2;
  c.u_min = Eigen::Vector2d::Constant(-0.1);
  c.u_max = Eigen::Vector2d::Constant(0.1);
  c.params.k = 2;
  c.danger = DangerMode::kPose;
  ObstacleModel m;
  m.shapes = {Shape::Sphere(0.2)};
  m.X_OP = {Pose(Eigen::Vector3d(3, 0, 0), Eigen::Matrix3d::Identity())};
  RobotPrimitiveState rp;
  rp.state.X_WR = Pose(Eigen::Vector3d(3, 1.0, 0), Eigen::Matrix3d::Identity());
  rp.J = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, 2);
  rp.J(0, 0) = rp.J(1, 1) = 1;
  ObstacleState os;
  os.Sigma_p = 1e-6 * Eigen::Matrix3d::Identity();
  os.Sigma_theta = Eigen::Vector3d(1e-8, 1e-8, 0.16 * 0.16).asDiagonal();
  SafetyFilterConfig off = c;
  off.cull_far_pairs = false;
  SafetyFilter f_on(c, {Shape::Sphere(0.3)}, {m}), f_off(off, {Shape::Sphere(0.3)}, {m});
  const FilterOutput& a = f_on.Step({rp}, {os}, Eigen::Vector2d::Zero());
  const FilterOutput& b = f_off.Step({rp}, {os}, Eigen::Vector2d::Zero());
  ASSERT_EQ(b.pairs[0].status, PairStatus::kOk);
  EXPECT_LT(b.pairs[0].h, 0);  // the swung primitive overlaps the scaled robot
  EXPECT_NEAR(b.pairs[0].dtheta_D.z(), 0.32, 1e-3);
  EXPECT_EQ(a.num_culled, 0);
  EXPECT_GT(b.u.norm(), 0.01);  // the filter moves away
  EXPECT_NEAR(a.u[0], b.u[0], 1e-12);
  EXPECT_NEAR(a.u[1], b.u[1], 1e-12);
  // The position-only mode sees a far pair and culls it (no orientation).
  c.danger = DangerMode::kPaper;
  SafetyFilter f_paper(c, {Shape::Sphere(0.3)}, {m});
  EXPECT_EQ(f_paper.Step({rp}, {os}, Eigen::Vector2d::Zero()).num_culled, 1);
}

// A far pair whose row binds at the unculled optimum: tentatively dropped
// (certified at u = 0 only, U unbounded), caught at the first solution and
// solved again.
TEST(SafetyFilterCull, BindingTentativeRowIsAddedAndSolvedAgain) {
  SafetyFilterConfig c;
  c.num_inputs = 2;
  c.u_min = Eigen::Vector2d::Constant(-kInf);
  c.u_max = Eigen::Vector2d::Constant(kInf);
  ObstacleModel m;
  m.shapes = {Shape::Sphere(0.5)};
  RobotPrimitiveState rp;
  rp.state.X_WR = Pose(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity());
  rp.J = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, 2);
  rp.J(0, 0) = rp.J(1, 1) = 1;
  ObstacleState os;
  os.X_WO = Pose(Eigen::Vector3d(10, 0, 0), Eigen::Matrix3d::Identity());
  const Eigen::VectorXd u_ref = Eigen::Vector2d(50, 1);  // far too fast towards it
  SafetyFilterConfig off = c;
  off.cull_far_pairs = false;
  SafetyFilter f_on(c, {Shape::Sphere(0.5)}, {m}), f_off(off, {Shape::Sphere(0.5)}, {m});
  const FilterOutput& a = f_on.Step({rp}, {os}, u_ref);
  const FilterOutput& b = f_off.Step({rp}, {os}, u_ref);
  EXPECT_EQ(a.num_solves, 2);
  EXPECT_EQ(a.num_culled, 0);
  EXPECT_EQ(b.active[0], 1);
  EXPECT_EQ(a.active[0], 1);
  EXPECT_NEAR(a.u[0], b.u[0], 1e-12);
  EXPECT_NEAR(a.u[1], b.u[1], 1e-12);
  // A slower reference stays culled.
  const FilterOutput& a2 = f_on.Step({rp}, {os}, Eigen::Vector2d(0.5, 1));
  EXPECT_EQ(a2.num_culled, 1);
  EXPECT_EQ(a2.num_solves, 1);
  EXPECT_EQ(a2.pairs[0].status, PairStatus::kCulled);
  EXPECT_NEAR(a2.pairs[0].h, 10.0 / 1.0 - 1.03, 1e-12);  // |z| / (R_A + R_B) - beta
}

TEST(SafetyFilterCull, FiniteDifferenceNeverCulls) {
  Rng r(41);
  Scene sc = MakeScene(r, {RobotKind::kPlanar, true, true, false});
  sc.config.dhdt = DhDtMode::kFiniteDifference;
  for (ObstacleState& os : sc.obstacles) {
    os.X_WO_next = os.X_WO;
    os.X_WO_next.translation() += 0.01 * os.v_WO;
    os.fd_dt = 0.01;
  }
  SafetyFilter f(sc.config, sc.robot_shapes, sc.models);
  const FilterOutput& out = f.Step(sc.robot, sc.obstacles, sc.u_ref);
  EXPECT_EQ(out.num_culled, 0);
  for (const PairBarrier& pb : out.pairs) EXPECT_NE(pb.status, PairStatus::kCulled);
  EXPECT_EQ(EnumName(PairStatus::kCulled), "culled");
}

// ---------------------------------------------------------------------------
// 3. A planar sphere robot among far spheres: the command after 20 ticks.

Eigen::VectorXd FarSpheresCommand(int num_obstacles, bool cull) {
  SafetyFilterConfig c;
  c.num_inputs = 2;
  c.u_min = Eigen::Vector2d(-1, -1);
  c.u_max = Eigen::Vector2d(1, 1);
  c.cull_far_pairs = cull;
  Rng r(51);
  std::vector<ObstacleModel> models;
  std::vector<ObstacleState> obs;
  for (int j = 0; j < num_obstacles; ++j) {
    ObstacleModel m;
    m.shapes = {Shape::Sphere(0.3)};
    models.push_back(m);
    ObstacleState os;
    const double a = r.U(0, 2 * std::numbers::pi);
    os.X_WO = Pose(r.U(10, 30) * Eigen::Vector3d(std::cos(a), std::sin(a), 0), Eigen::Matrix3d::Identity());
    os.v_WO = Eigen::Vector3d(r.N(), r.N(), 0);
    obs.push_back(os);
  }
  SafetyFilter f(c, {Shape::Sphere(0.5)}, models);
  RobotPrimitiveState rp;
  rp.state.X_WR = Pose(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity());
  rp.J = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, 2);
  rp.J(0, 0) = rp.J(1, 1) = 1;
  const std::vector<RobotPrimitiveState> robot{rp};
  const Eigen::VectorXd u_ref = Eigen::Vector2d(0.8, 0.1);
  Eigen::VectorXd u = Eigen::VectorXd::Zero(2);
  for (int t = 0; t < 20; ++t) u = f.Step(robot, obs, u_ref).u;
  EXPECT_TRUE(u.allFinite());
  if (cull && num_obstacles > 0) {
    EXPECT_EQ(f.output().num_culled, num_obstacles);
  }
  return u;
}

// Far spheres are all culled and change nothing (their cost per tick is
// measured by bench/clutter_bench.cc, BM_PlanarFar).
TEST(SafetyFilterCull, FarSpheresAreAllCulled) {
  const Eigen::VectorXd u_on = FarSpheresCommand(200, true);
  const Eigen::VectorXd u_off = FarSpheresCommand(200, false);
  EXPECT_LE((u_on - u_off).norm(), 1e-9);
  EXPECT_LE((u_on - FarSpheresCommand(0, true)).norm(), 1e-9);  // no binding rows: the far spheres change nothing
}

}  // namespace
}  // namespace tvcbf
