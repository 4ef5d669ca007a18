// Adversarial review of exact culling (SafetyFilterConfig::cull_far_pairs):
// per-obstacle BarrierParams overrides, primitives far from their body origin
// with fast body rotation, per-tick input bounds Step(..., u_min, u_max) that
// change every tick (bounded, one-sided, unbounded, degenerate u_min = u_max),
// non-symmetric Sigma_p under both danger modes, self pairs, relaxed ticks,
// coincident origins, huge distances and non-finite per-tick bounds. Oracle:
// the same scene with cull_far_pairs = false gives the same status and
// command (1e-9), and every culled pair's exact row holds at the command.
#include "tvcbf/filter/safety_filter.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "test_rng.h"

namespace tvcbf {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

using testing::Rng;
using testing::ScenesFor;

Shape RandomShape(Rng& r) {
  switch (r.I(0, 7)) {
    case 0: return Shape::Sphere(r.U(0.05, 0.6));
    case 1: return Shape::Capsule(r.U(0.02, 0.3), r.U(0.1, 2.0));
    case 2: return Shape::Box({r.U(0.02, 1.5), r.U(0.02, 1.5), r.U(0.02, 1.5)});
    case 3: return Shape::Cylinder(r.U(0.02, 0.5), r.U(0.05, 2.0));
    case 4: return Shape::Ellipsoid({r.U(0.02, 0.9), r.U(0.02, 0.9), r.U(0.02, 0.9)});
    case 5: return Shape::Cone(r.U(0.2, 1.5), r.U(0.05, 1.3));
    case 6: {
      Eigen::Matrix3d M = Eigen::Matrix3d::Random();
      M = 0.5 * (M * M.transpose()) + 0.2 * Eigen::Matrix3d::Identity();
      return Shape::EllipsoidFromMatrix(M);
    }
    default: {
      Eigen::MatrixXd C(4, 2);
      C << 1, 0, 0, 1, -1, 0, 0, -1;
      C += 0.2 * Eigen::MatrixXd::Random(4, 2);
      Eigen::VectorXd d(4);
      for (int i = 0; i < 4; ++i) d[i] = r.U(0.1, 1.0);
      return Shape::PaddedPolygon(C, d, r.U(0.01, 0.2));
    }
  }
}

struct Scene {
  SafetyFilterConfig config;
  std::vector<Shape> robot_shapes;
  std::vector<ObstacleModel> models;
  std::vector<RobotPrimitiveState> robot;
  std::vector<ObstacleState> obstacles;
  Eigen::VectorXd u_ref;
};

struct Opts {
  bool arm = true;
  bool overrides = true;   // per-obstacle params
  bool far_offsets = true; // primitives up to 3 m from the body origin, fast spin
  bool nonsym_sigma = false;
  bool self_pairs = false;
  bool threat = false;
  bool far_field = false;  // random class_k, rotation and gamma2 (docs/spinning.md)
};

Scene MakeScene(Rng& r, const Opts& o) {
  Scene sc;
  SafetyFilterConfig& c = sc.config;
  const int n = o.arm ? 6 : 2;
  c.num_inputs = n;
  c.u_min = Eigen::VectorXd::Constant(n, -r.U(0.3, 2.0));
  c.u_max = Eigen::VectorXd::Constant(n, r.U(0.3, 2.0));
  c.params.gamma = r.U(0.2, 4.0);
  c.params.beta = r.U(1.0, 1.3);
  c.params.k = r.I(0, 1) ? 0.0 : r.U(0.5, 3.0);
  c.params.b = r.I(0, 1) ? 0.0 : r.U(0.5, 2.0);
  c.inflation = r.I(0, 1) ? InflationMode::kRightHandSide : InflationMode::kWholeConstraint;
  c.danger = r.I(0, 1) ? DangerMode::kExact : DangerMode::kPaper;
  c.dhdt = r.I(0, 3) == 0 ? DhDtMode::kStatic : DhDtMode::kAnalytic;
  if (o.far_field) {
    c.class_k = static_cast<ClassKMode>(r.I(0, 2));
    c.rotation = r.I(0, 1) ? RotationMode::kClearance : RotationMode::kFull;
    c.params.gamma2 = r.I(0, 3) == 0 ? 0.0 : std::pow(10.0, r.U(-2.0, 1.0));
  }
  const int P = o.arm ? r.I(2, 5) : r.I(1, 2);
  for (int i = 0; i < P; ++i) {
    sc.robot_shapes.push_back(o.arm ? RandomShape(r) : Shape::Sphere(r.U(0.2, 0.5)));
    RobotPrimitiveState rp;
    rp.state.X_WR = Pose(o.arm ? r.Vec(0.5) : Eigen::Vector3d(r.U(-0.3, 0.3), r.U(-0.3, 0.3), 0),
                         o.arm ? r.Rot() : Eigen::Matrix3d::Identity());
    rp.J = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, n);
    if (o.arm) {
      for (int a = 0; a < 6; ++a)
        for (int b = 0; b < n; ++b) rp.J(a, b) = (a < 3 ? 0.5 : 1.5) * r.N();  // strong rotation rows
    } else {
      rp.J(0, 0) = rp.J(1, 1) = 1;
    }
    rp.state.v_WR = rp.J.topRows<3>() * Eigen::VectorXd::Constant(n, 0.3);
    sc.robot.push_back(rp);
  }
  if (o.self_pairs && P >= 2) {
    // Self rows far apart so they can be satisfied.
    sc.robot[1].state.X_WR.translation() = sc.robot[0].state.X_WR.translation() + Eigen::Vector3d(4, 0, 0);
    c.self_pairs = {{0, 1}};
    c.self_gamma = 2.0;
  }
  const int bodies = r.I(5, 30);
  for (int j = 0; j < bodies; ++j) {
    ObstacleModel m;
    const int count = r.I(1, 4);
    for (int l = 0; l < count; ++l) {
      m.shapes.push_back(RandomShape(r));
      m.X_OP.push_back(Pose(o.far_offsets ? r.Vec(1.5) : r.Vec(0.2), r.Rot()));
    }
    if (o.overrides && r.I(0, 1)) {
      BarrierParams p;
      p.gamma = std::pow(10.0, r.U(-2.0, 1.5));
      p.beta = r.U(1.0, 2.5);
      p.k = r.I(0, 1) ? 0.0 : r.U(0.5, 4.0);
      p.b = r.I(0, 1) ? 0.0 : r.U(0.5, 3.0);
      if (o.far_field) p.gamma2 = std::pow(10.0, r.U(-2.0, 1.0));
      m.params = p;
    }
    ObstacleState os;
    os.X_WO = Pose(r.U(1.0, 20.0) * r.Dir(), r.Rot());
    os.v_WO = r.Vec(r.U(0.0, 2.0));
    os.w_WO = r.Vec(o.far_offsets ? r.U(0.0, 5.0) : r.U(0.0, 1.0));
    const Eigen::Matrix3d M = r.U(0.0, 0.3) * Eigen::Matrix3d::Random();
    os.Sigma_p = M * M.transpose();
    if (o.nonsym_sigma) {
      // The lower triangle is what LLT reads; the upper one is perturbed.
      os.Sigma_p(0, 1) += r.U(-0.05, 0.05);
      os.Sigma_p(0, 2) += r.U(-0.05, 0.05);
    }
    sc.models.push_back(m);
    sc.obstacles.push_back(os);
  }
  if (o.threat) {
    ObstacleModel m;
    m.shapes = {Shape::Sphere(0.5)};
    ObstacleState os;
    os.X_WO = Pose(sc.robot[0].state.X_WR.translation() + Eigen::Vector3d(1.3, 0.1, 0), Eigen::Matrix3d::Identity());
    os.v_WO = Eigen::Vector3d(-10, 0, 0);
    sc.models.push_back(m);
    sc.obstacles.push_back(os);
  }
  sc.u_ref = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < n; ++i) sc.u_ref[i] = 2.0 * r.N();
  return sc;
}

struct Tally {
  long culled = 0, pairs = 0, relaxed = 0, resolves = 0, ticks = 0, tentative_checks = 0;
};

// Per-tick bounds: bounded, one-sided infinite, fully unbounded, degenerate.
void TickBounds(Rng& r, int n, int tick, Eigen::VectorXd& lo, Eigen::VectorXd& hi) {
  lo.resize(n);
  hi.resize(n);
  for (int i = 0; i < n; ++i) {
    lo[i] = -r.U(0.0, 3.0);
    hi[i] = r.U(0.0, 3.0);
    const int mode = r.I(0, 5);
    if (mode == 0) lo[i] = -kInf;
    if (mode == 1) hi[i] = kInf;
    if (mode == 2) lo[i] = hi[i] = r.U(-0.5, 0.5);  // a fixed input
    if (mode == 3) lo[i] = r.U(0.1, 0.5), hi[i] = lo[i] + r.U(0.0, 1.0);  // excludes 0
  }
  if (tick % 3 == 2) {
    lo.setConstant(-kInf);
    hi.setConstant(kInf);
  }
}

void Compare(Scene sc, Rng& r, Tally& t, const std::string& what) {
  SafetyFilterConfig on = sc.config, off = sc.config;
  on.cull_far_pairs = true;
  off.cull_far_pairs = false;
  SafetyFilter f_on(on, sc.robot_shapes, sc.models), f_off(off, sc.robot_shapes, sc.models);
  const int n = sc.config.num_inputs;
  for (int tick = 0; tick < 6; ++tick) {
    Eigen::VectorXd lo, hi;
    TickBounds(r, n, tick, lo, hi);
    const FilterOutput& a = f_on.Step(sc.robot, sc.obstacles, sc.u_ref, lo, hi);
    const FilterOutput& b = f_off.Step(sc.robot, sc.obstacles, sc.u_ref, lo, hi);
    const std::string at = what + " tick " + std::to_string(tick);
    ASSERT_EQ(a.status, b.status) << at;
    for (int i = 0; i < n; ++i) ASSERT_NEAR(a.u[i], b.u[i], 1e-9 * (1 + std::abs(b.u[i]))) << at << " input " << i;
    EXPECT_NEAR(a.max_slack, b.max_slack, 1e-9 * (1 + b.max_slack)) << at;
    int culled = 0;
    for (int k = 0; k < a.num_pairs; ++k) {
      if (a.pairs[k].status != PairStatus::kCulled) {
        EXPECT_EQ(a.pairs[k].h, b.pairs[k].h) << at << " pair " << k;
        continue;
      }
      ++culled;
      EXPECT_EQ(b.pairs[k].status, PairStatus::kOk) << at << " pair " << k;
      EXPECT_LE(a.pairs[k].h, b.pairs[k].h + 1e-9 * (1 + std::abs(b.pairs[k].h))) << at << " pair " << k;
      // The exact row holds at the command (with margin), and is inactive.
      const double row = f_off.barrier_rows().row(k).dot(a.u) - f_off.barrier_bounds()[k];
      EXPECT_GT(row, 0) << at << " pair " << k;
      EXPECT_EQ(b.active[k], 0) << at << " pair " << k;
    }
    EXPECT_EQ(culled, a.num_culled) << at;
    for (int s = 0; s < a.num_self_pairs; ++s) EXPECT_EQ(a.self[s].h, b.self[s].h) << at;
    t.culled += a.num_culled;
    t.pairs += a.num_pairs;
    t.relaxed += a.status == FilterStatus::kRelaxed;
    t.resolves += a.num_solves > 1;
    ++t.ticks;
    // Move a little (both filters see the same inputs).
    for (ObstacleState& os : sc.obstacles) {
      os.X_WO = Pose(os.X_WO.translation() + 0.05 * os.v_WO, ExpSO3(0.05 * os.w_WO) * os.X_WO.rotation());
    }
    for (int i = 0; i < n; ++i) sc.u_ref[i] += 0.5 * r.N();
  }
}

void RunScenes(const Opts& o, int scenes, unsigned seed, const char* name) {
  Rng r(seed);
  Tally t;
  for (int s = 0; s < ScenesFor(scenes); ++s) {
    Compare(MakeScene(r, o), r, t, std::string(name) + " scene " + std::to_string(s));
    if (::testing::Test::HasFatalFailure()) return;
  }
  std::printf("[cull_review] %-34s ticks %4ld pairs/tick %6.1f culled %.3f relaxed %ld re-solve %ld\n", name, t.ticks,
              double(t.pairs) / double(t.ticks), double(t.culled) / double(std::max(1L, t.pairs)), t.relaxed,
              t.resolves);
  EXPECT_GT(t.culled, 0) << name;
}

TEST(CullReview, ArmOverridesFarOffsetsTimeVaryingBounds) { RunScenes({true, true, true, false, false, false}, 25, 301, "arm overrides offsets"); }
TEST(CullReview, ArmNonSymmetricSigma) { RunScenes({true, true, false, true, false, false}, 25, 302, "arm non-symmetric Sigma"); }
TEST(CullReview, ArmSelfPairsAndThreat) { RunScenes({true, true, true, false, true, true}, 25, 303, "arm self pairs + threat"); }
// The far-field modes (class_k quadratic / log, rotation clearance) with
// per-obstacle gamma2 overrides and fast spin.
TEST(CullReview, ArmFarFieldModesOverridesFastSpin) { RunScenes({true, true, true, false, false, false, true}, 12, 305, "arm far-field modes"); }
TEST(CullReview, PlanarFarFieldModesThreat) { RunScenes({false, true, true, false, false, true, true}, 40, 306, "planar far-field modes + threat"); }
TEST(CullReview, PlanarThreatOverrides) { RunScenes({false, true, true, false, false, true}, 40, 304, "planar threat overrides"); }

// Robot primitive exactly at an obstacle primitive's origin (z0 = 0, a_v
// undefined) next to far pairs, and a pair 1e7 m away.
TEST(CullReview, CoincidentOriginsAndHugeDistances) {
  SafetyFilterConfig c;
  c.num_inputs = 2;
  c.u_min = Eigen::Vector2d(-1, -1);
  c.u_max = Eigen::Vector2d(1, 1);
  c.params.b = 1.0;
  c.params.k = 1.0;
  ObstacleModel near, far, huge;
  near.shapes = {Shape::Sphere(0.3)};
  far.shapes = {Shape::Box({0.5, 0.5, 0.5})};
  huge.shapes = {Shape::Capsule(0.2, 1.0)};
  RobotPrimitiveState rp;
  rp.state.X_WR = Pose(Eigen::Vector3d(1, 2, 0), Eigen::Matrix3d::Identity());
  rp.J = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, 2);
  rp.J(0, 0) = rp.J(1, 1) = 1;
  std::vector<ObstacleState> obs(3);
  obs[0].X_WO = rp.state.X_WR;  // coincident
  obs[0].Sigma_p = 0.01 * Eigen::Matrix3d::Identity();
  obs[1].X_WO = Pose(Eigen::Vector3d(30, 0, 0), Eigen::Matrix3d::Identity());
  obs[1].v_WO = Eigen::Vector3d(-3, 0, 0);
  obs[2].X_WO = Pose(Eigen::Vector3d(1e7, -1e7, 0), Eigen::Matrix3d::Identity());
  obs[2].Sigma_p = 1e4 * Eigen::Matrix3d::Identity();
  SafetyFilterConfig off = c;
  off.cull_far_pairs = false;
  SafetyFilter f_on(c, {Shape::Sphere(0.4)}, {near, far, huge}), f_off(off, {Shape::Sphere(0.4)}, {near, far, huge});
  const Eigen::VectorXd u_ref = Eigen::Vector2d(0.7, -0.2);
  const FilterOutput& a = f_on.Step({rp}, obs, u_ref);
  const FilterOutput& b = f_off.Step({rp}, obs, u_ref);
  EXPECT_EQ(a.status, b.status);
  EXPECT_NEAR(a.u[0], b.u[0], 1e-9);
  EXPECT_NEAR(a.u[1], b.u[1], 1e-9);
  EXPECT_NE(a.pairs[0].status, PairStatus::kCulled);
  EXPECT_EQ(a.pairs[1].status, PairStatus::kCulled);
  EXPECT_EQ(a.pairs[2].status, PairStatus::kCulled);
  EXPECT_EQ(b.pairs[2].status, PairStatus::kOk) << "the unculled filter solves the 1e7 m pair";
}

// Non-finite per-tick bounds: both filters report kInvalidInput with the
// same (finite) command; culling must not be fooled by std::max(x, NaN).
TEST(CullReview, NonFiniteTickBounds) {
  SafetyFilterConfig c;
  c.num_inputs = 2;
  c.u_min = Eigen::Vector2d(-1, -1);
  c.u_max = Eigen::Vector2d(1, 1);
  ObstacleModel m;
  m.shapes = {Shape::Sphere(0.3)};
  RobotPrimitiveState rp;
  rp.state.X_WR = Pose(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity());
  rp.J = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, 2);
  rp.J(0, 0) = rp.J(1, 1) = 1;
  ObstacleState os;
  os.X_WO = Pose(Eigen::Vector3d(10, 0, 0), Eigen::Matrix3d::Identity());
  SafetyFilterConfig off = c;
  off.cull_far_pairs = false;
  SafetyFilter f_on(c, {Shape::Sphere(0.4)}, {m}), f_off(off, {Shape::Sphere(0.4)}, {m});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const auto& [lo, hi] : std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>>{
           {{-1, -1}, {nan, 1}}, {{nan, -1}, {1, 1}}, {{2, -1}, {1, 1}}, {{-1, -1}, {1, nan}}}) {
    const FilterOutput& a = f_on.Step({rp}, {os}, Eigen::Vector2d(0.5, 0.5), lo, hi);
    const FilterOutput& b = f_off.Step({rp}, {os}, Eigen::Vector2d(0.5, 0.5), lo, hi);
    EXPECT_EQ(a.status, b.status);
    EXPECT_TRUE(a.u.allFinite());
    EXPECT_EQ(a.u, b.u);
  }
}

// Found in review (cbf_qp.cc CbfQp::Solve bounds check, not culling): a
// per-tick bound pair u_min[i] = u_max[i] = -inf passed "u_min <= u_max" and
// the command was -inf, against "the command is always finite". Such bounds
// are now rejected (kInvalidInput with the previous finite fallback).
TEST(CullReview, InfiniteEqualTickBoundsGiveNonFiniteCommand) {
  SafetyFilterConfig c;
  c.num_inputs = 2;
  c.u_min = Eigen::Vector2d(-1, -1);
  c.u_max = Eigen::Vector2d(1, 1);
  ObstacleModel m;
  m.shapes = {Shape::Sphere(0.3)};
  RobotPrimitiveState rp;
  rp.state.X_WR = Pose(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity());
  rp.J = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, 2);
  rp.J(0, 0) = rp.J(1, 1) = 1;
  ObstacleState os;
  os.X_WO = Pose(Eigen::Vector3d(10, 0, 0), Eigen::Matrix3d::Identity());
  for (bool cull : {true, false}) {
    SafetyFilterConfig cc = c;
    cc.cull_far_pairs = cull;
    SafetyFilter f(cc, {Shape::Sphere(0.4)}, {m});
    const FilterOutput& a =
        f.Step({rp}, {os}, Eigen::Vector2d(0.5, 0.5), Eigen::Vector2d(-kInf, -1), Eigen::Vector2d(-kInf, 1));
    EXPECT_TRUE(a.u.allFinite()) << "cull " << cull << " status " << EnumName(a.status) << " u " << a.u.transpose();
    EXPECT_EQ(a.status, FilterStatus::kInvalidInput);
  }
}

}  // namespace
}  // namespace tvcbf
