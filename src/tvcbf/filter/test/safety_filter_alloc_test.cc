// Proves that a safety-filter tick (estimator update and prediction, psi_D,
// s_a, every pair's alpha* and gradients, the self-collision rows, the QP)
// allocates no heap memory.
#include <atomic>
#include <cmath>
#include <optional>
#include <random>
#include <cstdlib>
#include <limits>
#include <new>
#include <string>

#include <gtest/gtest.h>

#include "filter_cases.h"
#include "alloc_counter.h"
#include "tvcbf/estimation/pose_ekf.h"


namespace tvcbf {
namespace {

void ExpectNoAllocation(testing::FilterCase fc, int ticks) {
  g_allocations = 0;
  g_counting = true;
  int ok = 0;
  for (int i = 0; i < ticks; ++i) {
    const FilterOutput& out = fc.Tick();
    ok += out.status == FilterStatus::kOk || out.status == FilterStatus::kRelaxed;
  }
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_EQ(ok, ticks);  // every tick solved (exact or relaxed), none fell back
}

TEST(SafetyFilterAllocation, RectangleTick) { ExpectNoAllocation(testing::RectangleCase(), 150); }

// The least-squares relaxations (controller.relaxation soft_bounds /
// soft_bounds_clip): the rectangle's bounded U makes many ticks infeasible.
TEST(SafetyFilterAllocation, RectangleTickSoftRelaxations) {
  for (RelaxationMode mode : {RelaxationMode::kSoftBounds, RelaxationMode::kSoftBoundsClip}) {
    testing::FilterCase fc = testing::RectangleCase(mode);
    int relaxed = 0;
    for (int i = 0; i < 80; ++i) relaxed += fc.Tick().status == FilterStatus::kRelaxed;  // reach the relaxed ticks
    EXPECT_GT(relaxed, 0) << EnumName(mode);
    ExpectNoAllocation(std::move(fc), 100);
  }
}

// The escape (controller.escape: horizon): the pinch's relaxed ticks plan
// over the candidates and blend the chosen one in through a second QP.
TEST(SafetyFilterAllocation, PinchTickWithEscape) {
  testing::FilterCase fc = testing::PinchCase(EscapeMode::kHorizon);
  for (int i = 0; i < 30; ++i) fc.Tick();  // the first estimates
  g_allocations = 0;
  g_counting = true;
  int escaped = 0;
  for (int i = 0; i < 60; ++i) escaped += fc.Tick().escaped;
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_GT(escaped, 5);  // the measured ticks include escapes (planning and the blend's QP)
}

// The escape with k = 1 (the rollouts keep psi_D's offsets; culled pairs
// are evaluated first): the rectangle's relaxed ticks.
TEST(SafetyFilterAllocation, RectangleTickWithEscape) {
  testing::FilterCase fc = testing::RectangleCase(RelaxationMode::kHardBounds, EscapeMode::kHorizon);
  for (int i = 0; i < 60; ++i) fc.Tick();
  g_allocations = 0;
  g_counting = true;
  int planned = 0;
  for (int i = 0; i < 100; ++i) planned += fc.Tick().escape_candidates > 0;
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_GT(planned, 0);
}

TEST(SafetyFilterAllocation, ArmSizedTick) { ExpectNoAllocation(testing::ArmSizedCase(), 100); }

// The same with self-collision rows (non-adjacent primitive pairs, both orders).
TEST(SafetyFilterAllocation, ArmSizedTickWithSelfPairs) {
  testing::FilterCase fc = testing::ArmSizedCase({{0, 3}, {0, 5}, {6, 1}, {2, 6}, {1, 4}});
  ASSERT_EQ(fc.filter.num_self_pairs(), 5);
  ASSERT_EQ(fc.filter.num_rows(), 14 + 5);
  const FilterOutput& first = fc.Tick();  // the self rows are real solves, not the failure path
  ASSERT_EQ(first.self.size(), 5u);
  for (const SelfPairBarrier& sb : first.self) EXPECT_EQ(sb.status, PairStatus::kOk);
  ExpectNoAllocation(std::move(fc), 100);
}

// Culling (on by default): far spheres culled outright (bounded U) or
// tentatively (unbounded U), and a far pair whose row binds at the first
// solution, so every tick runs the check-and-solve-again path.
// Also under the far-field modes (docs/spinning.md: class_k, rotation =
// clearance, with culling and without).
struct FarField {
  ClassKMode class_k;
  RotationMode rotation;
  bool cull;
};
constexpr FarField kFarFields[] = {{ClassKMode::kLinear, RotationMode::kFull, true},
                                   {ClassKMode::kLog, RotationMode::kClearance, true},
                                   {ClassKMode::kQuadratic, RotationMode::kClearance, true},
                                   {ClassKMode::kLog, RotationMode::kClearance, false},
                                   {ClassKMode::kQuadratic, RotationMode::kFull, false}};

TEST(SafetyFilterAllocation, CulledTickWithResolve) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  for (const FarField& ff : kFarFields)
  for (const DangerMode danger : {DangerMode::kPaper, DangerMode::kPose, DangerMode::kPoseExact})
  for (const bool bounded : {false, true}) {
    SCOPED_TRACE(EnumName(danger));
    SafetyFilterConfig c;
    c.class_k = ff.class_k;
    c.rotation = ff.rotation;
    c.cull_far_pairs = ff.cull;
    c.params.gamma2 = 0.1;  // the sphere at 10 m still binds at u_ref
    c.danger = danger;
    c.num_inputs = 2;
    c.u_min = Eigen::Vector2d::Constant(bounded ? -60.0 : -kInf);
    c.u_max = Eigen::Vector2d::Constant(bounded ? 60.0 : kInf);
    c.params.k = 1;
    c.params.b = 1;
    std::vector<ObstacleModel> models;
    std::vector<ObstacleState> obs;
    for (int j = 0; j < 60; ++j) {
      ObstacleModel m;
      m.shapes = {Shape::Sphere(0.3), Shape::Box({0.4, 0.2, 0.3})};
      m.X_OP = {Pose(), Pose(Eigen::Vector3d(0.3, 0, 0), Eigen::Matrix3d::Identity())};
      models.push_back(m);
      ObstacleState os;
      const double a = 0.1 * j;
      os.X_WO = Pose((15.0 + j) * Eigen::Vector3d(std::cos(a), std::sin(a), 0), Eigen::Matrix3d::Identity());
      os.v_WO = Eigen::Vector3d(0.2, -0.1, 0);
      os.w_WO = Eigen::Vector3d(0, 0, 0.3);
      os.Sigma_p = 0.01 * Eigen::Matrix3d::Identity();
      os.Sigma_theta = 0.02 * Eigen::Matrix3d::Identity();  // used by the pose modes only
      os.Sigma_ptheta = 0.001 * Eigen::Matrix3d::Identity();
      obs.push_back(os);
    }
    ObstacleModel near;
    near.shapes = {Shape::Sphere(0.5)};
    models.push_back(near);
    ObstacleState os;
    os.X_WO = Pose(Eigen::Vector3d(10, 0, 0), Eigen::Matrix3d::Identity());
    obs.push_back(os);
    SafetyFilter f(c, {Shape::Sphere(0.5)}, models);
    RobotPrimitiveState rp;
    rp.state.X_WR = Pose(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity());
    rp.J = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, 2);
    rp.J(0, 0) = rp.J(1, 1) = 1;
    const std::vector<RobotPrimitiveState> robot{rp};
    const Eigen::VectorXd u_ref = Eigen::Vector2d(50, 1);  // binds the row of the sphere at 10 m
    const FilterOutput& first = f.Step(robot, obs, u_ref);
    const std::string what = std::string(EnumName(ff.class_k)) + "/" + std::string(EnumName(ff.rotation)) +
                             (ff.cull ? " culled" : " unculled") + (bounded ? " bounded" : " unbounded");
    ASSERT_EQ(first.status, FilterStatus::kOk) << what;
    ASSERT_GE(first.num_solves, ff.cull ? 2 : 1) << what;
    ASSERT_EQ(first.num_culled > 0, ff.cull) << what;
    g_allocations = 0;
    g_counting = true;
    int resolved = 0;
    for (int t = 0; t < 50; ++t) resolved += f.Step(robot, obs, u_ref).num_solves >= (ff.cull ? 2 : 1);
    g_counting = false;
    EXPECT_EQ(g_allocations.load(), 0) << what;
    EXPECT_EQ(resolved, 50) << what;
  }
}

// The pose danger modes on a pose-EKF-estimated board near an arm-sized
// robot: measurement, EKF update, the full prediction (orientation
// covariance), psi_D on the 6-D ellipsoid (linearised and exact), the QP.
TEST(SafetyFilterAllocation, PoseDangerTickWithPoseEkf) {
  for (const DangerMode danger : {DangerMode::kPose, DangerMode::kPoseExact}) {
    SCOPED_TRACE(EnumName(danger));
    testing::FilterCase fc = testing::ArmSizedCase();
    SafetyFilterConfig c = fc.filter.config();
    c.danger = danger;
    ObstacleModel board;
    board.shapes = {Shape::Box({0.9, 0.6, 0.02}), Shape::Sphere(0.05)};
    board.X_OP = {Pose(), Pose(Eigen::Vector3d(0.45, 0.3, 0), Eigen::Matrix3d::Identity())};
    std::vector<Shape> prims;
    for (int i = 0; i < 7; ++i) prims.push_back(i < 6 ? Shape::Capsule(0.08, 0.12) : Shape::Sphere(0.12));
    SafetyFilter f(c, prims, {board});
    PoseEkfSettings ks;
    ks.rotation_measurement_covariance = std::pow(0.1, 2) * Eigen::Matrix3d::Identity();
    PoseEkf ekf(ks);
    std::vector<ObstacleState> obs(1);
    std::mt19937 rng(5);
    std::normal_distribution<double> n;
    const Eigen::Matrix3d R0 = ExpSO3(Eigen::Vector3d(0.3, 0.1, 0.2));
    double t = 0;
    auto tick = [&]() -> const FilterOutput& {
      t += 0.01;
      const Eigen::Vector3d p(0.9 - 0.2 * t, 0.0, 0.5);
      const Eigen::Quaterniond q(ExpSO3(Eigen::Vector3d(0.1 * n(rng), 0.1 * n(rng), 0.1 * n(rng))) * R0);
      ekf.Update(t, p + 0.002 * Eigen::Vector3d(n(rng), n(rng), n(rng)), Eigen::Vector4d(q.w(), q.x(), q.y(), q.z()));
      const std::optional<PoseEstimate> e = ekf.PredictAt(t + 0.01);
      obs[0].X_WO = e->pose();
      obs[0].v_WO = e->velocity;
      obs[0].w_WO = e->angular_velocity;
      obs[0].Sigma_p = e->covariance.block<3, 3>(0, 0);
      obs[0].Sigma_theta = e->covariance.block<3, 3>(6, 6);
      obs[0].Sigma_ptheta = e->covariance.block<3, 3>(0, 6);
      return f.Step(fc.robot, obs, fc.u_ref);
    };
    for (int i = 0; i < 5; ++i) tick();  // warm up
    g_allocations = 0;
    g_counting = true;
    int ok = 0, rotated = 0;
    for (int i = 0; i < 100; ++i) {
      const FilterOutput& out = tick();
      ok += out.status == FilterStatus::kOk || out.status == FilterStatus::kRelaxed;
      for (const PairBarrier& pb : out.pairs) rotated += pb.status == PairStatus::kOk && pb.dtheta_D.norm() > 0;
    }
    g_counting = false;
    EXPECT_EQ(g_allocations.load(), 0);
    EXPECT_EQ(ok, 100);
    EXPECT_GT(rotated, 0);  // psi_D really rotated the board
  }
}

}  // namespace
}  // namespace tvcbf
