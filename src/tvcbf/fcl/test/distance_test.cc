// SignedDistance (FCL) against closed forms: two spheres apart and
// overlapping, a box and a sphere beside a face and a corner, two parallel
// capsules; witness points on the surfaces; the errors.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "tvcbf/common/check.h"
#include "tvcbf/fcl/distance.h"

namespace tvcbf {
namespace {

Pose At(double x, double y, double z) { return Pose(Eigen::Vector3d(x, y, z), Eigen::Matrix3d::Identity()); }

TEST(SignedDistance, SpheresApartAndOverlapping) {
  const Shape a = Shape::Sphere(1.0), b = Shape::Sphere(0.5);
  SignedDistanceResult r = SignedDistance(a, At(0, 0, 0), b, At(3, 0, 0));
  EXPECT_FALSE(r.contact);
  EXPECT_NEAR(r.distance, 1.5, 1e-6);
  EXPECT_TRUE(r.p_A.isApprox(Eigen::Vector3d(1, 0, 0), 1e-5)) << r.p_A.transpose();
  EXPECT_TRUE(r.p_B.isApprox(Eigen::Vector3d(2.5, 0, 0), 1e-5)) << r.p_B.transpose();
  r = SignedDistance(a, At(0, 0, 0), b, At(0, 1.2, 0));  // overlap of 0.3 along +y
  EXPECT_TRUE(r.contact);
  EXPECT_NEAR(r.distance, -0.3, 1e-4);
  EXPECT_NEAR(r.p_A.y(), 1.0, 1e-3) << r.p_A.transpose();  // A's deepest point into B
  EXPECT_NEAR(r.p_B.y(), 0.7, 1e-3) << r.p_B.transpose();
}

TEST(SignedDistance, BoxAndSphere) {
  const Shape box = Shape::Box({2.0, 1.0, 0.5}), s = Shape::Sphere(0.25);
  // Beside the +x face: 3 - 1 - 0.25.
  SignedDistanceResult r = SignedDistance(box, At(0, 0, 0), s, At(3, 0.2, 0.1));
  EXPECT_NEAR(r.distance, 1.75, 1e-6);
  EXPECT_NEAR(r.p_A.x(), 1.0, 1e-6);
  EXPECT_NEAR((r.p_B - r.p_A).norm(), r.distance, 1e-6);
  // Off the (1, 0.5, 0.25) corner along the diagonal direction, rotated box.
  const Pose X_box(Eigen::Vector3d(0.5, -0.2, 0.3), ExpSO3(Eigen::Vector3d(0.2, -0.4, 0.7)));
  const Eigen::Vector3d corner = X_box.ToWorld(Eigen::Vector3d(1, 0.5, 0.25));
  const Eigen::Vector3d out = X_box.rotation() * Eigen::Vector3d(1, 1, 1).normalized();
  r = SignedDistance(box, X_box, s, Pose(corner + 0.9 * out, Eigen::Matrix3d::Identity()));
  EXPECT_NEAR(r.distance, 0.65, 1e-6);
  EXPECT_TRUE(r.p_A.isApprox(corner, 1e-5)) << r.p_A.transpose();
}

TEST(SignedDistance, ParallelCapsules) {
  const Shape c = Shape::Capsule(0.1, 1.0);  // along body x
  const SignedDistanceResult r = SignedDistance(c, At(0, 0, 0), c, At(0.2, 0.5, 0));
  EXPECT_NEAR(r.distance, 0.3, 1e-6);
  EXPECT_NEAR(r.p_A.y(), 0.1, 1e-6);
  EXPECT_NEAR(r.p_B.y(), 0.4, 1e-6);
}

TEST(SignedDistance, ErrorsNameTheArgument) {
  const Shape s = Shape::Sphere(1);
  const Pose bad(Eigen::Vector3d::Zero(), 2 * Eigen::Matrix3d::Identity());
  try {
    SignedDistance(s, bad, s, At(3, 0, 0));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("X_WA", 0), 0u) << e.what();
  }
  Eigen::MatrixXd C(3, 2);
  C << 1, 0, -1, 1, -1, -1;
  const Shape pp = Shape::PaddedPolygon(C, Eigen::Vector3d(1, 1, 1), 0.1);
  try {
    SignedDistance(s, At(0, 0, 0), pp, At(3, 0, 0));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("B", 0), 0u) << e.what();
  }
}

}  // namespace
}  // namespace tvcbf
