// ObstacleStateFrom (both estimators) and PlanarRobotStates: every field
// against the estimate it comes from, the finite-difference pose, the planar
// Jacobian against a finite difference of the primitive positions, and the
// errors naming the field.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "tvcbf/barrier/states.h"
#include "tvcbf/common/check.h"

namespace tvcbf {
namespace {

TEST(States, FromCvKalmanEstimate) {
  CvKalmanFilter kf;
  kf.Initialize(0.0, Eigen::Vector3d(1, 2, 0), Eigen::Vector3d(-1, 0.5, 0));
  kf.Update(0.1, Eigen::Vector3d(0.9, 2.06, 0));
  const CvKalmanEstimate e = kf.estimate();
  const Eigen::Matrix3d R = ExpSO3(Eigen::Vector3d(0, 0, 0.3));
  const ObstacleState o = ObstacleStateFrom(e, R, Eigen::Vector3d(0, 0, 2.0), 0.01);
  EXPECT_EQ(o.X_WO.translation(), e.position());
  EXPECT_EQ(o.X_WO.rotation(), R);
  EXPECT_EQ(o.v_WO, e.velocity());
  EXPECT_EQ(o.w_WO, Eigen::Vector3d(0, 0, 2.0));
  EXPECT_TRUE((o.Sigma_p) == (e.covariance.topLeftCorner<3, 3>()));
  EXPECT_GT(o.Sigma_p.trace(), 0);
  EXPECT_TRUE(o.Sigma_theta.isZero());
  EXPECT_EQ(o.fd_dt, 0.01);
  EXPECT_TRUE(o.X_WO_next.translation().isApprox(e.position() + 0.01 * e.velocity(), 1e-15));
  EXPECT_TRUE(o.X_WO_next.rotation().isApprox(ExpSO3(Eigen::Vector3d(0, 0, 0.32)), 1e-14));
  // Without fd_dt the next pose is the pose.
  const ObstacleState o0 = ObstacleStateFrom(e);
  EXPECT_EQ(o0.X_WO_next.translation(), e.position());
  EXPECT_TRUE(o0.X_WO.rotation().isIdentity());
}

TEST(States, FromPoseEstimate) {
  PoseEkf ekf;
  const Eigen::Vector4d q(std::cos(0.2), 0, std::sin(0.2), 0);
  ekf.Update(0.0, Eigen::Vector3d(0.3, 0, 1.0), q);
  ekf.Update(0.01, Eigen::Vector3d(0.3, 0, 0.99), q);
  const PoseEstimate e = *ekf.PredictAt(0.02);
  const ObstacleState o = ObstacleStateFrom(e);
  EXPECT_EQ(o.X_WO.translation(), e.position);
  EXPECT_TRUE(o.X_WO.rotation().isApprox(e.rotation(), 1e-15));
  EXPECT_EQ(o.v_WO, e.velocity);
  EXPECT_EQ(o.w_WO, e.angular_velocity);
  EXPECT_TRUE((o.Sigma_p) == (e.covariance.block<3, 3>(0, 0)));
  EXPECT_TRUE((o.Sigma_theta) == (e.covariance.block<3, 3>(6, 6)));
  EXPECT_TRUE((o.Sigma_ptheta) == (e.covariance.block<3, 3>(0, 6)));
  EXPECT_GT(o.Sigma_theta.trace(), 0);
  // The pose covariance of the estimate has the same blocks.
  const Matrix6d P = e.pose_covariance();
  EXPECT_TRUE((P.topLeftCorner<3, 3>()) == (o.Sigma_p));
  EXPECT_TRUE((P.bottomRightCorner<3, 3>()) == (o.Sigma_theta));
}

TEST(States, PlanarRobot) {
  const std::vector<Eigen::Vector3d> offsets = {Eigen::Vector3d(0.3, 0, 0), Eigen::Vector3d(-0.3, 0.1, 0)};
  std::vector<RobotPrimitiveState> s;
  const Eigen::Vector3d p(1, 2, 0), v(0.5, -0.25, 0);
  PlanarRobotStates(offsets, p, v, s);
  ASSERT_EQ(s.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(s[i].state.X_WR.translation(), p + offsets[i]);
    EXPECT_TRUE(s[i].state.X_WR.rotation().isIdentity());
    EXPECT_EQ(s[i].state.v_WR, v);
    ASSERT_EQ(s[i].J.cols(), 2);
    // [v; w] = J u with u = (v_x, v_y): the origin moves at v, no rotation.
    Vector6d twist;
    twist << v, Eigen::Vector3d::Zero();
    EXPECT_EQ(Vector6d(s[i].J * v.head<2>()), twist);
    // The Jacobian against a finite difference of the pose in u.
    std::vector<RobotPrimitiveState> s2;
    const double du = 1e-3;
    for (int k = 0; k < 2; ++k) {
      Eigen::Vector3d pk = p;
      pk[k] += du;
      PlanarRobotStates(offsets, pk, v, s2);
      const Eigen::Vector3d dp = (s2[i].state.X_WR.translation() - s[i].state.X_WR.translation()) / du;
      EXPECT_TRUE(dp.isApprox(s[i].J.col(k).head<3>(), 1e-9));
    }
  }
  // A non-finite body state goes through (SafetyFilter::Step reports it as invalid_input).
  PlanarRobotStates(offsets, Eigen::Vector3d(NAN, 0, 0), v, s);
  EXPECT_TRUE(std::isnan(s[0].state.X_WR.translation().x()));
  EXPECT_EQ(s[1].state.v_WR, v);
  try {
    PlanarRobotStates({Eigen::Vector3d(INFINITY, 0, 0)}, p, v, s);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("offsets[0]", 0), 0u) << e.what();
  }
}

TEST(States, BadInputNamesTheField) {
  CvKalmanEstimate e;
  e.mean[0] = NAN;
  EXPECT_THROW(ObstacleStateFrom(e), InputError);
  CvKalmanEstimate ok;
  try {
    ObstacleStateFrom(ok, 2 * Eigen::Matrix3d::Identity());
    FAIL();
  } catch (const InputError& err) {
    EXPECT_EQ(std::string(err.what()).rfind("R_WO", 0), 0u) << err.what();
  }
  try {
    ObstacleStateFrom(ok, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), -1);
    FAIL();
  } catch (const InputError& err) {
    EXPECT_EQ(std::string(err.what()).rfind("fd_dt", 0), 0u) << err.what();
  }
}

}  // namespace
}  // namespace tvcbf
