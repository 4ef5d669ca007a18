#include "tvcbf/geometry/pose.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace tvcbf {
namespace {

TEST(Pose, QuaternionIsNormalisedAndWxyz) {
  // 90 degrees about z, given unnormalised: [w, x, y, z] = 2 [cos 45, 0, 0, sin 45].
  const double c = std::cos(std::numbers::pi / 4);
  const Pose X = Pose::FromPositionQuaternion(Eigen::Vector3d(1, 2, 3), Eigen::Vector4d(2 * c, 0, 0, 2 * c));
  EXPECT_TRUE(X.rotation().isApprox(Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix(), 1e-14));
  EXPECT_TRUE((X.ToWorld(Eigen::Vector3d(1, 0, 0)) - Eigen::Vector3d(1, 3, 3)).norm() < 1e-14);
}

TEST(Pose, BadQuaternionThrowsWithValue) {
  EXPECT_THROW(Pose::FromPositionQuaternion(Eigen::Vector3d::Zero(), Eigen::Vector4d::Zero()), std::invalid_argument);
  try {
    Pose::FromPositionQuaternion(Eigen::Vector3d::Zero(), Eigen::Vector4d(1, std::nan(""), 0, 0));
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("quaternion"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("nan"), std::string::npos) << e.what();
  }
  EXPECT_THROW(Pose::FromPositionQuaternion(Eigen::Vector3d(INFINITY, 0, 0), Eigen::Vector4d(1, 0, 0, 0)),
               std::invalid_argument);
}

TEST(Pose, ExpSO3MatchesAngleAxisAndWorldFramePerturbation) {
  const Eigen::Vector3d w(0.3, -0.2, 0.9);
  EXPECT_TRUE(ExpSO3(w).isApprox(Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix(), 1e-14));
  EXPECT_TRUE(ExpSO3(Eigen::Vector3d::Zero()).isIdentity());
  const Pose X(Eigen::Vector3d(1, 0, 0), Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitX()).toRotationMatrix());
  Vector6d d;
  d << 0.1, 0.2, 0.3, 0, 0, 1e-3;
  const Pose Y = X.Perturbed(d);
  EXPECT_TRUE((Y.translation() - Eigen::Vector3d(1.1, 0.2, 0.3)).norm() < 1e-15);
  // R <- exp([dtheta]x) R: a world-frame rotation.
  EXPECT_TRUE(Y.rotation().isApprox(ExpSO3(Eigen::Vector3d(0, 0, 1e-3)) * X.rotation(), 1e-15));
}

TEST(Pose, CompositionAndInverseMatchEigenIsometry) {
  // Independent reference: Eigen::Isometry3d built from the same rotation and translation.
  const Eigen::Matrix3d R_WO = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, -1).normalized()).toRotationMatrix();
  const Eigen::Matrix3d R_OP = Eigen::AngleAxisd(-1.9, Eigen::Vector3d(0.3, -1, 0.2).normalized()).toRotationMatrix();
  const Pose X_WO(Eigen::Vector3d(1.5, -2, 0.25), R_WO), X_OP(Eigen::Vector3d(-0.3, 0.1, 2), R_OP);
  Eigen::Isometry3d T_WO = Eigen::Isometry3d::Identity(), T_OP = Eigen::Isometry3d::Identity();
  T_WO.linear() = R_WO;
  T_WO.translation() = X_WO.translation();
  T_OP.linear() = R_OP;
  T_OP.translation() = X_OP.translation();
  const Pose X_WP = X_WO * X_OP;
  const Eigen::Isometry3d T_WP = T_WO * T_OP;
  EXPECT_LT((X_WP.translation() - T_WP.translation()).norm(), 1e-14);
  EXPECT_LT((X_WP.rotation() - T_WP.linear()).norm(), 1e-14);
  const Eigen::Vector3d p_PQ(0.4, -0.5, 0.6);
  EXPECT_LT((X_WP * p_PQ - T_WP * p_PQ).norm(), 1e-14);
  EXPECT_LT((X_WP * p_PQ - X_WO.ToWorld(X_OP.ToWorld(p_PQ))).norm(), 1e-14);
  // Inverse: X_OW = X_WO^-1, X_WO * X_OW = I, and it matches Eigen's.
  const Pose X_OW = X_WO.inverse();
  EXPECT_LT((X_OW.translation() - T_WO.inverse().translation()).norm(), 1e-14);
  EXPECT_LT((X_OW.rotation() - T_WO.inverse().linear()).norm(), 1e-14);
  const Pose I = X_WO * X_OW;
  EXPECT_LT(I.translation().norm(), 1e-14);
  EXPECT_LT((I.rotation() - Eigen::Matrix3d::Identity()).norm(), 1e-14);
  // The relative pose of P in O recovered from the two world poses.
  const Pose X_OP2 = X_WO.inverse() * X_WP;
  EXPECT_LT((X_OP2.translation() - X_OP.translation()).norm(), 1e-13);
  EXPECT_LT((X_OP2.rotation() - X_OP.rotation()).norm(), 1e-14);
  // The accessors are writable.
  Pose X;
  X.translation() = Eigen::Vector3d(1, 2, 3);
  X.rotation() = R_WO;
  EXPECT_EQ(X.translation(), Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(X.rotation(), R_WO);
}

}  // namespace
}  // namespace tvcbf
