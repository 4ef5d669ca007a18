#include "tvcbf/barrier/barrier.h"

#include <cmath>

#include <gtest/gtest.h>

#include "pair_fixtures.h"
#include "shape_pair_checks.h"
#include "test_shapes.h"

namespace tvcbf {
namespace {

using testing::ForEachShapePair;
using testing::NamedShape;
using testing::PoseSampler;

using testing::At;
using testing::TwistStep;

TEST(Barrier, ApproachSpeedAndInflation) {
  // Paper's moving circles: robot at (-5, -0.5), obstacle at (5, 0) moving at -4 m/s.
  const Eigen::Vector3d pr(-5, -0.5, 0), po(5, 0, 0), vo(-4, 0, 0);
  const double av = ApproachSpeed(pr, Eigen::Vector3d::Zero(), po, vo);
  EXPECT_NEAR(av, 4 * 10 / std::hypot(10, 0.5), 1e-12);
  EXPECT_NEAR(ApproachSpeed(pr, Eigen::Vector3d::Zero(), po, -vo), -av, 1e-12);  // receding
  // The robot moving towards the obstacle adds to the approach speed.
  EXPECT_NEAR(ApproachSpeed(Eigen::Vector3d::Zero(), Eigen::Vector3d(1, 0, 0), po, vo), 5.0, 1e-12);

  PairOptions opt;
  opt.params.b = 1.0;
  PrimitiveState rs{Pose(pr, Eigen::Matrix3d::Identity()), Eigen::Vector3d::Zero()};
  ObstacleState os;
  os.X_WO = Pose(po, Eigen::Matrix3d::Identity());
  os.v_WO = vo;
  const PairBarrier pb = EvaluatePair(Shape::Sphere(0.5), rs, Shape::Sphere(1.5), os, opt);
  ASSERT_EQ(pb.status, PairStatus::kOk);
  EXPECT_NEAR(pb.s_a, av, 1e-12);
  // Sphere-sphere with the obstacle inflated by s_a about its centre.
  EXPECT_NEAR(pb.alpha, (pr - po).norm() / (0.5 + 1.5 * av), 1e-9);
  EXPECT_NEAR(pb.h, pb.alpha - 1.03, 1e-15);
  // kRightHandSide (default): gradients and dh/dt from the uninflated pair.
  const double d = (pr - po).norm();
  EXPECT_NEAR(pb.alpha_lhs, d / 2.0, 1e-9);
  const Eigen::Vector3d n = (po - pr) / d;  // sphere-sphere: dalpha/dp_o = n / (R_A + R_B)
  EXPECT_LT((pb.grad_obstacle.head<3>() - n / 2.0).norm(), 1e-8);
  EXPECT_NEAR(pb.dhdt, n.dot(vo) / 2.0, 1e-8);
  // kWholeConstraint: every term from the inflated pair.
  PairOptions whole = opt;
  whole.inflation = InflationMode::kWholeConstraint;
  const PairBarrier pw = EvaluatePair(Shape::Sphere(0.5), rs, Shape::Sphere(1.5), os, whole);
  EXPECT_NEAR(pw.alpha, pb.alpha, 1e-9);
  EXPECT_NEAR(pw.alpha_lhs, pw.alpha, 1e-15);
  EXPECT_LT((pw.grad_obstacle.head<3>() - n / (0.5 + 1.5 * av)).norm(), 1e-8);
  // Receding: no inflation.
  os.v_WO = -vo;
  EXPECT_EQ(EvaluatePair(Shape::Sphere(0.5), rs, Shape::Sphere(1.5), os, opt).s_a, 1.0);
  // b = 0 disables it.
  os.v_WO = vo;
  opt.params.b = 0;
  EXPECT_EQ(EvaluatePair(Shape::Sphere(0.5), rs, Shape::Sphere(1.5), os, opt).s_a, 1.0);
}

// psi_D lies on the k-ellipsoid, lowers h, and the exact option lowers it further.
TEST(Barrier, DangerPoseOnEllipsoidAndDecreasesH) {
  PoseSampler rng(21);
  int strict_improvements = 0, cases = 0;
  ForEachShapePair(4, [&](const NamedShape& R, const NamedShape& O, int) {
    PrimitiveState rs{rng.Random(Eigen::Vector3d::Zero(), 0.3), Eigen::Vector3d::Zero()};
    ObstacleState os;
    os.X_WO = rng.Random(Eigen::Vector3d(1.5, 0, 0), 0.5);
    Eigen::Matrix3d L = Eigen::Matrix3d::Random() * 0.1;
    os.Sigma_p = L * L.transpose() + 0.002 * Eigen::Matrix3d::Identity();
    PairOptions opt;
    const PairBarrier mean = EvaluatePair(R.shape, rs, O.shape, os, opt);
    opt.params.k = 2.0;
    const PairBarrier paper = EvaluatePair(R.shape, rs, O.shape, os, opt);
    opt.danger = DangerMode::kExact;
    const PairBarrier exact = EvaluatePair(R.shape, rs, O.shape, os, opt);
    ASSERT_EQ(mean.status, PairStatus::kOk);
    ASSERT_EQ(paper.status, PairStatus::kOk);
    ASSERT_EQ(exact.status, PairStatus::kOk);
    const Eigen::Vector3d e = paper.p_D - os.X_WO.translation();
    EXPECT_NEAR(std::sqrt(e.dot(os.Sigma_p.ldlt().solve(e))), 2.0, 1e-9);
    const Eigen::Vector3d ex = exact.p_D - os.X_WO.translation();
    EXPECT_LE(std::sqrt(ex.dot(os.Sigma_p.ldlt().solve(ex))), 2.0 + 1e-9);
    EXPECT_LE(paper.h, mean.h + 1e-12);
    EXPECT_LE(exact.h, paper.h + 1e-12);
    strict_improvements += exact.h < paper.h - 1e-9;
    ++cases;
  });
  // The exact worst case is found strictly lower on anisotropic covariances.
  EXPECT_GT(strict_improvements, cases / 10);
}

TEST(Barrier, DangerDirectionMovesObstacleTowardsRobot) {
  // Isotropic covariance, spheres: p_D is k sigma closer along the centre line.
  PrimitiveState rs{At(0, 0, 0), Eigen::Vector3d::Zero()};
  ObstacleState os;
  os.X_WO = At(3, 4, 0);
  os.Sigma_p = 0.25 * Eigen::Matrix3d::Identity();  // sigma = 0.5
  PairOptions opt;
  opt.params.k = 1.5;
  const PairBarrier pb = EvaluatePair(Shape::Sphere(0.5), rs, Shape::Sphere(1.0), os, opt);
  EXPECT_TRUE((pb.p_D - Eigen::Vector3d(3, 4, 0) * (1 - 0.75 / 5)).norm() < 1e-9) << pb.p_D.transpose();
  EXPECT_NEAR(pb.alpha, (5 - 0.75) / 1.5, 1e-9);
}

// dh/dt from the estimated twist matches a finite difference of h along the
// obstacle's motion, for translation and rotation, on every pair.
TEST(Barrier, AnalyticDhDtMatchesMotion) {
  PoseSampler rng(8);
  ForEachShapePair([&](const NamedShape& R, const NamedShape& O) {
    testing::MovingPair mp = testing::RandomMovingPair(rng, Eigen::Vector3d(1.2, 0.3, 0), 1.0);
    PrimitiveState& rs = mp.robot;
    ObstacleState& os = mp.obstacle;
    PairOptions opt;
    opt.scaling.tolerance = 1e-14;
    const PairBarrier pb = EvaluatePair(R.shape, rs, O.shape, os, opt);
    ASSERT_EQ(pb.status, PairStatus::kOk);
    // h with the obstacle moved along its estimated twist for time s.
    const auto h_after = [&](double s) {
      ObstacleState moved = os;
      moved.X_WO = os.X_WO.Perturbed(TwistStep(os, s));
      return EvaluatePair(R.shape, rs, O.shape, moved, opt).h;
    };
    const double fd = testing::CentralDifference(h_after, 1e-6);
    EXPECT_NEAR(pb.dhdt, fd, 1e-4 * (1 + std::abs(fd)));

    // The finite-difference mode over the prediction agrees too.
    PairOptions fdo = opt;
    fdo.dhdt = DhDtMode::kFiniteDifference;
    ObstacleState pred = os;
    pred.fd_dt = 1e-5;
    pred.X_WO_next = os.X_WO.Perturbed(TwistStep(os, pred.fd_dt));
    EXPECT_NEAR(EvaluatePair(R.shape, rs, O.shape, pred, fdo).dhdt, pb.dhdt, 1e-3 * (1 + std::abs(pb.dhdt)));

    PairOptions st = opt;
    st.dhdt = DhDtMode::kStatic;
    EXPECT_EQ(EvaluatePair(R.shape, rs, O.shape, os, st).dhdt, 0.0);
  });
}

TEST(Barrier, ParamsValidation) {
  BarrierParams p;
  EXPECT_NO_THROW(Validate(p));
  p.beta = -1;
  try {
    Validate(p, "obstacles[2]");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("obstacles[2].beta"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("-1"), std::string::npos) << e.what();
  }
  p = BarrierParams{};
  p.k = std::nan("");
  EXPECT_THROW(Validate(p), std::invalid_argument);
  p = BarrierParams{};
  p.gamma = 0;
  EXPECT_THROW(Validate(p), std::invalid_argument);
}

TEST(Barrier, ScalingFailureIsConservative) {
  PrimitiveState rs{At(0, 0, 0), Eigen::Vector3d::Zero()};
  rs.X_WR.translation().x() = std::nan("");
  ObstacleState os;
  os.X_WO = At(2, 0, 0);
  const PairBarrier pb = EvaluatePair(Shape::Sphere(0.5), rs, Shape::Sphere(1.0), os, PairOptions{});
  EXPECT_EQ(pb.status, PairStatus::kScalingFailed);
  EXPECT_EQ(pb.h, -1.03);
  EXPECT_TRUE(pb.grad_robot.allFinite());
}

}  // namespace
}  // namespace tvcbf
