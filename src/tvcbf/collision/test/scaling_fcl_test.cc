// ComputeScaling against an FCL-based oracle (tests/fcl_oracle.h).
//
// Part 1 verifies the oracle itself: closed forms (sphere-sphere, aligned
// boxes, cones / capsules / cylinders / ellipsoids / polytopes along their
// axes or face normals), solver-independent certificates (support-function
// lower bound and gauge upper bound) on random poses of all 49 pairs, and
// consistency with fcl::collide.
//
// Part 2 compares ComputeScaling (both methods) with the oracle on 1000
// seeded random configurations per ordered pair of the 7 FCL-representable
// primitives: alpha to 1e-6 relative and the witness inside both scaled shapes.
//
// The configurations are built so that alpha* is known up to the oracle's
// accuracy: alpha* is positively homogeneous in r_B - r_A, so for a random
// direction u the oracle is run once at r_B - r_A = u and the pose is then
// moved to r_B - r_A = (tau / alpha*_u) u, which has alpha* = tau for a chosen
// target tau (40% separated in [1.02, 3], 40% overlapping in [0.15, 0.98],
// 20% near contact in [0.999, 1.001]).

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "fcl_oracle.h"
#include "tvcbf/collision/scaling.h"

namespace tvcbf {
namespace {

using fcl_oracle::CertifyScaling;
using fcl_oracle::FclOracleScaling;
using fcl_oracle::OracleResult;
using fcl_oracle::PoseToCpp;
using fcl_oracle::ShapeToCpp;

constexpr std::array<ShapeType, 7> kFclTypes = {ShapeType::kSphere, ShapeType::kCapsule, ShapeType::kCylinder,
                                                ShapeType::kCone,   ShapeType::kEllipsoid, ShapeType::kBox,
                                                ShapeType::kPolytope};

// ------------------------------------------------------------ random inputs

using Rng = std::mt19937_64;

double Uniform(Rng& rng, double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }

Eigen::Vector3d RandomUnit(Rng& rng) {
  std::normal_distribution<double> g;
  for (;;) {
    const Eigen::Vector3d v(g(rng), g(rng), g(rng));
    if (v.norm() > 1e-6) return v.normalized();
  }
}

// A signed permutation matrix with det +1 (axis-aligned orientation).
Eigen::Matrix3d RandomAxisAligned(Rng& rng) {
  std::array<int, 3> perm = {0, 1, 2};
  std::shuffle(perm.begin(), perm.end(), rng);
  Eigen::Matrix3d R = Eigen::Matrix3d::Zero();
  for (int i = 0; i < 3; ++i) R(perm[i], i) = (rng() & 1) ? 1.0 : -1.0;
  if (R.determinant() < 0) R.col(0) = -R.col(0);
  return R;
}

Eigen::Matrix3d RandomRotation(Rng& rng) {
  std::normal_distribution<double> g;
  Eigen::Quaterniond quat(g(rng), g(rng), g(rng), g(rng));
  quat.normalize();
  return quat.toRotationMatrix();
}

Shape RandomPolytope(Rng& rng) {
  for (;;) {
    const int kind = static_cast<int>(rng() % 4);
    std::vector<Eigen::Vector3d> normals;
    if (kind == 0) {
      // Octahedron-like: 4 planes meet at each vertex (degenerate vertices).
      for (int k = 0; k < 8; ++k) normals.emplace_back(k & 1 ? 1 : -1, k & 2 ? 1 : -1, k & 4 ? 1 : -1);
    } else if (kind == 1) {
      // Box with a few random cuts.
      for (int i = 0; i < 3; ++i) {
        normals.push_back(Eigen::Vector3d::Unit(i));
        normals.push_back(-Eigen::Vector3d::Unit(i));
      }
      const int cuts = static_cast<int>(rng() % 5);
      for (int k = 0; k < cuts; ++k) normals.push_back(RandomUnit(rng));
    } else {
      const int m = 4 + static_cast<int>(rng() % 17);  // 4..20 random planes
      for (int k = 0; k < m; ++k) normals.push_back(RandomUnit(rng));
    }
    const int m = static_cast<int>(normals.size());
    Eigen::MatrixXd A(m, 3);
    Eigen::VectorXd b(m);
    for (int i = 0; i < m; ++i) {
      A.row(i) = normals[i].transpose();
      b[i] = Uniform(rng, 0.15, 0.6) * A.row(i).norm();
    }
    try {
      Shape s = Shape::Polytope(A, b);
      if (s.bounding_radius() > 2.5) continue;  // keep sizes comparable to the other primitives
      (void)fcl_oracle::MakeFclShape(s);        // face list must be valid
      return s;
    } catch (const std::exception&) {
      continue;  // unbounded (or degenerate) sample: draw again
    }
  }
}

Shape RandomShape(ShapeType type, Rng& rng) {
  switch (type) {
    case ShapeType::kSphere: return Shape::Sphere(Uniform(rng, 0.1, 1.0));
    case ShapeType::kCapsule: return Shape::Capsule(Uniform(rng, 0.05, 0.5), Uniform(rng, 0.1, 1.5));
    case ShapeType::kCylinder: return Shape::Cylinder(Uniform(rng, 0.05, 0.6), Uniform(rng, 0.05, 1.5));
    case ShapeType::kCone: return Shape::Cone(Uniform(rng, 0.2, 1.5), Uniform(rng, 0.15, 1.2));
    case ShapeType::kEllipsoid: {
      const Eigen::Vector3d axes(Uniform(rng, 0.1, 1.0), Uniform(rng, 0.1, 1.0), Uniform(rng, 0.1, 1.0));
      if (rng() % 4 == 0) return Shape::Ellipsoid(axes);
      const Eigen::Matrix3d R = RandomRotation(rng);
      const Eigen::Matrix3d P = R * axes.cwiseInverse().cwiseAbs2().asDiagonal() * R.transpose();
      return Shape::EllipsoidFromMatrix(0.5 * (P + P.transpose()));
    }
    case ShapeType::kBox: {
      Eigen::Vector3d size(Uniform(rng, 0.1, 1.5), Uniform(rng, 0.1, 1.5), Uniform(rng, 0.1, 1.5));
      if (rng() % 8 == 0) size[rng() % 3] = 0.02;  // thin plate (like the FR3 board)
      return Shape::Box(size);
    }
    case ShapeType::kPolytope: return RandomPolytope(rng);
    case ShapeType::kPaddedPolygon: break;
  }
  throw std::logic_error("RandomShape: unsupported type");
}

struct Case {
  Shape A, B;
  Pose X_WA, X_WB;
  double alpha_ref = 0;  // oracle alpha*
};

std::string Describe(const Case& c) {
  std::ostringstream os;
  os << "  Shape A = " << ShapeToCpp(c.A) << ";\n  Pose X_WA = " << PoseToCpp(c.X_WA) << ";\n  Shape B = "
     << ShapeToCpp(c.B) << ";\n  Pose X_WB = " << PoseToCpp(c.X_WB) << ";\n  oracle alpha* = "
     << fcl_oracle::Num(c.alpha_ref) << "\n";
  return os.str();
}

// Random orientations (15% axis-aligned, giving parallel faces / edges) and a
// random direction of r_B - r_A (10% along a body axis of A).
void RandomPosesUnit(Rng& rng, Pose* X_WA, Pose* X_WB) {
  X_WA->p_WB = Eigen::Vector3d(Uniform(rng, -2, 2), Uniform(rng, -2, 2), Uniform(rng, -2, 2));
  const bool aligned = rng() % 100 < 15;
  X_WA->R_WB = aligned ? RandomAxisAligned(rng) : RandomRotation(rng);
  X_WB->R_WB = aligned ? RandomAxisAligned(rng) : RandomRotation(rng);
  Eigen::Vector3d u = RandomUnit(rng);
  if (rng() % 10 == 0) u = X_WA->R_WB * ((rng() & 1 ? 1.0 : -1.0) * Eigen::Vector3d::Unit(static_cast<int>(rng() % 3)));
  X_WB->p_WB = X_WA->p_WB + u;
}

double RandomTarget(Rng& rng, int i) {
  switch (i % 5) {
    case 0:
    case 1: return Uniform(rng, 1.02, 3.0);
    case 2:
    case 3: return Uniform(rng, 0.15, 0.98);
    default: return Uniform(rng, 0.999, 1.001);
  }
}

// Builds n cases for the ordered pair; every case has a converged oracle.
std::vector<Case> MakeCases(ShapeType ta, ShapeType tb, int n, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<Case> cases;
  cases.reserve(n);
  int attempts = 0;
  while (static_cast<int>(cases.size()) < n) {
    if (++attempts > 3 * n) throw std::runtime_error("MakeCases: oracle failed too often");
    Case c{RandomShape(ta, rng), RandomShape(tb, rng), Pose(), Pose()};
    RandomPosesUnit(rng, &c.X_WA, &c.X_WB);
    const double tau = RandomTarget(rng, static_cast<int>(cases.size()));
    const OracleResult o = FclOracleScaling(c.A, c.X_WA, c.B, c.X_WB);
    if (!o.ok || !(o.alpha > 0)) {
      ADD_FAILURE() << "oracle failed (" << o.message << ") on\n" << Describe(c);
      continue;
    }
    const Eigen::Vector3d u = c.X_WB.p_WB - c.X_WA.p_WB;
    c.X_WB.p_WB = c.X_WA.p_WB + (tau / o.alpha) * u;
    c.alpha_ref = tau;  // homogeneity: alpha*(k u) = k alpha*(u)
    cases.push_back(std::move(c));
  }
  return cases;
}

std::uint64_t PairSeed(ShapeType a, ShapeType b, std::uint64_t salt) {
  return 0x9E3779B97F4A7C15ull * (static_cast<std::uint64_t>(a) * 16 + static_cast<std::uint64_t>(b) + 1) + salt;
}

std::string PairName(ShapeType a, ShapeType b) {
  return std::string(ShapeTypeName(a)) + "_" + std::string(ShapeTypeName(b));
}

using Pair = std::tuple<ShapeType, ShapeType>;

std::vector<Pair> AllPairs() {
  std::vector<Pair> pairs;
  for (ShapeType a : kFclTypes) {
    for (ShapeType b : kFclTypes) pairs.emplace_back(a, b);
  }
  return pairs;
}

std::string PairParamName(const ::testing::TestParamInfo<Pair>& info) {
  return PairName(std::get<0>(info.param), std::get<1>(info.param));
}

double RelErr(double a, double ref) { return std::abs(a - ref) / std::max(std::abs(ref), 1e-300); }

// ===================================================== part 1: the oracle

constexpr double kOracleTol = 1e-9;  // what the oracle is verified to (relative)

Pose At(const Eigen::Vector3d& p, const Eigen::Matrix3d& R = Eigen::Matrix3d::Identity()) { return Pose(p, R); }

// Oracle vs a closed form, with a reproducer on failure.
void ExpectOracle(const Shape& A, const Pose& X_WA, const Shape& B, const Pose& X_WB, double expected) {
  const OracleResult o = FclOracleScaling(A, X_WA, B, X_WB);
  const Case c{A, B, X_WA, X_WB, o.alpha};
  EXPECT_TRUE(o.ok) << o.message << "\n" << Describe(c);
  EXPECT_LT(RelErr(o.alpha, expected), kOracleTol)
      << "closed form " << fcl_oracle::Num(expected) << ", oracle iterations " << o.iterations << " bracket ["
      << fcl_oracle::Num(o.lower) << ", " << fcl_oracle::Num(o.upper) << "]\n"
      << Describe(c);
}

TEST(FclOracle, SphereSphereClosedForm) {
  Rng rng(1);
  for (int i = 0; i < 200; ++i) {
    const double ra = Uniform(rng, 0.05, 1.0), rb = Uniform(rng, 0.05, 1.0);
    const Pose X_WA = At(Eigen::Vector3d(Uniform(rng, -3, 3), Uniform(rng, -3, 3), Uniform(rng, -3, 3)),
                         RandomRotation(rng));
    const Pose X_WB = At(X_WA.p_WB + Uniform(rng, 0.05, 4.0) * RandomUnit(rng), RandomRotation(rng));
    const double expected = (X_WB.p_WB - X_WA.p_WB).norm() / (ra + rb);
    ExpectOracle(Shape::Sphere(ra), X_WA, Shape::Sphere(rb), X_WB, expected);
  }
}

TEST(FclOracle, AlignedBoxesClosedForm) {
  // Same orientation R: the Minkowski difference is a box with half sizes
  // hA + hB, so alpha* = max_i |(R^T q)_i| / (hA_i + hB_i).
  Rng rng(2);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d sa(Uniform(rng, 0.1, 1.5), Uniform(rng, 0.1, 1.5), Uniform(rng, 0.1, 1.5));
    const Eigen::Vector3d sb(Uniform(rng, 0.1, 1.5), Uniform(rng, 0.1, 1.5), Uniform(rng, 0.1, 1.5));
    const Eigen::Matrix3d R = (i % 4 == 0) ? Eigen::Matrix3d::Identity() : RandomRotation(rng);
    Eigen::Vector3d q_B = Uniform(rng, 0.1, 3.0) * RandomUnit(rng);
    if (i % 3 == 0) q_B = q_B.norm() * Eigen::Vector3d::Unit(i % 3);  // exactly along an axis: face-face
    const Pose X_WA = At(Eigen::Vector3d(0.3, -0.2, 1.0), R);
    const Pose X_WB = At(X_WA.p_WB + R * q_B, R);
    const double expected = q_B.cwiseAbs().cwiseQuotient(0.5 * (sa + sb)).maxCoeff();
    ExpectOracle(Shape::Box(sa), X_WA, Shape::Box(sb), X_WB, expected);
    // The same box as a polytope, on either side.
    const Eigen::MatrixXd A = (Eigen::MatrixXd(6, 3) << 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1).finished();
    const Eigen::VectorXd b = (Eigen::VectorXd(6) << sa.x(), sa.x(), sa.y(), sa.y(), sa.z(), sa.z()).finished() / 2;
    const Shape pa = Shape::Polytope(A, b);
    ExpectOracle(pa, X_WA, Shape::Box(sb), X_WB, expected);
    ExpectOracle(Shape::Box(sb), X_WB, pa, X_WA, expected);
  }
}

TEST(FclOracle, ConeAlongAxisClosedForm) {
  Rng rng(3);
  for (int i = 0; i < 100; ++i) {
    const double h = Uniform(rng, 0.2, 1.5), ang = Uniform(rng, 0.15, 1.2), rs = Uniform(rng, 0.05, 0.8);
    const double h2 = Uniform(rng, 0.2, 1.5), ang2 = Uniform(rng, 0.15, 1.2);
    const Shape cone = Shape::Cone(h, ang), cone2 = Shape::Cone(h2, ang2), sphere = Shape::Sphere(rs);
    const Eigen::Matrix3d R = RandomRotation(rng);
    const Eigen::Vector3d x = R.col(0);
    const Pose X_WA = At(Eigen::Vector3d(1, 2, 3), R);
    const double dist = Uniform(rng, 0.2, 4.0);
    // Sphere beyond the apex (body -x) and beyond the base centre (body +x).
    ExpectOracle(cone, X_WA, sphere, At(X_WA.p_WB - dist * x), dist / (0.75 * h + rs));
    ExpectOracle(cone, X_WA, sphere, At(X_WA.p_WB + dist * x), dist / (0.25 * h + rs));
    ExpectOracle(sphere, At(X_WA.p_WB + dist * x), cone, X_WA, dist / (0.25 * h + rs));
    // Cone-cone apex to apex (B flipped to face A) and base to base.
    const Eigen::Matrix3d flip = R * Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    ExpectOracle(cone, X_WA, cone2, At(X_WA.p_WB - dist * x, flip), dist / (0.75 * (h + h2)));
    ExpectOracle(cone, X_WA, cone2, At(X_WA.p_WB + dist * x, flip), dist / (0.25 * (h + h2)));
  }
}

TEST(FclOracle, CapsuleCylinderClosedForm) {
  Rng rng(4);
  for (int i = 0; i < 100; ++i) {
    const double r = Uniform(rng, 0.05, 0.5), l = Uniform(rng, 0.1, 1.5), rs = Uniform(rng, 0.05, 0.8);
    const double r2 = Uniform(rng, 0.05, 0.5), l2 = Uniform(rng, 0.1, 1.5);
    const Eigen::Matrix3d R = RandomRotation(rng);
    const Pose X_WA = At(Eigen::Vector3d(-1, 0.5, 2), R);
    const double dist = Uniform(rng, 0.2, 4.0);
    const Shape sphere = Shape::Sphere(rs);
    const Shape cap = Shape::Capsule(r, l), cap2 = Shape::Capsule(r2, l2);
    const Shape cyl = Shape::Cylinder(r, l), cyl2 = Shape::Cylinder(r2, l2);
    for (double sgn : {1.0, -1.0}) {
      const Eigen::Vector3d x = sgn * R.col(0), y = sgn * R.col(1);
      ExpectOracle(cap, X_WA, sphere, At(X_WA.p_WB + dist * x), dist / (0.5 * l + r + rs));
      ExpectOracle(cap, X_WA, sphere, At(X_WA.p_WB + dist * y), dist / (r + rs));
      ExpectOracle(cyl, X_WA, sphere, At(X_WA.p_WB + dist * x), dist / (0.5 * l + rs));
      ExpectOracle(cyl, X_WA, sphere, At(X_WA.p_WB + dist * y), dist / (r + rs));
      // Collinear capsules / cylinders (end to end) and parallel ones side by side.
      ExpectOracle(cap, X_WA, cap2, At(X_WA.p_WB + dist * x, R), dist / (0.5 * (l + l2) + r + r2));
      ExpectOracle(cap, X_WA, cap2, At(X_WA.p_WB + dist * y, R), dist / (r + r2));
      ExpectOracle(cyl, X_WA, cyl2, At(X_WA.p_WB + dist * x, R), dist / (0.5 * (l + l2)));
      ExpectOracle(cyl, X_WA, cyl2, At(X_WA.p_WB + dist * y, R), dist / (r + r2));
      ExpectOracle(cyl, X_WA, cap2, At(X_WA.p_WB + dist * x, R), dist / (0.5 * (l + l2) + r2));
    }
  }
}

TEST(FclOracle, EllipsoidPolytopeClosedForm) {
  Rng rng(5);
  for (int i = 0; i < 100; ++i) {
    // Ellipsoid with a general P: along each principal axis the Minkowski sum
    // with a sphere extends semi_axis + radius.
    const Eigen::Vector3d axes(Uniform(rng, 0.1, 1.0), Uniform(rng, 0.1, 1.0), Uniform(rng, 0.1, 1.0));
    const Eigen::Matrix3d V = RandomRotation(rng);
    const Eigen::Matrix3d P = V * axes.cwiseInverse().cwiseAbs2().asDiagonal() * V.transpose();
    const Shape ell = Shape::EllipsoidFromMatrix(0.5 * (P + P.transpose()));
    const Eigen::Matrix3d R = RandomRotation(rng);
    const Pose X_WA = At(Eigen::Vector3d(0.1, 0.2, -0.3), R);
    const double rs = Uniform(rng, 0.05, 0.8), dist = Uniform(rng, 0.2, 4.0);
    const Shape sphere = Shape::Sphere(rs);
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d u = R * V.col(k);
      ExpectOracle(ell, X_WA, sphere, At(X_WA.p_WB + dist * u), dist / (axes[k] + rs));
      ExpectOracle(sphere, At(X_WA.p_WB - dist * u), ell, X_WA, dist / (axes[k] + rs));
    }
    // Polytope: along the normal n of a facet whose foot point b n lies in the
    // facet, the sum with a sphere extends b + radius.
    const Shape poly = RandomPolytope(rng);
    for (int f = 0; f < poly.num_halfspaces(); ++f) {
      const Eigen::Vector3d foot = poly.offsets()[f] * poly.normals()[f];
      bool interior = true;  // strictly inside every other half-space
      for (int j = 0; j < poly.num_halfspaces(); ++j) {
        interior = interior && (j == f || poly.normals()[j].dot(foot) < (1 - 1e-6) * poly.offsets()[j]);
      }
      if (!interior) continue;
      const Eigen::Vector3d u = R * poly.normals()[f];
      ExpectOracle(poly, X_WA, sphere, At(X_WA.p_WB + dist * u), dist / (poly.offsets()[f] + rs));
    }
  }
}

TEST(FclOracle, FclDistanceClosedForm) {
  Rng rng(6);
  for (int i = 0; i < 100; ++i) {
    const double ra = Uniform(rng, 0.05, 1.0), rb = Uniform(rng, 0.05, 1.0), gap = Uniform(rng, 0.01, 2.0);
    const Eigen::Vector3d u = RandomUnit(rng);
    const Pose X_WA = At(Eigen::Vector3d(1, 1, 1), RandomRotation(rng));
    const Pose X_WB = At(X_WA.p_WB + (ra + rb + gap) * u, RandomRotation(rng));
    const auto d = fcl_oracle::FclDistance(Shape::Sphere(ra), X_WA, Shape::Sphere(rb), X_WB);
    EXPECT_TRUE(d.separated);
    EXPECT_NEAR(d.distance, gap, 1e-12);
    EXPECT_LT((d.p_A - (X_WA.p_WB + ra * u)).norm(), 1e-9);
    EXPECT_LT((d.p_B - (X_WB.p_WB - rb * u)).norm(), 1e-9);
    // Boxes, same orientation, separated along body y of A.
    const Eigen::Vector3d sa(0.3, 0.4, 0.5), sb(0.6, 0.2, 0.1);
    const Eigen::Matrix3d R = RandomRotation(rng);
    const Pose Y_WA = At(Eigen::Vector3d(-1, 0, 0), R);
    const Pose Y_WB = At(Y_WA.p_WB + R * Eigen::Vector3d(0.01, 0.5 * (sa.y() + sb.y()) + gap, -0.02), R);
    const auto e = fcl_oracle::FclDistance(Shape::Box(sa), Y_WA, Shape::Box(sb), Y_WB,
                                           {.gjk_tolerance = 1e-12, .gjk_max_iterations = 1000});
    EXPECT_NEAR(e.distance, gap, 1e-9);
  }
  // Overlapping: FCL reports a non-positive distance.
  const auto o = fcl_oracle::FclDistance(Shape::Sphere(1), Pose(), Shape::Box(Eigen::Vector3d(1, 1, 1)),
                                         At(Eigen::Vector3d(1.2, 0, 0)));
  EXPECT_FALSE(o.separated);
}

// Frame conventions in isolation: a point just inside / outside each shape
// (by tvcbf's Gauge) must collide / not collide with a tiny FCL sphere.
TEST(FclOracle, ConversionMatchesGauge) {
  Rng rng(7);
  for (ShapeType t : kFclTypes) {
    for (int i = 0; i < 30; ++i) {
      const Shape s = RandomShape(t, rng);
      const Pose X = At(Eigen::Vector3d(0.5, -1, 2), RandomRotation(rng));
      const double alpha = Uniform(rng, 0.5, 2.0);
      const Eigen::Vector3d dir_B = RandomUnit(rng);
      const double g = s.Gauge(dir_B);  // boundary of alpha*S along dir_B at alpha / g
      const Shape dot = Shape::Sphere(1e-6);
      for (double f : {0.99, 1.01}) {
        const Pose Xp = At(X.ToWorld((f * alpha / g) * dir_B));
        // The tiny sphere scaled by alpha too: radius alpha * 1e-6, far smaller than the 1% margin.
        const bool hit = fcl_oracle::FclCollide(s, X, dot, Xp, alpha);
        EXPECT_EQ(hit, f < 1) << ShapeToCpp(s) << " dir " << dir_B.transpose() << " alpha " << alpha;
      }
    }
  }
}

class FclOracleCertificate : public ::testing::TestWithParam<Pair> {};

// The oracle is sandwiched by solver-independent bounds built from its own
// normal (support functions) and witness (gauges), and agrees with fcl::collide.
TEST_P(FclOracleCertificate, RandomPoses) {
  const auto [ta, tb] = GetParam();
  Rng rng(PairSeed(ta, tb, 17));
  double worst_gap = 0;
  int iterations = 0;
  for (int i = 0; i < 40; ++i) {
    Case c{RandomShape(ta, rng), RandomShape(tb, rng), Pose(), Pose()};
    RandomPosesUnit(rng, &c.X_WA, &c.X_WB);
    c.X_WB.p_WB = c.X_WA.p_WB + Uniform(rng, 0.2, 3.0) * (c.X_WB.p_WB - c.X_WA.p_WB);
    const OracleResult o = FclOracleScaling(c.A, c.X_WA, c.B, c.X_WB);
    c.alpha_ref = o.alpha;
    ASSERT_TRUE(o.ok) << o.message << "\n" << Describe(c);
    iterations = std::max(iterations, o.iterations);
    const auto bounds = CertifyScaling(c.A, c.X_WA, c.B, c.X_WB, o.n_W, o.p_W);
    EXPECT_LE(bounds.lower, o.alpha * (1 + kOracleTol)) << Describe(c);
    EXPECT_GE(bounds.upper, o.alpha * (1 - kOracleTol)) << Describe(c);
    const double gap = (bounds.upper - bounds.lower) / o.alpha;
    worst_gap = std::max(worst_gap, gap);
    EXPECT_LT(gap, kOracleTol) << "certificate [" << fcl_oracle::Num(bounds.lower) << ", "
                               << fcl_oracle::Num(bounds.upper) << "]\n"
                               << Describe(c);
    if (i % 4 == 0) {
      EXPECT_FALSE(fcl_oracle::FclCollide(c.A, c.X_WA, c.B, c.X_WB, o.alpha * (1 - 1e-6))) << Describe(c);
      EXPECT_TRUE(fcl_oracle::FclCollide(c.A, c.X_WA, c.B, c.X_WB, o.alpha * (1 + 1e-6))) << Describe(c);
    }
  }
  RecordProperty("worst_certificate_gap", fcl_oracle::Num(worst_gap));
  RecordProperty("max_oracle_iterations", iterations);
}

INSTANTIATE_TEST_SUITE_P(AllPairs, FclOracleCertificate, ::testing::ValuesIn(AllPairs()), PairParamName);

// ==================================================== part 2: ComputeScaling

constexpr int kCasesPerPair = 1000;
constexpr double kAlphaTol = 1e-6;
constexpr double kWitnessTol = 1e-7;
constexpr int kMaxReported = 5;

void CheckMethod(ShapeType ta, ShapeType tb, ScalingMethod method) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<Case> cases = MakeCases(ta, tb, kCasesPerPair, PairSeed(ta, tb, 0));
  const auto t1 = std::chrono::steady_clock::now();
  ScalingSettings settings;
  settings.method = method;
  int failures = 0, separated = 0;
  double worst = 0;
  for (const Case& c : cases) {
    separated += c.alpha_ref > 1;
    const ScalingResult r = ComputeScaling(c.A, c.X_WA, c.B, c.X_WB, settings);
    const double err = RelErr(r.alpha, c.alpha_ref);
    const double gA = c.A.Gauge(c.X_WA.R_WB.transpose() * (r.p_W - c.X_WA.p_WB));
    const double gB = c.B.Gauge(c.X_WB.R_WB.transpose() * (r.p_W - c.X_WB.p_WB));
    const bool witness_ok = gA <= r.alpha * (1 + kWitnessTol) && gB <= r.alpha * (1 + kWitnessTol);
    const bool ok = r.ok() && err <= kAlphaTol && witness_ok;
    if (std::isfinite(err)) worst = std::max(worst, err);
    if (ok) continue;
    if (++failures <= kMaxReported) {
      ADD_FAILURE() << ScalingMethodName(method) << " " << PairName(ta, tb) << ": status "
                    << ScalingStatusName(r.status) << ", alpha " << fcl_oracle::Num(r.alpha) << " vs oracle "
                    << fcl_oracle::Num(c.alpha_ref) << " (rel err " << err << "), witness gauges A "
                    << fcl_oracle::Num(gA) << " B " << fcl_oracle::Num(gB) << ", iterations " << r.iterations
                    << "\n"
                    << Describe(c);
    }
  }
  const auto t2 = std::chrono::steady_clock::now();
  EXPECT_EQ(failures, 0) << ScalingMethodName(method) << " " << PairName(ta, tb) << ": " << failures << " of "
                         << cases.size() << " cases failed (first " << kMaxReported
                         << " printed); worst finite rel err " << worst;
  // The mix must actually contain both regimes.
  EXPECT_GT(separated, kCasesPerPair / 4);
  EXPECT_GT(static_cast<int>(cases.size()) - separated, kCasesPerPair / 4);
  ::testing::Test::RecordProperty("oracle_ms", std::to_string(std::chrono::duration<double, std::milli>(t1 - t0).count()));
  ::testing::Test::RecordProperty("solver_ms", std::to_string(std::chrono::duration<double, std::milli>(t2 - t1).count()));
  ::testing::Test::RecordProperty("worst_rel_err", fcl_oracle::Num(worst));
}

class ScalingVsFcl : public ::testing::TestWithParam<Pair> {};

TEST_P(ScalingVsFcl, InteriorPoint) {
  CheckMethod(std::get<0>(GetParam()), std::get<1>(GetParam()), ScalingMethod::kInteriorPoint);
}

TEST_P(ScalingVsFcl, SupportRaycast) {
  CheckMethod(std::get<0>(GetParam()), std::get<1>(GetParam()), ScalingMethod::kSupportRaycast);
}

INSTANTIATE_TEST_SUITE_P(AllPairs, ScalingVsFcl, ::testing::ValuesIn(AllPairs()), PairParamName);

}  // namespace
}  // namespace tvcbf
