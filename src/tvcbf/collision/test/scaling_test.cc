// Checks of ComputeScaling against closed forms, finite differences and
// invariances, for both solution methods.
#include "tvcbf/collision/scaling.h"

#include <cmath>
#include <limits>
#include <numbers>

#include <gtest/gtest.h>

#include "shape_pair_checks.h"
#include "test_shapes.h"

namespace tvcbf {
namespace {

using testing::AllTestShapes;
using testing::ForEachShapePair;
using testing::NamedShape;
using testing::PoseSampler;

// Default settings (the accuracy the checks below hold the library to), with
// the method chosen.
ScalingSettings Settings(ScalingMethod method, double tol = ScalingSettings{}.tolerance) {
  ScalingSettings s;
  s.method = method;
  s.tolerance = tol;
  s.fallback_to_interior_point = false;  // each method is checked on its own
  return s;
}

Pose At(double x, double y, double z) { return Pose(Eigen::Vector3d(x, y, z), Eigen::Matrix3d::Identity()); }
Pose At(const Eigen::Vector3d& p, const Eigen::Matrix3d& R = Eigen::Matrix3d::Identity()) { return Pose(p, R); }

double RelErr(double a, double b) { return std::abs(a - b) / std::max(std::abs(b), 1e-300); }

// Body-frame point of p in shape S at pose X, as a fraction of alpha (<= 1: inside alpha S).
double Inside(const Shape& S, const Pose& X, const Eigen::Vector3d& p, double alpha) {
  return S.Gauge(X.rotation().transpose() * (p - X.translation())) / alpha;
}

class ScalingMethodTest : public ::testing::TestWithParam<ScalingMethod> {};

INSTANTIATE_TEST_SUITE_P(Methods, ScalingMethodTest,
                         ::testing::Values(ScalingMethod::kInteriorPoint, ScalingMethod::kSupportRaycast),
                         [](const auto& info) { return std::string(ScalingMethodName(info.param)); });

TEST_P(ScalingMethodTest, SphereSphereClosedForm) {
  PoseSampler rng(1);
  for (int t = 0; t < 500; ++t) {
    const double ra = rng.Uniform(0.01, 2), rb = rng.Uniform(0.01, 2);
    const Pose XA = rng.Random(Eigen::Vector3d::Zero(), 3), XB = rng.Random(Eigen::Vector3d::Zero(), 3);
    const Eigen::Vector3d d = XB.translation() - XA.translation();
    const auto r = ComputeScaling(Shape::Sphere(ra), XA, Shape::Sphere(rb), XB, Settings(GetParam()));
    ASSERT_EQ(r.status, ScalingStatus::kSolved);
    EXPECT_LT(RelErr(r.alpha, d.norm() / (ra + rb)), 1e-8);
    const Eigen::Vector3d n = d.normalized() / (ra + rb);
    EXPECT_LT((r.grad_B.head<3>() - n).norm(), 1e-7 * n.norm());
    EXPECT_LT((r.grad_A.head<3>() + n).norm(), 1e-7 * n.norm());
    // Rotating a sphere about its centre changes nothing.
    EXPECT_LT(r.grad_A.tail<3>().norm(), 1e-7 * n.norm() * (ra + rb));
    EXPECT_LT(r.grad_B.tail<3>().norm(), 1e-7 * n.norm() * (ra + rb));
    // The witness point divides the centre line in the ratio of the radii.
    const Eigen::Vector3d p = XA.translation() + d * ra / (ra + rb);
    EXPECT_LT((r.p_W - p).norm(), 1e-7 * d.norm());
  }
}

// Minkowski sums with a closed-form support along the ray.
struct ClosedForm {
  std::string name;
  Shape a, b;
  Pose XA, XB;
  double alpha;
};

std::vector<ClosedForm> ClosedForms() {
  const double s3 = std::sqrt(3.0);
  Eigen::MatrixXd Oct(8, 3);
  for (int i = 0; i < 8; ++i) Oct.row(i) << (i & 1 ? 1 : -1), (i & 2 ? 1 : -1), (i & 4 ? 1 : -1);
  const Shape octahedron = Shape::Polytope(Oct, Eigen::VectorXd::Constant(8, 0.6));  // |x|+|y|+|z| <= 0.6
  Eigen::MatrixXd Sq(4, 2);
  Sq << 1, 0, -1, 0, 0, 1, 0, -1;
  const Shape square = Shape::PaddedPolygon(Sq, Eigen::VectorXd::Constant(4, 0.3), 0.05);
  const Shape ball = Shape::Sphere(0.2);
  const Eigen::Vector3d u = Eigen::Vector3d(1, 1, 1).normalized();
  const Eigen::Matrix3d Rz90 = Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  std::vector<ClosedForm> v;
  // Axis-aligned boxes: the Minkowski difference is a box of summed half sizes.
  v.push_back({"box_box_offset", Shape::Box({0.4, 0.6, 0.2}), Shape::Box({1.0, 0.2, 0.4}), At(0, 0, 0), At(1.3, -0.7, 0.2),
               std::max({1.3 / 0.7, 0.7 / 0.4, 0.2 / 0.3})});
  v.push_back({"sphere_box_face", ball, Shape::Box({0.6, 0.4, 0.8}), At(0, 0, 0), At(0, 0, 2.5), 2.5 / (0.2 + 0.4)});
  v.push_back({"box_sphere_deep", Shape::Box({0.6, 0.4, 0.8}), ball, At(0, 0, 0), At(0.005, 0, 0), 0.005 / (0.3 + 0.2)});
  v.push_back({"capsules_parallel", Shape::Capsule(0.1, 1.0), Shape::Capsule(0.15, 0.5), At(0, 0, 0), At(0.1, 0.9, 0),
               0.9 / 0.25});
  v.push_back({"capsules_end_to_end", Shape::Capsule(0.1, 1.0), Shape::Capsule(0.15, 0.5), At(0, 0, 0), At(3, 0, 0),
               3 / (0.5 + 0.1 + 0.25 + 0.15)});
  v.push_back({"capsules_crossed", Shape::Capsule(0.1, 1.0), Shape::Capsule(0.15, 0.5), At(0, 0, 0),
               At(Eigen::Vector3d(0, 0, 0.8), Rz90), 0.8 / 0.25});
  v.push_back({"cylinder_axis", Shape::Cylinder(0.3, 0.8), ball, At(0, 0, 0), At(-1.5, 0, 0), 1.5 / (0.4 + 0.2)});
  v.push_back({"cylinder_radial", Shape::Cylinder(0.3, 0.8), ball, At(0, 0, 0), At(0, 0.6, -0.8), 1.0 / (0.3 + 0.2)});
  v.push_back({"cone_base_side", Shape::Cone(0.8, 0.5), ball, At(0, 0, 0), At(2, 0, 0), 2 / (0.2 + 0.2)});
  v.push_back({"cone_apex_side", Shape::Cone(0.8, 0.5), ball, At(0, 0, 0), At(-2, 0, 0), 2 / (0.6 + 0.2)});
  v.push_back({"octahedron_face", octahedron, ball, At(0, 0, 0), At(1.7 * u), 1.7 / (0.6 / s3 + 0.2)});
  v.push_back({"polygon_normal", square, ball, At(0, 0, 0), At(0, 0, 1.25), 1.25 / (0.05 + 0.2)});
  v.push_back({"polygon_edge", square, ball, At(0, 0, 0), At(-2.2, 0, 0), 2.2 / (0.3 + 0.05 + 0.2)});
  v.push_back({"ellipsoid_axis", Shape::Ellipsoid({0.3, 0.5, 0.7}), ball, At(0, 0, 0), At(0, -3, 0), 3 / (0.5 + 0.2)});
  // The thin board (0.9 x 0.6 x 0.02) against a ball above its face.
  v.push_back({"board_face", Shape::Box({0.9, 0.6, 0.02}), ball, At(0, 0, 0), At(0.1, -0.1, 0.5), 0.5 / (0.01 + 0.2)});
  // Far apart and far from the origin.
  v.push_back({"far_apart", ball, Shape::Box({0.4, 0.4, 0.4}), At(0, 0, 0), At(100, 0, 0), 100 / (0.2 + 0.2)});
  v.push_back({"far_from_origin", Shape::Box({0.4, 0.6, 0.2}), Shape::Box({1.0, 0.2, 0.4}), At(1000, -1000, 1000),
               At(1001.3, -1000.7, 1000.2), std::max({1.3 / 0.7, 0.7 / 0.4, 0.2 / 0.3})});
  return v;
}

TEST_P(ScalingMethodTest, ClosedForms) {
  for (const auto& c : ClosedForms()) {
    SCOPED_TRACE(c.name);
    for (bool swap : {false, true}) {
      const auto r = swap ? ComputeScaling(c.b, c.XB, c.a, c.XA, Settings(GetParam()))
                          : ComputeScaling(c.a, c.XA, c.b, c.XB, Settings(GetParam()));
      ASSERT_EQ(r.status, ScalingStatus::kSolved) << "swap " << swap;
      EXPECT_LT(RelErr(r.alpha, c.alpha), 1e-8) << "swap " << swap << " alpha " << r.alpha << " expected " << c.alpha;
    }
  }
}

TEST_P(ScalingMethodTest, CoincidentOrigins) {
  const auto r = ComputeScaling(Shape::Box({1, 2, 3}), At(1, 2, 3), Shape::Sphere(1), At(1, 2, 3), Settings(GetParam()));
  EXPECT_EQ(r.status, ScalingStatus::kSolved);
  EXPECT_EQ(r.alpha, 0.0);
  EXPECT_TRUE(r.grad_A.allFinite() && r.grad_B.allFinite());
}

TEST_P(ScalingMethodTest, NonFinitePoseIsReported) {
  Pose bad = At(0, 0, 0);
  bad.translation().x() = std::nan("");
  const auto r = ComputeScaling(Shape::Sphere(1), bad, Shape::Sphere(1), At(3, 0, 0), Settings(GetParam()));
  EXPECT_EQ(r.status, ScalingStatus::kInvalidInput);
  EXPECT_EQ(r.alpha, 0.0);
  EXPECT_TRUE(r.grad_A.allFinite());
}

// alpha* is positively homogeneous in r_B - r_A: moving B along the ray from
// A's origin scales alpha* by the same factor. This gives touching (alpha = 1)
// and deep-overlap configurations with known answers for every pair.
TEST_P(ScalingMethodTest, HomogeneityTouchingAndDeepOverlap) {
  PoseSampler rng(7);
  ForEachShapePair(20, [&](const NamedShape& A, const NamedShape& B, int) {
    const Pose XA = rng.Random(Eigen::Vector3d::Zero(), 1);
    Pose XB = rng.Random(Eigen::Vector3d::Zero(), 1);
    const auto r0 = ComputeScaling(A.shape, XA, B.shape, XB, Settings(GetParam()));
    ASSERT_EQ(r0.status, ScalingStatus::kSolved);
    for (double target : {1.0, 0.01, 100.0}) {
      Pose XB2 = XB;
      XB2.translation() = XA.translation() + (XB.translation() - XA.translation()) * (target / r0.alpha);
      const auto r = ComputeScaling(A.shape, XA, B.shape, XB2, Settings(GetParam()));
      ASSERT_EQ(r.status, ScalingStatus::kSolved) << "target " << target;
      EXPECT_LT(RelErr(r.alpha, target), 1e-8) << "target " << target;
    }
  });
}

TEST_P(ScalingMethodTest, WitnessInsideBothAndInvariances) {
  PoseSampler rng(11);
  const ScalingSettings st = Settings(GetParam());
  int samples = 0, mismatches = 0;
  ForEachShapePair(25, [&](const NamedShape& A, const NamedShape& B, int) {
    const Pose XA = rng.Random(Eigen::Vector3d::Zero(), 1.2), XB = rng.Random(Eigen::Vector3d::Zero(), 1.2);
    const auto r = ComputeScaling(A.shape, XA, B.shape, XB, st);
    ASSERT_EQ(r.status, ScalingStatus::kSolved);
    EXPECT_LE(Inside(A.shape, XA, r.p_W, r.alpha), 1 + 1e-8);
    EXPECT_LE(Inside(B.shape, XB, r.p_W, r.alpha), 1 + 1e-8);
    // Euler's identity for the homogeneous gauge: n . (r_B - r_A) = alpha.
    EXPECT_LT(std::abs(r.n_W.dot(XB.translation() - XA.translation()) - r.alpha), 1e-5 * r.alpha);

    // Swapping A and B.
    const auto rs = ComputeScaling(B.shape, XB, A.shape, XA, st);
    ASSERT_EQ(rs.status, ScalingStatus::kSolved);
    EXPECT_LT(RelErr(rs.alpha, r.alpha), 1e-8);

    // A common rigid motion, far from the origin.
    const Pose T = rng.Random(Eigen::Vector3d(1e3, -1e3, 5e2), 1);
    const Pose XA2 = T * XA, XB2 = T * XB;
    const auto rt = ComputeScaling(A.shape, XA2, B.shape, XB2, st);
    ASSERT_EQ(rt.status, ScalingStatus::kSolved);
    EXPECT_LT(RelErr(rt.alpha, r.alpha), 1e-8);
    // Gradients rotate with the frame where alpha* is smooth (n unique);
    // a mismatch is only allowed at a kink (non-unique normal), which
    // random poses hit rarely.
    const double scale = r.grad_B.head<3>().norm();
    const Eigen::Vector3d gB = T.rotation() * r.grad_B.head<3>();
    ++samples;
    if ((rt.grad_B.head<3>() - gB).norm() > 1e-5 * scale) {
      ++mismatches;
      EXPECT_LT(std::abs(rt.n_W.dot(XB2.translation() - XA2.translation()) - rt.alpha), 1e-5 * rt.alpha);
    }
  });
  EXPECT_LE(mismatches, samples / 50) << mismatches << " of " << samples << " gradients did not rotate with the frame";
}

// Scales every size of a shape by s.
Shape Scaled(const Shape& S, double s) {
  switch (S.type()) {
    case ShapeType::kSphere: return Shape::Sphere(s * S.radius());
    case ShapeType::kCapsule: return Shape::Capsule(s * S.radius(), s * S.length());
    case ShapeType::kCylinder: return Shape::Cylinder(s * S.radius(), s * S.length());
    case ShapeType::kCone: return Shape::Cone(s * S.height(), S.half_angle());
    case ShapeType::kEllipsoid: return Shape::EllipsoidFromMatrix(S.P() / (s * s));
    case ShapeType::kBox: return Shape::Box(2 * s * S.half_size());
    case ShapeType::kPolytope:
    case ShapeType::kPaddedPolygon: {
      const int m = S.num_halfspaces();
      const bool poly = S.type() == ShapeType::kPolytope;
      Eigen::MatrixXd A(m, poly ? 3 : 2);
      Eigen::VectorXd b(m);
      for (int i = 0; i < m; ++i) {
        A.row(i) = S.normals()[i].head(poly ? 3 : 2).transpose();
        b[i] = s * S.offsets()[i];
      }
      return poly ? Shape::Polytope(A, b) : Shape::PaddedPolygon(A, b, s * S.radius());
    }
  }
  return S;
}

TEST_P(ScalingMethodTest, ScalingSizesAndDistanceTogether) {
  PoseSampler rng(5);
  ForEachShapePair([&](const NamedShape& A, const NamedShape& B) {
    for (double s : {1e-3, 0.1, 37.0}) {
      const Pose XA = rng.Random(Eigen::Vector3d::Zero(), 1), XB = rng.Random(Eigen::Vector3d::Zero(), 1);
      const auto r = ComputeScaling(A.shape, XA, B.shape, XB, Settings(GetParam()));
      const Pose XAs(s * XA.translation(), XA.rotation()), XBs(s * XB.translation(), XB.rotation());
      const auto rs = ComputeScaling(Scaled(A.shape, s), XAs, Scaled(B.shape, s), XBs, Settings(GetParam()));
      ASSERT_EQ(r.status, ScalingStatus::kSolved);
      ASSERT_EQ(rs.status, ScalingStatus::kSolved);
      EXPECT_LT(RelErr(rs.alpha, r.alpha), 1e-8) << "s = " << s;
    }
  });
}

// Scaling a shape through the scale arguments equals building the scaled shape.
TEST_P(ScalingMethodTest, ScaleArgumentsMatchScaledShapes) {
  PoseSampler rng(17);
  ForEachShapePair([&](const NamedShape& A, const NamedShape& B) {
    for (const auto& [sa, sb] : {std::pair{1.0, 2.5}, std::pair{0.4, 1.0}, std::pair{3.0, 0.7}}) {
      const Pose XA = rng.Random(Eigen::Vector3d::Zero(), 1), XB = rng.Random(Eigen::Vector3d::Zero(), 1);
      const auto r = ComputeScaling(A.shape, XA, sa, B.shape, XB, sb, Settings(GetParam()));
      const auto e = ComputeScaling(Scaled(A.shape, sa), XA, Scaled(B.shape, sb), XB, Settings(GetParam()));
      ASSERT_EQ(r.status, ScalingStatus::kSolved);
      ASSERT_EQ(e.status, ScalingStatus::kSolved);
      EXPECT_LT(RelErr(r.alpha, e.alpha), 1e-8) << sa << " " << sb;
      EXPECT_LT((r.grad_B - e.grad_B).norm(), 1e-5 * e.grad_B.norm()) << sa << " " << sb;
    }
  });
  if (HasFatalFailure()) return;
  const auto shapes = AllTestShapes();
  for (double bad : {0.0, -1.0, std::nan(""), std::numeric_limits<double>::infinity()}) {
    const auto r = ComputeScaling(shapes[0].shape, At(0, 0, 0), 1.0, shapes[1].shape, At(2, 0, 0), bad);
    EXPECT_EQ(r.status, ScalingStatus::kInvalidInput) << bad;
    EXPECT_EQ(r.alpha, 0.0);
  }
}

// Central finite differences of alpha* over the 12 pose coordinates.
TEST_P(ScalingMethodTest, GradientsMatchFiniteDifferences) {
  PoseSampler rng(3);
  const ScalingSettings tight = Settings(GetParam(), 1e-14);
  int checked = 0, kinks = 0;
  ForEachShapePair(8, [&](const NamedShape& A, const NamedShape& B, int) {
    const Pose XA = rng.Random(Eigen::Vector3d::Zero(), 1), XB = rng.Random(Eigen::Vector3d::Zero(), 1);
    const auto r = ComputeScaling(A.shape, XA, B.shape, XB, Settings(GetParam()));
    ASSERT_EQ(r.status, ScalingStatus::kSolved);
    const Eigen::Matrix<double, 12, 1> g = testing::StackedGradient(r);
    const auto f = [&](int k, double s) {
      const auto [pa, pb] = testing::PerturbedPair(XA, XB, k, s);
      return ComputeScaling(A.shape, pa, B.shape, pb, tight).alpha;
    };
    const auto d = testing::CentralDifferencesTwoSteps<12>(f, 1e-5 * std::max(1.0, r.alpha));
    const double scale = g.norm();
    // A kink (non-unique contact normal) shows as FD inconsistent between
    // step sizes; such samples are counted, not checked.
    if ((d.fd - d.fd2).norm() > 1e-6 * scale) {
      ++kinks;
      return;
    }
    ++checked;
    EXPECT_LT((g - d.fd).norm(), 1e-5 * scale) << "analytic " << g.transpose() << "\nfd " << d.fd.transpose();
  });
  EXPECT_GT(checked, 0);
  EXPECT_LT(kinks, checked / 20 + 1) << "too many non-smooth samples: " << kinks << " of " << kinks + checked;
}

TEST_P(ScalingMethodTest, IterationLimitIsReportedWithoutNaN) {
  ScalingSettings s = Settings(GetParam());
  s.max_iterations = 1;
  const auto r = ComputeScaling(Shape::Ellipsoid({0.3, 0.5, 0.7}), At(0, 0, 0), Shape::Cone(0.5, 0.3),
                                At(Eigen::Vector3d(1.1, 0.4, -0.3), ExpSO3(Eigen::Vector3d(0.3, 0.2, 0.1))), s);
  EXPECT_EQ(r.status, ScalingStatus::kMaxIterations);
  EXPECT_TRUE(std::isfinite(r.alpha));
  EXPECT_TRUE(r.p_W.allFinite() && r.grad_A.allFinite() && r.grad_B.allFinite());
}

TEST(ScalingFallback, RaycastFailureFallsBackToInteriorPoint) {
  ScalingSettings s;
  s.max_iterations = 1;
  s.fallback_to_interior_point = true;
  const Shape A = Shape::Cylinder(0.3, 0.8), B = Shape::Cone(0.5, 0.3);
  const Pose XA = At(0, 0, 0), XB = At(Eigen::Vector3d(1.1, 0.4, -0.3), ExpSO3(Eigen::Vector3d(0.3, 0.2, 0.1)));
  s.fallback_to_interior_point = false;
  const auto alone = ComputeScaling(A, XA, B, XB, s);
  ASSERT_NE(alone.status, ScalingStatus::kSolved);
  s.fallback_to_interior_point = true;
  const auto both = ComputeScaling(A, XA, B, XB, s);
  // Both ran: the IPM's iteration(s) add to the ray cast's.
  EXPECT_GT(both.iterations, alone.iterations);
  // And with room to converge the default settings solve it.
  const auto def = ComputeScaling(A, XA, B, XB);
  EXPECT_EQ(def.status, ScalingStatus::kSolved);
}

// The two methods agree on random poses of every ordered pair.
TEST(ScalingMethods, InteriorPointAndRaycastAgree) {
  PoseSampler rng(13);
  ForEachShapePair(40, [&](const NamedShape& A, const NamedShape& B, int) {
    const Pose XA = rng.Random(Eigen::Vector3d::Zero(), 1.5), XB = rng.Random(Eigen::Vector3d::Zero(), 1.5);
    const auto ri = ComputeScaling(A.shape, XA, B.shape, XB, Settings(ScalingMethod::kInteriorPoint));
    const auto rr = ComputeScaling(A.shape, XA, B.shape, XB, Settings(ScalingMethod::kSupportRaycast));
    ASSERT_EQ(ri.status, ScalingStatus::kSolved);
    ASSERT_EQ(rr.status, ScalingStatus::kSolved);
    EXPECT_LT(RelErr(rr.alpha, ri.alpha), 1e-8);
  });
}

}  // namespace
}  // namespace tvcbf
