// The pose danger modes (DangerMode::kPose, kPoseExact): the worst pose on the
// k-ellipsoid of the joint 6-D position-orientation distribution.
#include "tvcbf/barrier/barrier.h"

#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>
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

// A random symmetric positive definite 6 x 6 covariance: position block of
// ~ (0.1 m)^2, orientation block of ~ (0.15 rad)^2, with cross terms.
Matrix6d RandomCovariance(unsigned seed, bool cross = true, double rotation_scale = 0.15) {
  std::srand(seed);
  Matrix6d L = Matrix6d::Random();
  L.topRows<3>() *= 0.1;
  L.bottomRows<3>() *= rotation_scale;
  Matrix6d S = L * L.transpose();
  S.diagonal().head<3>().array() += 0.002;
  S.diagonal().tail<3>().array() += 0.003;
  if (!cross) {
    S.topRightCorner<3, 3>().setZero();
    S.bottomLeftCorner<3, 3>().setZero();
  }
  return S;
}

void SetCovariance(const Matrix6d& S, ObstacleState* os) {
  os->Sigma_p = S.topLeftCorner<3, 3>();
  os->Sigma_ptheta = S.topRightCorner<3, 3>();
  os->Sigma_theta = S.bottomRightCorner<3, 3>();
}

Vector6d Offset(const PairBarrier& pb, const ObstacleState& os) {
  Vector6d d;
  d << pb.p_D - os.X_WO.translation(), pb.dtheta_D;
  return d;
}

// Mahalanobis distance with the pseudo-inverse (an eigendecomposition, not
// the LDLT the library uses); infinite if d leaves the range of S.
double Mahalanobis(const Matrix6d& S, const Vector6d& d) {
  const Eigen::SelfAdjointEigenSolver<Matrix6d> es(S);
  const double tol = 1e-12 * es.eigenvalues().cwiseAbs().maxCoeff();
  double m2 = 0;
  for (int i = 0; i < 6; ++i) {
    const double c = es.eigenvectors().col(i).dot(d);
    if (es.eigenvalues()[i] > tol) {
      m2 += c * c / es.eigenvalues()[i];
    } else if (std::abs(c) > 1e-9) {
      return std::numeric_limits<double>::infinity();
    }
  }
  return std::sqrt(m2);
}

// The linearised minimiser against a second algorithm: sampled points on the
// ellipsoid never do better (d = k L u / |u|, S = L L^T), and its value and
// Mahalanobis distance are the closed forms.
TEST(BarrierPose, OffsetIsTheLinearMinimiserOnTheEllipsoid) {
  PoseSampler rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const Matrix6d S = RandomCovariance(100 + trial);
    Vector6d g;
    g << rng.Gaussian3(1.0), rng.Gaussian3(0.5);
    const double k = 2.5;
    const Vector6d d = DangerPoseOffset(S, k, g);
    EXPECT_NEAR(Mahalanobis(S, d), k, 1e-9);
    EXPECT_NEAR(g.dot(d), -k * std::sqrt(g.dot(S * g)), 1e-12);
    const Matrix6d L = S.llt().matrixL();
    for (int s = 0; s < 200; ++s) {
      Vector6d u;
      u << rng.Gaussian3(1.0), rng.Gaussian3(1.0);
      const Vector6d e = k * L * u / u.norm();
      EXPECT_GE(g.dot(e), g.dot(d) - 1e-12);
    }
  }
}

// The worst pose lies on the 6-D k-ellipsoid; for a rotational uncertainty of
// a few degrees (rotation_scale) it lowers h; the exact variant stays in the
// ellipsoid and its h is <= both the linearised pose's and the mean's (for
// any uncertainty: at rotation_scale 0.15, k = 2 the offsets reach tens of
// degrees and the first-order pose can raise h).
void CheckEllipsoidAndDecrease(double rotation_scale, bool pose_below_mean, int* cases, int* strict, int* raised) {
  PoseSampler rng(22);
  ForEachShapePair(3, [&](const NamedShape& R, const NamedShape& O, int t) {
    PrimitiveState rs{rng.Random(Eigen::Vector3d::Zero(), 0.3), Eigen::Vector3d::Zero()};
    ObstacleState os;
    os.X_WO = rng.Random(Eigen::Vector3d(1.5, 0, 0), 0.5);
    const Matrix6d S = RandomCovariance(7 + 31 * t + *cases, true, rotation_scale);
    SetCovariance(S, &os);
    PairOptions opt;
    const PairBarrier mean = EvaluatePair(R.shape, rs, O.shape, os, opt);
    opt.params.k = 2.0;
    opt.danger = DangerMode::kPose;
    const PairBarrier pose = EvaluatePair(R.shape, rs, O.shape, os, opt);
    opt.danger = DangerMode::kPoseExact;
    const PairBarrier exact = EvaluatePair(R.shape, rs, O.shape, os, opt);
    ASSERT_EQ(mean.status, PairStatus::kOk);
    ASSERT_EQ(pose.status, PairStatus::kOk);
    ASSERT_EQ(exact.status, PairStatus::kOk);
    EXPECT_NEAR(Mahalanobis(S, Offset(pose, os)), 2.0, 1e-9);
    EXPECT_LE(Mahalanobis(S, Offset(exact, os)), 2.0 + 1e-9);
    if (pose_below_mean) *raised += pose.h > mean.h + 1e-12;
    EXPECT_LE(exact.h, pose.h + 1e-12);
    EXPECT_LE(exact.h, mean.h + 1e-12);
    EXPECT_TRUE(std::isfinite(pose.h) && pose.grad_obstacle.allFinite() && pose.grad_robot.allFinite());
    EXPECT_TRUE(std::isfinite(exact.h) && exact.grad_obstacle.allFinite() && exact.grad_robot.allFinite());
    *strict += exact.h < pose.h - 1e-9;
    ++*cases;
  });
}

TEST(BarrierPose, DangerPoseOnSixDEllipsoidAndDecreasesH) {
  int cases = 0, strict = 0, raised = 0;
  CheckEllipsoidAndDecrease(0.03, true, &cases, &strict, &raised);
  // First order: the linearised pose lowers h on (almost) every pair; it can
  // raise it where h is far from linear over the ellipsoid (a witness at a
  // cone's or cylinder's rim: 2 of the 243 pairs here).
  EXPECT_LE(raised, cases / 40) << raised << " of " << cases;
  CheckEllipsoidAndDecrease(0.15, false, &cases, &strict, &raised);
  EXPECT_GT(strict, cases / 10);  // the refinement finds lower h on some
}

// The 6-D linearisation: h at the danger pose against the first-order
// prediction h0 - k sqrt(g^T Sigma g) for small k, with g the mean's 6-D
// gradient, itself checked against central differences of h over
// Pose::Perturbed (the world-frame [dp, dtheta] convention).
TEST(BarrierPose, LinearisationMatchesFiniteDifferences) {
  PoseSampler rng(5);
  ForEachShapePair(2, [&](const NamedShape& R, const NamedShape& O, int t) {
    PrimitiveState rs{rng.Random(Eigen::Vector3d::Zero(), 0.3), Eigen::Vector3d::Zero()};
    ObstacleState os;
    os.X_WO = rng.Random(Eigen::Vector3d(1.3, 0.2, 0), 0.3);
    const Matrix6d S = RandomCovariance(50 + t);
    SetCovariance(S, &os);
    PairOptions opt;
    opt.scaling.tolerance = 1e-14;
    const PairBarrier mean = EvaluatePair(R.shape, rs, O.shape, os, opt);
    ASSERT_EQ(mean.status, PairStatus::kOk);
    const Vector6d g = mean.grad_obstacle;
    for (int i = 0; i < 6; ++i) {
      const auto h_at = [&](double e) {
        ObstacleState moved = os;
        moved.X_WO = os.X_WO.Perturbed(e * Vector6d::Unit(i));
        return EvaluatePair(R.shape, rs, O.shape, moved, opt).h;
      };
      const double fd = testing::CentralDifference(h_at, 1e-6);
      EXPECT_NEAR(g[i], fd, 1e-4 * (1 + std::abs(fd))) << "component " << i;
    }
    const double q = std::sqrt(g.dot(S * g));
    opt.danger = DangerMode::kPose;
    for (const double k : {1e-2, 1e-3}) {
      opt.params.k = k;
      const PairBarrier pose = EvaluatePair(R.shape, rs, O.shape, os, opt);
      ASSERT_EQ(pose.status, PairStatus::kOk);
      const double predicted = mean.h - k * q;
      // The first-order error is O(k^2): a few percent of the change at k = 1e-2.
      EXPECT_NEAR(pose.h, predicted, 0.05 * k * q + 1e-9) << "k = " << k;
    }
  });
}

// With zero orientation covariance the pose mode is the position-only
// construction: identical to eq:p_danger (kPaper) for an isotropic Sigma_p,
// the position-only linearised minimiser in general (which lowers the
// linearised h at least as much as eq:p_danger: Cauchy-Schwarz), no rotation.
TEST(BarrierPose, ZeroOrientationCovarianceIsThePositionOnlyPose) {
  PoseSampler rng(9);
  ForEachShapePair(2, [&](const NamedShape& R, const NamedShape& O, int) {
    PrimitiveState rs{rng.Random(Eigen::Vector3d::Zero(), 0.3), Eigen::Vector3d::Zero()};
    ObstacleState os;
    os.X_WO = rng.Random(Eigen::Vector3d(1.5, 0, 0), 0.4);
    os.Sigma_p = 0.04 * Eigen::Matrix3d::Identity();
    PairOptions opt;
    opt.params.k = 2.0;
    const PairBarrier paper = EvaluatePair(R.shape, rs, O.shape, os, opt);
    opt.danger = DangerMode::kPose;
    const PairBarrier pose = EvaluatePair(R.shape, rs, O.shape, os, opt);
    ASSERT_EQ(paper.status, PairStatus::kOk);
    ASSERT_EQ(pose.status, PairStatus::kOk);
    EXPECT_LT((pose.p_D - paper.p_D).norm(), 1e-12);
    EXPECT_EQ(pose.dtheta_D, Eigen::Vector3d::Zero());
    EXPECT_NEAR(pose.h, paper.h, 1e-12);
    EXPECT_LT((pose.grad_robot - paper.grad_robot).norm(), 1e-9);

    // Anisotropic Sigma_p.
    Eigen::Matrix3d L = Eigen::Matrix3d::Random() * 0.15;
    os.Sigma_p = L * L.transpose() + 0.001 * Eigen::Matrix3d::Identity();
    opt.danger = DangerMode::kPaper;
    const PairBarrier paper2 = EvaluatePair(R.shape, rs, O.shape, os, opt);
    opt.danger = DangerMode::kPose;
    const PairBarrier pose2 = EvaluatePair(R.shape, rs, O.shape, os, opt);
    opt.params.k = 0;
    const Eigen::Vector3d g = EvaluatePair(R.shape, rs, O.shape, os, opt).grad_obstacle.head<3>();
    const Eigen::Vector3d expect =
        os.X_WO.translation() - 2.0 * os.Sigma_p * g / std::sqrt(g.dot(os.Sigma_p * g));
    EXPECT_LT((pose2.p_D - expect).norm(), 1e-12);
    EXPECT_EQ(pose2.dtheta_D, Eigen::Vector3d::Zero());
    EXPECT_LE(g.dot(pose2.p_D - os.X_WO.translation()), g.dot(paper2.p_D - os.X_WO.translation()) + 1e-12);
  });
}

// A long thin bar with the robot near one end: its orientation uncertainty
// matters, and the pose mode lowers h (strictly) below the position-only pose
// for the same position covariance (no cross term: g^T Sigma g >= g_p^T Sigma_p g_p).
TEST(BarrierPose, OrientationUncertaintyLowersHBelowPositionOnly) {
  const Shape bar = Shape::Box(Eigen::Vector3d(3.0, 0.1, 0.4));
  PrimitiveState rs{At(1.3, 0.8, 0), Eigen::Vector3d::Zero()};
  ObstacleState os;
  os.X_WO = At(0, 0, 0);
  os.Sigma_p = 0.01 * 0.01 * Eigen::Matrix3d::Identity();
  os.Sigma_theta = Eigen::Vector3d(1e-8, 1e-8, std::pow(5 * M_PI / 180, 2)).asDiagonal();
  PairOptions opt;
  opt.params.k = 2.0;
  const PairBarrier paper = EvaluatePair(Shape::Sphere(0.3), rs, bar, os, opt);
  opt.danger = DangerMode::kPose;
  const PairBarrier pose = EvaluatePair(Shape::Sphere(0.3), rs, bar, os, opt);
  opt.danger = DangerMode::kPoseExact;
  const PairBarrier exact = EvaluatePair(Shape::Sphere(0.3), rs, bar, os, opt);
  ASSERT_EQ(pose.status, PairStatus::kOk);
  EXPECT_LT(pose.h, paper.h - 0.05);
  EXPECT_LE(exact.h, pose.h + 1e-12);
  // It turns the bar's near end towards the robot: a positive rotation about z.
  EXPECT_GT(pose.dtheta_D.z(), 0.1);
  // Random covariances without cross term: the linearised decrease is at least
  // the position-only one.
  PoseSampler rng(13);
  for (int t = 0; t < 20; ++t) {
    const Matrix6d S = RandomCovariance(300 + t, /*cross=*/false);
    Vector6d g;
    g << rng.Gaussian3(1.0), rng.Gaussian3(1.0);
    const double q6 = std::sqrt(g.dot(S * g));
    const double q3 = std::sqrt(g.head<3>().dot(S.topLeftCorner<3, 3>() * g.head<3>()));
    EXPECT_GE(q6, q3 - 1e-15);
  }
}

// Zero, singular, indefinite and non-finite covariances: never NaN.
TEST(BarrierPose, DegenerateCovariancesGiveNoNaN) {
  PrimitiveState rs{At(0, 0, 0), Eigen::Vector3d::Zero()};
  const Shape bar = Shape::Box(Eigen::Vector3d(2.0, 0.1, 0.3));
  ObstacleState os;
  os.X_WO = Pose(Eigen::Vector3d(1.5, 0.4, 0), ExpSO3(Eigen::Vector3d(0.2, -0.1, 0.7)));
  PairOptions opt;
  const PairBarrier mean = EvaluatePair(Shape::Sphere(0.3), rs, bar, os, opt);
  opt.params.k = 3.0;
  for (const DangerMode mode : {DangerMode::kPose, DangerMode::kPoseExact}) {
    opt.danger = mode;
    SCOPED_TRACE(EnumName(mode));
    // Zero covariance: the mean.
    const PairBarrier z = EvaluatePair(Shape::Sphere(0.3), rs, bar, os, opt);
    EXPECT_EQ(z.status, PairStatus::kOk);
    EXPECT_EQ(z.p_D, os.X_WO.translation());
    EXPECT_EQ(z.dtheta_D, Eigen::Vector3d::Zero());
    EXPECT_EQ(z.h, mean.h);
    EXPECT_EQ(z.grad_robot, mean.grad_robot);
    // Rank one (orientation about z only, no position): on the degenerate
    // ellipsoid, a pure rotation about z.
    ObstacleState s1 = os;
    s1.Sigma_theta(2, 2) = 0.01;
    const PairBarrier r1 = EvaluatePair(Shape::Sphere(0.3), rs, bar, s1, opt);
    EXPECT_EQ(r1.status, PairStatus::kOk);
    EXPECT_TRUE(std::isfinite(r1.h) && r1.grad_robot.allFinite() && r1.p_D.allFinite());
    EXPECT_EQ(r1.p_D, os.X_WO.translation());
    EXPECT_LE(std::abs(r1.dtheta_D.z()), 0.3 + 1e-12);
    if (mode == DangerMode::kPose) {
      EXPECT_NEAR(std::abs(r1.dtheta_D.z()), 0.3, 1e-12);
    }
    EXPECT_EQ(r1.dtheta_D.head<2>(), Eigen::Vector2d::Zero());
    EXPECT_LT(r1.h, mean.h);
    // Perfectly correlated position and orientation (rank 3 of 6).
    ObstacleState s2 = os;
    Eigen::Matrix<double, 6, 3> B;
    B << 0.1 * Eigen::Matrix3d::Identity(), 0.05 * Eigen::Matrix3d::Identity();
    SetCovariance(B * B.transpose(), &s2);
    const PairBarrier r2 = EvaluatePair(Shape::Sphere(0.3), rs, bar, s2, opt);
    EXPECT_TRUE(std::isfinite(r2.h) && r2.grad_robot.allFinite());
    EXPECT_LE(Mahalanobis(B * B.transpose(), Offset(r2, s2)), 3.0 + 1e-9);
    // Indefinite or non-finite: no ellipsoid, the mean.
    for (const double bad : {-0.01, std::nan(""), std::numeric_limits<double>::infinity()}) {
      ObstacleState s3 = os;
      s3.Sigma_p = 0.01 * Eigen::Matrix3d::Identity();
      s3.Sigma_theta(1, 1) = bad;
      const PairBarrier r3 = EvaluatePair(Shape::Sphere(0.3), rs, bar, s3, opt);
      EXPECT_EQ(r3.status, PairStatus::kOk);
      EXPECT_EQ(r3.p_D, os.X_WO.translation());
      EXPECT_EQ(r3.h, mean.h);
    }
  }
  // The offset routine itself.
  Vector6d g = Vector6d::Ones();
  EXPECT_EQ(DangerPoseOffset(Matrix6d::Zero(), 2.0, g), Vector6d::Zero());
  EXPECT_EQ(DangerPoseOffset(Matrix6d::Identity(), 0.0, g), Vector6d::Zero());
  EXPECT_EQ(DangerPoseOffset(Matrix6d::Identity(), 2.0, Vector6d::Zero()), Vector6d::Zero());
  g[0] = std::nan("");
  EXPECT_EQ(DangerPoseOffset(Matrix6d::Identity(), 2.0, g), Vector6d::Zero());
  Matrix6d indefinite = Matrix6d::Identity();
  indefinite(0, 0) = -1;
  EXPECT_EQ(DangerPoseOffset(indefinite, 2.0, Vector6d::Ones()), Vector6d::Zero());
}

// The covariance carried to an offset primitive against a finite-difference
// Jacobian of the map from the body offset to the primitive's pose offset.
TEST(BarrierPose, PrimitiveCovarianceMatchesFiniteDifferenceJacobian) {
  PoseSampler rng(17);
  for (int t = 0; t < 10; ++t) {
    const Pose X_WO = rng.Random(Eigen::Vector3d(1, 2, 3), 1.0);
    const Pose X_OP = rng.Random(Eigen::Vector3d(0.5, -0.2, 0.1), 0.5);
    const Pose X_WP = X_WO * X_OP;
    const Matrix6d S = RandomCovariance(500 + t);
    // Primitive offset of the perturbed body: [p_P' - p_P; log(R_P' R_P^T)].
    const auto offset = [&](const Vector6d& d) {
      const Pose Xp = X_WO.Perturbed(d) * X_OP;
      const Eigen::AngleAxisd aa(Xp.rotation() * X_WP.rotation().transpose());
      Vector6d o;
      o << Xp.translation() - X_WP.translation(), aa.angle() * aa.axis();
      return o;
    };
    Matrix6d A;
    const double e = 1e-6;
    for (int i = 0; i < 6; ++i) A.col(i) = (offset(e * Vector6d::Unit(i)) - offset(-e * Vector6d::Unit(i))) / (2 * e);
    const Matrix6d expect = A * S * A.transpose();
    const Matrix6d got = PrimitivePoseCovariance(S, X_WP.translation() - X_WO.translation());
    EXPECT_LT((got - expect).norm(), 1e-8 * (1 + expect.norm()));
  }
}

TEST(BarrierPose, ModeNames) {
  EXPECT_EQ(EnumName(DangerMode::kPose), std::string("pose"));
  EXPECT_EQ(EnumName(DangerMode::kPoseExact), std::string("pose_exact"));
  EXPECT_TRUE(IsPoseDangerMode(DangerMode::kPose));
  EXPECT_FALSE(IsPoseDangerMode(DangerMode::kExact));
}

}  // namespace
}  // namespace tvcbf
