// The far-field options of the TVCBF row (docs/spinning.md): the extended
// class-K functions (ClassKMode) and the clearance rotational term
// (RotationMode::kClearance). Checked: they are today's at and below h = 0,
// the log mode is exactly the log barrier ln(alpha* / beta)'s row (its
// gradients and dh/dt by finite differences of alpha* solves), and the
// clearance term against finite differences of alpha* under rotation.
#include "tvcbf/barrier/barrier.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "pair_fixtures.h"
#include "shape_pair_checks.h"
#include "test_shapes.h"

namespace tvcbf {
namespace {

using testing::ForEachShapePair;
using testing::NamedShape;
using testing::PoseSampler;

constexpr ClassKMode kModes[] = {ClassKMode::kLinear, ClassKMode::kQuadratic, ClassKMode::kLog};

TEST(FarField, ClassKIsLinearAtAndBelowZero) {
  BarrierParams p;
  p.gamma = 1.7;
  p.beta = 1.03;
  p.gamma2 = 0.8;
  for (ClassKMode m : kModes) {
    for (double h : {-1.03, -0.5, -1e-9, 0.0}) {
      EXPECT_EQ(ClassK(m, p, h), p.gamma * h) << EnumName(m) << " h=" << h;
      EXPECT_EQ(ClassKSlope(m, p, h), p.gamma) << EnumName(m);
    }
    EXPECT_EQ(ClassK(m, p, 0.0), 0.0);
  }
}

TEST(FarField, ClassKValuesSlopesAndGrowth) {
  BarrierParams p;
  p.gamma = 1.3;
  p.beta = 1.1;
  p.gamma2 = 0.4;
  for (double h : {1e-6, 1e-3, 0.1, 1.0, 10.0, 100.0}) {
    EXPECT_EQ(ClassK(ClassKMode::kLinear, p, h), p.gamma * h);
    EXPECT_NEAR(ClassK(ClassKMode::kQuadratic, p, h), p.gamma * h + p.gamma2 * h * h, 1e-12 * (1 + h * h));
    const double alpha = h + p.beta;
    EXPECT_NEAR(ClassK(ClassKMode::kLog, p, h), p.gamma * alpha * std::log(alpha / p.beta), 1e-12 * (1 + h * h));
    for (ClassKMode m : kModes) {
      // Never below the linear one, slope = finite difference, increasing.
      EXPECT_GE(ClassK(m, p, h), p.gamma * h) << EnumName(m);
      const double e = 1e-6 * std::max(1.0, h);
      const double fd = (ClassK(m, p, h + e) - ClassK(m, p, h - e)) / (2 * e);
      EXPECT_NEAR(ClassKSlope(m, p, h), fd, 1e-6 * (1 + fd)) << EnumName(m) << " h=" << h;
      EXPECT_GE(ClassKSlope(m, p, h), p.gamma);
    }
  }
  // Near h = 0 the extended functions agree with gamma h to second order.
  for (ClassKMode m : kModes) {
    const double h = 1e-4;
    EXPECT_NEAR(ClassK(m, p, h), p.gamma * h, 1.0 * h * h) << EnumName(m);
  }
  EXPECT_TRUE(std::isinf(ClassK(ClassKMode::kLog, p, std::numeric_limits<double>::infinity())));
}

TEST(FarField, Gamma2Validation) {
  BarrierParams p;
  p.gamma2 = -0.5;
  try {
    Validate(p, "controller");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("controller.gamma2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("-0.5"), std::string::npos) << e.what();
  }
  p.gamma2 = std::nan("");
  EXPECT_THROW(Validate(p), std::invalid_argument);
  p.gamma2 = 0;
  EXPECT_NO_THROW(Validate(p));
}

// The log barrier H = ln(alpha* / beta): its robot-pose gradient and its time
// derivative by finite differences of alpha* solves equal the pair's
// grad_robot / alpha and dhdt / alpha, so the row of class_k = log,
//   grad_robot u >= -gamma alpha ln(alpha / beta) - dhdt,
// is alpha > 0 times the log barrier's row dH/dx u >= -gamma H - dH/dt.
TEST(FarField, LogBarrierGradientsByFiniteDifferences) {
  PoseSampler rng(31);
  ForEachShapePair([&](const NamedShape& R, const NamedShape& O) {
    testing::MovingPair mp = testing::RandomMovingPair(rng, Eigen::Vector3d(2.5, 0.4, 0), 1.0);
    PrimitiveState& rs = mp.robot;
    ObstacleState& os = mp.obstacle;
    PairOptions opt;
    opt.scaling.tolerance = 1e-14;
    const PairBarrier pb = EvaluatePair(R.shape, rs, O.shape, os, opt);
    ASSERT_EQ(pb.status, PairStatus::kOk);
    const double beta = opt.params.beta;
    const auto H = [&](const PrimitiveState& r, const ObstacleState& o) {
      const ScalingResult s = ComputeScaling(R.shape, r.X_WR, O.shape, o.X_WO, opt.scaling);
      return std::log(s.alpha / beta);
    };
    Vector6d fd;
    for (int k = 0; k < 6; ++k) {
      const auto f = [&](double e) {
        PrimitiveState moved = rs;
        Vector6d d = Vector6d::Zero();
        d[k] = e;
        moved.X_WR = rs.X_WR.Perturbed(d);
        return H(moved, os);
      };
      fd[k] = testing::CentralDifference(f, 1e-6);
    }
    const Vector6d grad_H = pb.grad_robot / pb.alpha;
    EXPECT_LT((grad_H - fd).norm(), 1e-4 * (1 + fd.norm())) << R.name << " x " << O.name;
    const auto along = [&](double s) {
      ObstacleState moved = os;
      moved.X_WO = os.X_WO.Perturbed(testing::TwistStep(os, s));
      return H(rs, moved);
    };
    const double dHdt = testing::CentralDifference(along, 1e-6);
    EXPECT_NEAR(pb.dhdt / pb.alpha, dHdt, 1e-4 * (1 + std::abs(dHdt))) << R.name << " x " << O.name;
    // The rows agree after scaling by alpha.
    const double lhs_log = -opt.params.gamma * std::log(pb.alpha / beta) - dHdt;
    const double lhs_k = -ClassK(ClassKMode::kLog, opt.params, pb.h) - pb.dhdt;
    EXPECT_NEAR(lhs_k, pb.alpha * lhs_log, 1e-4 * (1 + std::abs(lhs_k)));
  });
}

// kClearance: the rotational part of dh/dt times min(1, beta / alpha); the
// rotational part by finite differences of alpha* under the obstacle's
// rotation alone (the translational part unchanged).
TEST(FarField, ClearanceRotationTermByFiniteDifferences) {
  PoseSampler rng(32);
  ForEachShapePair([&](const NamedShape& R, const NamedShape& O) {
    testing::MovingPair mp = testing::RandomMovingPair(rng, Eigen::Vector3d(3.0, 0.5, 0), 1.5);
    PrimitiveState& rs = mp.robot;
    ObstacleState& os = mp.obstacle;
    PairOptions full;
    full.scaling.tolerance = 1e-14;
    PairOptions clear = full;
    clear.rotation = RotationMode::kClearance;
    const PairBarrier a = EvaluatePair(R.shape, rs, O.shape, os, full);
    const PairBarrier b = EvaluatePair(R.shape, rs, O.shape, os, clear);
    ASSERT_EQ(a.status, PairStatus::kOk);
    EXPECT_EQ(a.h, b.h);
    EXPECT_EQ(a.grad_robot, b.grad_robot);
    const auto alpha_after = [&](const Vector6d& dir, double s) {
      ObstacleState moved = os;
      moved.X_WO = os.X_WO.Perturbed(s * dir);
      return ComputeScaling(R.shape, rs.X_WR, O.shape, moved.X_WO, full.scaling).alpha;
    };
    Vector6d tr, rot;
    tr << os.v_WO, Eigen::Vector3d::Zero();
    rot << Eigen::Vector3d::Zero(), os.w_WO;
    const double d_tr = testing::CentralDifference([&](double s) { return alpha_after(tr, s); }, 1e-6);
    const double d_rot = testing::CentralDifference([&](double s) { return alpha_after(rot, s); }, 1e-6);
    ASSERT_GT(a.alpha, full.params.beta);
    EXPECT_NEAR(a.dhdt, d_tr + d_rot, 1e-4 * (1 + std::abs(a.dhdt))) << R.name << " x " << O.name;
    EXPECT_NEAR(b.dhdt, d_tr + d_rot * full.params.beta / a.alpha, 1e-4 * (1 + std::abs(b.dhdt)))
        << R.name << " x " << O.name;
  });
}

// At and inside h = 0 (alpha <= beta) the clearance term is the full one: the
// row at the boundary, hence the safe set, is unchanged.
TEST(FarField, RowAtBoundaryUnchanged) {
  // Sphere 0.5 and box half-extent 1 along x: alpha* = d / 1.5; alpha = beta at d = 1.5 beta.
  const Shape robot = Shape::Sphere(0.5), bar = Shape::Box({2.0, 0.3, 0.3});
  PairOptions base;
  base.scaling.tolerance = 1e-14;
  for (double d : {1.0, 1.4, 1.5 * 1.03 * (1 - 1e-9)}) {
    PrimitiveState rs{Pose(), Eigen::Vector3d::Zero()};
    ObstacleState os;
    os.X_WO = Pose(Eigen::Vector3d(d, 0, 0), Eigen::Matrix3d::Identity());
    os.v_WO = Eigen::Vector3d(-0.5, 0.2, 0);
    os.w_WO = Eigen::Vector3d(0.1, -0.4, 2.0);
    const PairBarrier a = EvaluatePair(robot, rs, bar, os, base);
    ASSERT_LE(a.alpha, base.params.beta);
    PairOptions c = base;
    c.rotation = RotationMode::kClearance;
    const PairBarrier b = EvaluatePair(robot, rs, bar, os, c);
    EXPECT_EQ(a.dhdt, b.dhdt) << d;
    for (ClassKMode m : kModes) {
      EXPECT_EQ(-ClassK(m, base.params, a.h) - a.dhdt, -base.params.gamma * a.h - a.dhdt) << EnumName(m);
    }
  }
}

}  // namespace
}  // namespace tvcbf
