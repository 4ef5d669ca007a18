#include "tvcbf/geometry/shape.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>
#include <numbers>

#include <gtest/gtest.h>

#include "test_shapes.h"

namespace tvcbf {
namespace {

using testing::AllTestShapes;
using testing::PoseSampler;

// Runs f, expects std::invalid_argument whose message contains every needle.
template <class F>
void ExpectError(F f, std::initializer_list<std::string> needles) {
  try {
    f();
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    for (const auto& n : needles) EXPECT_NE(msg.find(n), std::string::npos) << "'" << n << "' not in: " << msg;
  }
}

TEST(Shape, ValidationNamesFieldAndValue) {
  ExpectError([] { Shape::Sphere(-1); }, {"sphere.radius", "-1"});
  ExpectError([] { Shape::Sphere(std::nan("")); }, {"sphere.radius", "nan"});
  ExpectError([] { Shape::Capsule(0.1, 0); }, {"capsule.length", "got 0"});
  ExpectError([] { Shape::Capsule(INFINITY, 1); }, {"capsule.radius", "inf"});
  ExpectError([] { Shape::Cylinder(0, 1); }, {"cylinder.radius", "got 0"});
  ExpectError([] { Shape::Cone(1, 1.6); }, {"cone.half_angle", "1.6"});
  ExpectError([] { Shape::Cone(1, 0); }, {"cone.half_angle", "got 0"});
  ExpectError([] { Shape::Cone(-2, 0.3); }, {"cone.height", "-2"});
  ExpectError([] { Shape::Ellipsoid({1, -0.5, 1}); }, {"ellipsoid.semi_axes[1]", "-0.5"});
  ExpectError([] { Shape::EllipsoidFromMatrix(Eigen::Vector3d(1, -1, 1).asDiagonal()); },
              {"ellipsoid.P", "positive definite", "-1"});
  Eigen::Matrix3d asym = Eigen::Matrix3d::Identity();
  asym(0, 1) = 0.5;
  ExpectError([&] { Shape::EllipsoidFromMatrix(asym); }, {"ellipsoid.P", "symmetric"});
  ExpectError([] { Shape::Box({1, 2, 0}); }, {"box.size[2]", "got 0"});

  Eigen::MatrixXd A(6, 3);
  A << 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1;
  Eigen::VectorXd b = Eigen::VectorXd::Ones(6);
  EXPECT_NO_THROW(Shape::Polytope(A, b));
  Eigen::VectorXd b_bad = b;
  b_bad[3] = -0.2;
  ExpectError([&] { Shape::Polytope(A, b_bad); }, {"polytope.b[3]", "-0.2", "origin"});
  ExpectError([&] { Shape::Polytope(A, Eigen::VectorXd::Ones(5)); }, {"polytope.b", "6", "5"});
  ExpectError([&] { Shape::Polytope(A.leftCols(2), b); }, {"polytope.A", "3 entries", "2"});
  // Drop the -z face: unbounded along -z.
  ExpectError([&] { Shape::Polytope(A.topRows(5), b.head(5)); }, {"polytope.A", "bounded"});
  // Slab in z only: rows span one dimension.
  Eigen::MatrixXd slab(4, 3);
  slab << 0, 0, 1, 0, 0, -1, 0, 0, 2, 0, 0, -2;
  ExpectError([&] { Shape::Polytope(slab, Eigen::VectorXd::Ones(4)); }, {"polytope.A", "bounded"});
  Eigen::MatrixXd Anan = A;
  Anan(2, 1) = std::nan("");
  ExpectError([&] { Shape::Polytope(Anan, b); }, {"polytope.A[2]", "finite"});
  ExpectError([&] { Shape::Polytope(Eigen::MatrixXd::Zero(40, 3), Eigen::VectorXd::Ones(40)); },
              {"polytope.A", "40"});

  Eigen::MatrixXd C(4, 2);
  C << 1, 0, -1, 0, 0, 1, 0, -1;
  Eigen::VectorXd d = Eigen::VectorXd::Ones(4);
  EXPECT_NO_THROW(Shape::PaddedPolygon(C, d, 0.1));
  ExpectError([&] { Shape::PaddedPolygon(C, d, -0.1); }, {"padded_polygon.radius", "-0.1"});
  ExpectError([&] { Shape::PaddedPolygon(C.topRows(3), d.head(3), 0.1); }, {"padded_polygon.C", "bounded"});
  Eigen::VectorXd d0 = d;
  d0[0] = 0;
  ExpectError([&] { Shape::PaddedPolygon(C, d0, 0.1); }, {"padded_polygon.d[0]", "got 0"});
}

TEST(Shape, BodyFrameConventions) {
  // Capsule and cylinder along body x, cone apex at -3h/4 and base at +h/4.
  const Shape cap = Shape::Capsule(0.1, 1.0);
  EXPECT_NEAR(cap.Support(Eigen::Vector3d::UnitX()).x(), 0.6, 1e-15);
  EXPECT_NEAR(cap.Support(Eigen::Vector3d::UnitY()).y(), 0.1, 1e-15);
  const Shape cyl = Shape::Cylinder(0.2, 0.8);
  EXPECT_NEAR(cyl.Support(Eigen::Vector3d(1, 0, 0)).x(), 0.4, 1e-15);
  EXPECT_NEAR(cyl.Support(Eigen::Vector3d(0, 0, 1)).z(), 0.2, 1e-15);
  const Shape cone = Shape::Cone(0.8, 0.5);
  EXPECT_TRUE(cone.Support(-Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d(-0.6, 0, 0)));
  EXPECT_NEAR(cone.Support(Eigen::Vector3d::UnitX()).x(), 0.2, 1e-15);
  EXPECT_NEAR(cone.Support(Eigen::Vector3d::UnitY()).y(), 0.8 * std::tan(0.5), 1e-15);
  const Shape box = Shape::Box({0.9, 0.6, 0.02});
  EXPECT_TRUE(box.Support(Eigen::Vector3d(1, -1, 1)).isApprox(Eigen::Vector3d(0.45, -0.3, 0.01)));
  EXPECT_EQ(box.vertices().size(), 8u);
  Eigen::MatrixXd C(4, 2);
  C << 1, 0, -1, 0, 0, 1, 0, -1;
  const Shape poly = Shape::PaddedPolygon(C, Eigen::Vector4d(0.3, 0.2, 0.1, 0.4), 0.05);
  EXPECT_EQ(poly.vertices().size(), 4u);
  EXPECT_TRUE(poly.Support(Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d(poly.Support(Eigen::Vector3d::UnitZ()).x(),
                                                                              poly.Support(Eigen::Vector3d::UnitZ()).y(), 0.05)));
  EXPECT_NEAR(poly.Support(Eigen::Vector3d::UnitX()).x(), 0.35, 1e-15);
  EXPECT_NEAR(poly.Support(-Eigen::Vector3d::UnitY()).y(), -0.45, 1e-15);
}

// For every shape: the support point lies on the boundary (gauge 1), beats
// random points of the shape in its direction, and stays within the bounding
// radius; the gauge is positively homogeneous.
TEST(Shape, SupportAndGaugeAreConsistent) {
  PoseSampler rng(4);
  for (const auto& s : AllTestShapes()) {
    SCOPED_TRACE(s.name);
    for (int t = 0; t < 300; ++t) {
      const Eigen::Vector3d n = rng.Gaussian3(1);
      const Eigen::Vector3d x = s.shape.Support(n);
      EXPECT_NEAR(s.shape.Gauge(x), 1.0, 1e-9);
      EXPECT_LE(x.norm(), s.shape.bounding_radius() * (1 + 1e-12));
      // A random point of the shape: scale a random direction to the boundary.
      const Eigen::Vector3d y = rng.Gaussian3(1);
      const Eigen::Vector3d yb = y / s.shape.Gauge(y) * rng.Uniform(0, 1);
      EXPECT_LE(n.dot(yb), n.dot(x) + 1e-12);
      const double k = rng.Uniform(0.01, 100);
      EXPECT_NEAR(s.shape.Gauge(k * y), k * s.shape.Gauge(y), 1e-9 * k * s.shape.Gauge(y));
    }
  }
}

TEST(Shape, PolytopeVerticesOfABoxAndNormalisation) {
  Eigen::MatrixXd A(6, 3);
  A << 2, 0, 0, -1, 0, 0, 0, 3, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1;
  Eigen::VectorXd b(6);
  b << 1, 0.5, 0.6, 0.2, 0.4, 0.3;  // x in [-0.5, 0.5], y in [-0.2, 0.2], z in [-0.3, 0.4]
  const Shape p = Shape::Polytope(A, b);
  EXPECT_EQ(p.vertices().size(), 8u);
  EXPECT_TRUE(p.Support(Eigen::Vector3d(1, 1, 1)).isApprox(Eigen::Vector3d(0.5, 0.2, 0.4)));
  EXPECT_NEAR(p.Gauge(Eigen::Vector3d(0.25, 0, 0)), 0.5, 1e-15);
  EXPECT_NEAR(p.bounding_radius(), Eigen::Vector3d(0.5, 0.2, 0.4).norm(), 1e-15);
}

TEST(Shape, GeneralEllipsoidMatchesSemiAxes) {
  const Shape a = Shape::Ellipsoid({0.3, 0.5, 0.7});
  const Shape b = Shape::EllipsoidFromMatrix(Eigen::Vector3d(1 / 0.09, 1 / 0.25, 1 / 0.49).asDiagonal());
  for (const Eigen::Vector3d& n : {Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(-1, 0.1, 0)}) {
    EXPECT_TRUE(a.Support(n).isApprox(b.Support(n), 1e-14));
  }
  EXPECT_NEAR(a.bounding_radius(), 0.7, 1e-14);
  EXPECT_NEAR(a.Gauge(Eigen::Vector3d(0, 0, 0.35)), 0.5, 1e-14);
}

// inscribed_radius(): the largest origin-centred ball inside the shape. Every
// point of that ball has gauge <= 1, and the support function's minimum over
// directions (sampled, plus the face normals and axes) comes down to it.
TEST(Shape, InscribedRadiusIsTheLargestContainedBall) {
  PoseSampler sampler(7);
  for (const auto& [name, s] : AllTestShapes()) {
    const double rho = s.inscribed_radius();
    ASSERT_GT(rho, 0) << name;
    ASSERT_LE(rho, s.bounding_radius()) << name;
    double min_support = std::numeric_limits<double>::infinity();
    std::vector<Eigen::Vector3d> dirs = {Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                         -Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitZ()};
    for (const auto& nrm : s.normals()) dirs.push_back(nrm.normalized());
    if (s.type() == ShapeType::kCone) dirs.emplace_back(-std::sin(s.half_angle()), std::cos(s.half_angle()), 0);
    for (int k = 0; k < 20000; ++k) dirs.push_back(sampler.Gaussian3(1.0).normalized());
    for (const auto& u : dirs) {
      EXPECT_LE(s.Gauge(rho * u), 1 + 1e-9) << name;
      min_support = std::min(min_support, u.dot(s.Support(u)));
    }
    EXPECT_GE(min_support, rho * (1 - 1e-9)) << name;
    EXPECT_LE(min_support, rho * (1 + 1e-3)) << name;
  }
  EXPECT_DOUBLE_EQ(Shape::Sphere(0.7).inscribed_radius(), 0.7);
  EXPECT_DOUBLE_EQ(Shape::Capsule(0.2, 1.0).inscribed_radius(), 0.2);
  EXPECT_DOUBLE_EQ(Shape::Cylinder(0.5, 0.4).inscribed_radius(), 0.2);
  EXPECT_DOUBLE_EQ(Shape::Box({0.4, 1.0, 2.0}).inscribed_radius(), 0.2);
  EXPECT_NEAR(Shape::Ellipsoid({0.3, 0.9, 0.5}).inscribed_radius(), 0.3, 1e-12);
  EXPECT_NEAR(Shape::Cone(1.0, 0.3).inscribed_radius(), 0.75 * std::sin(0.3), 1e-15);
  EXPECT_NEAR(Shape::Cone(1.0, 1.2).inscribed_radius(), 0.25, 1e-15);
}

}  // namespace
}  // namespace tvcbf
