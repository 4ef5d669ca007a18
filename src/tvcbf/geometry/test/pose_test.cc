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
  EXPECT_TRUE(X.R_WB.isApprox(Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix(), 1e-14));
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
  EXPECT_TRUE((Y.p_WB - Eigen::Vector3d(1.1, 0.2, 0.3)).norm() < 1e-15);
  // R <- exp([dtheta]x) R: a world-frame rotation.
  EXPECT_TRUE(Y.R_WB.isApprox(ExpSO3(Eigen::Vector3d(0, 0, 1e-3)) * X.R_WB, 1e-15));
}

}  // namespace
}  // namespace tvcbf
