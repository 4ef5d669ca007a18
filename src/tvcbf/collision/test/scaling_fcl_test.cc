// ComputeScaling against an FCL-based oracle (tests/fcl_oracle.h).
//
// Part 1 verifies the oracle: closed forms (sphere-sphere, aligned boxes,
// cones / capsules / cylinders / ellipsoids / polytopes along axes or face
// normals), FCL's distance, the frame conventions of the conversion, known
// FCL 0.7 defects and their detection, and on random poses of all 49 pairs:
// invariance of the oracle under swapping A and B and under a rigid change of
// the world frame, agreement with FCL-independent certificates
// (support-function lower bound, gauge upper bound) and with fcl::collide.
//
// Part 2 compares ComputeScaling (each method alone, and the default
// settings) with the reference on 1000
// seeded random configurations per ordered pair of the 7 FCL-representable
// primitives: alpha to 1e-6 relative and the witness inside both scaled
// shapes (gauges <= alpha (1 + 1e-7)).
//
// The configurations are built so that alpha* is known: alpha* is positively
// homogeneous in r_B - r_A, so the reference is computed once at
// r_B - r_A = u (random unit u) and the pose is then moved to
// r_B - r_A = (tau / alpha*_u) u, which has alpha* = tau for a chosen target
// tau: 40% separated in [1.02, 3], 40% overlapping in [0.15, 0.98], 20% near
// contact in [0.999, 1.001]. 15% of the orientations are axis-aligned
// (parallel faces and edges, the hard cases) and 10% of the directions lie on
// a body axis of A.
//
// The reference is fcl_oracle::ReferenceScaling: the FCL oracle where an
// FCL-independent certificate corroborates it (to 1e-7), else the tight
// certificate, else the configuration is replaced by a new one (counted).

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <ostream>
#include <random>
#include <sstream>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

#include "fcl_oracle.h"
#include "tvcbf/collision/scaling.h"

namespace tvcbf {

// Readable parameter values in test listings (found by argument-dependent lookup).
void PrintTo(ShapeType type, std::ostream* os) { *os << ShapeTypeName(type); }

namespace {

using fcl_oracle::CertifyScaling;
using fcl_oracle::FclOracleScaling;
using fcl_oracle::Num;
using fcl_oracle::OracleResult;
using fcl_oracle::PoseToCpp;
using fcl_oracle::ReferenceResult;
using fcl_oracle::ReferenceScaling;
using fcl_oracle::ReferenceSource;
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
  double alpha_ref = 0;  // reference alpha*
  ReferenceSource source = ReferenceSource::kFcl;
  double fcl_alpha = 0, lower = 0, upper = 0;  // at this pose (scaled like alpha_ref)
};

std::string Describe(const Case& c) {
  std::ostringstream os;
  os << "  Shape A = " << ShapeToCpp(c.A) << ";\n  Pose X_WA = " << PoseToCpp(c.X_WA) << ";\n  Shape B = "
     << ShapeToCpp(c.B) << ";\n  Pose X_WB = " << PoseToCpp(c.X_WB) << ";\n  reference alpha* = " << Num(c.alpha_ref)
     << " (" << fcl_oracle::ReferenceSourceName(c.source) << "; FCL oracle " << Num(c.fcl_alpha)
     << ", certified bracket [" << Num(c.lower) << ", " << Num(c.upper) << "])\n";
  return os.str();
}

// Random orientations (15% axis-aligned, giving parallel faces / edges) and a
// random unit direction of r_B - r_A (10% along a body axis of A).
void RandomPosesUnit(Rng& rng, Pose* X_WA, Pose* X_WB) {
  X_WA->translation() = Eigen::Vector3d(Uniform(rng, -2, 2), Uniform(rng, -2, 2), Uniform(rng, -2, 2));
  const bool aligned = rng() % 100 < 15;
  X_WA->rotation() = aligned ? RandomAxisAligned(rng) : RandomRotation(rng);
  X_WB->rotation() = aligned ? RandomAxisAligned(rng) : RandomRotation(rng);
  Eigen::Vector3d u = RandomUnit(rng);
  if (rng() % 10 == 0) {
    u = X_WA->rotation() * ((rng() & 1 ? 1.0 : -1.0) * Eigen::Vector3d::Unit(static_cast<int>(rng() % 3)));
  }
  X_WB->translation() = X_WA->translation() + u;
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

struct CaseStats {
  int fcl = 0, certificate = 0, unresolved = 0;  // reference sources (unresolved ones were replaced)
  double seconds = 0;
};

// n cases for the ordered pair, each with a resolved reference.
std::vector<Case> MakeCases(ShapeType ta, ShapeType tb, int n, std::uint64_t seed, CaseStats* stats) {
  const auto t0 = std::chrono::steady_clock::now();
  Rng rng(seed);
  std::vector<Case> cases;
  cases.reserve(n);
  while (static_cast<int>(cases.size()) < n) {
    Case c{RandomShape(ta, rng), RandomShape(tb, rng), Pose(), Pose()};
    RandomPosesUnit(rng, &c.X_WA, &c.X_WB);
    const double tau = RandomTarget(rng, static_cast<int>(cases.size()));
    const ReferenceResult r = ReferenceScaling(c.A, c.X_WA, c.B, c.X_WB);
    if (r.source == ReferenceSource::kUnresolved || !(r.alpha > 0)) {
      ++stats->unresolved;
      if (stats->unresolved > n / 10) throw std::runtime_error("MakeCases: too many unresolved references");
      continue;
    }
    (r.source == ReferenceSource::kFcl ? stats->fcl : stats->certificate)++;
    const double k = tau / r.alpha;  // homogeneity: alpha*(k u) = k alpha*(u)
    c.X_WB.translation() = c.X_WA.translation() + k * (c.X_WB.translation() - c.X_WA.translation());
    c.alpha_ref = tau;
    c.source = r.source;
    c.fcl_alpha = k * r.fcl.alpha;
    c.lower = k * r.bounds.lower;
    c.upper = k * r.bounds.upper;
    cases.push_back(std::move(c));
  }
  stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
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

constexpr double kOracleTol = 1e-10;  // closed forms (relative)

Pose At(const Eigen::Vector3d& p, const Eigen::Matrix3d& R = Eigen::Matrix3d::Identity()) { return Pose(p, R); }

// Oracle vs a closed form, with a reproducer on failure.
void ExpectOracle(const Shape& A, const Pose& X_WA, const Shape& B, const Pose& X_WB, double expected) {
  const OracleResult o = FclOracleScaling(A, X_WA, B, X_WB);
  Case c{A, B, X_WA, X_WB};
  c.alpha_ref = c.fcl_alpha = o.alpha;
  EXPECT_TRUE(o.ok) << o.message << "\n" << Describe(c);
  EXPECT_LT(RelErr(o.alpha, expected), kOracleTol)
      << "closed form " << Num(expected) << ", oracle iterations " << o.iterations << "\n"
      << Describe(c);
}

TEST(FclOracle, SphereSphereClosedForm) {
  Rng rng(1);
  for (int i = 0; i < 200; ++i) {
    const double ra = Uniform(rng, 0.05, 1.0), rb = Uniform(rng, 0.05, 1.0);
    const Pose X_WA = At(Eigen::Vector3d(Uniform(rng, -3, 3), Uniform(rng, -3, 3), Uniform(rng, -3, 3)),
                         RandomRotation(rng));
    const Pose X_WB = At(X_WA.translation() + Uniform(rng, 0.05, 4.0) * RandomUnit(rng), RandomRotation(rng));
    const double expected = (X_WB.translation() - X_WA.translation()).norm() / (ra + rb);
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
    const Pose X_WB = At(X_WA.translation() + R * q_B, R);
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
    ExpectOracle(cone, X_WA, sphere, At(X_WA.translation() - dist * x), dist / (0.75 * h + rs));
    ExpectOracle(cone, X_WA, sphere, At(X_WA.translation() + dist * x), dist / (0.25 * h + rs));
    ExpectOracle(sphere, At(X_WA.translation() + dist * x), cone, X_WA, dist / (0.25 * h + rs));
    // Cone-cone apex to apex (B flipped to face A) and base to base.
    const Eigen::Matrix3d flip = R * Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    ExpectOracle(cone, X_WA, cone2, At(X_WA.translation() - dist * x, flip), dist / (0.75 * (h + h2)));
    ExpectOracle(cone, X_WA, cone2, At(X_WA.translation() + dist * x, flip), dist / (0.25 * (h + h2)));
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
      ExpectOracle(cap, X_WA, sphere, At(X_WA.translation() + dist * x), dist / (0.5 * l + r + rs));
      ExpectOracle(cap, X_WA, sphere, At(X_WA.translation() + dist * y), dist / (r + rs));
      ExpectOracle(cyl, X_WA, sphere, At(X_WA.translation() + dist * x), dist / (0.5 * l + rs));
      ExpectOracle(cyl, X_WA, sphere, At(X_WA.translation() + dist * y), dist / (r + rs));
      // Collinear capsules / cylinders (end to end) and parallel ones side by side.
      ExpectOracle(cap, X_WA, cap2, At(X_WA.translation() + dist * x, R), dist / (0.5 * (l + l2) + r + r2));
      ExpectOracle(cap, X_WA, cap2, At(X_WA.translation() + dist * y, R), dist / (r + r2));
      ExpectOracle(cyl, X_WA, cyl2, At(X_WA.translation() + dist * x, R), dist / (0.5 * (l + l2)));
      ExpectOracle(cyl, X_WA, cyl2, At(X_WA.translation() + dist * y, R), dist / (r + r2));
      ExpectOracle(cyl, X_WA, cap2, At(X_WA.translation() + dist * x, R), dist / (0.5 * (l + l2) + r2));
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
      ExpectOracle(ell, X_WA, sphere, At(X_WA.translation() + dist * u), dist / (axes[k] + rs));
      ExpectOracle(sphere, At(X_WA.translation() - dist * u), ell, X_WA, dist / (axes[k] + rs));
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
      ExpectOracle(poly, X_WA, sphere, At(X_WA.translation() + dist * u), dist / (poly.offsets()[f] + rs));
    }
  }
}

TEST(FclOracle, FclDistanceClosedForm) {
  Rng rng(6);
  for (int i = 0; i < 100; ++i) {
    const double ra = Uniform(rng, 0.05, 1.0), rb = Uniform(rng, 0.05, 1.0), gap = Uniform(rng, 0.01, 2.0);
    const Eigen::Vector3d u = RandomUnit(rng);
    const Pose X_WA = At(Eigen::Vector3d(1, 1, 1), RandomRotation(rng));
    const Pose X_WB = At(X_WA.translation() + (ra + rb + gap) * u, RandomRotation(rng));
    const auto d = fcl_oracle::FclDistance(Shape::Sphere(ra), X_WA, Shape::Sphere(rb), X_WB);
    EXPECT_TRUE(d.separated);
    EXPECT_NEAR(d.distance, gap, 1e-12);
    EXPECT_LT((d.p_A - (X_WA.translation() + ra * u)).norm(), 1e-9);
    EXPECT_LT((d.p_B - (X_WB.translation() - rb * u)).norm(), 1e-9);
    // Boxes, same orientation, separated along body y of A.
    const Eigen::Vector3d sa(0.3, 0.4, 0.5), sb(0.6, 0.2, 0.1);
    const Eigen::Matrix3d R = RandomRotation(rng);
    const Pose Y_WA = At(Eigen::Vector3d(-1, 0, 0), R);
    const Pose Y_WB = At(Y_WA.translation() + R * Eigen::Vector3d(0.01, 0.5 * (sa.y() + sb.y()) + gap, -0.02), R);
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


Eigen::Matrix3d Rows(std::initializer_list<double> v) {
  Eigen::Matrix3d m;
  auto it = v.begin();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = *it++;
  return m;
}

// Reproducers of FCL 0.7 defects found by this test (GST_INDEP): the oracle
// alone is wrong there, ReferenceScaling detects and corrects it.
TEST(FclOracle, KnownFclDefectAxisAlignedCones) {
  // B's apex touches the lateral surface of a flat cone A, axes parallel.
  const Shape A = Shape::Cone(0.60668040342883145, 1.1449383768480823);
  const Pose X_WA(Eigen::Vector3d(-1.8087177866418103, 1.8341247193418404, 1.9977420491180333),
                  Rows({0, 0, 1, 0, -1, 0, 1, 0, 0}));
  const Shape B = Shape::Cone(0.95032319536761456, 0.54990645747473266);
  const Pose X_WB(Eigen::Vector3d(-1.7724981530347326, 1.534065705962482, 1.8613874646175388),
                  Rows({0, 0, -1, 0, -1, 0, -1, 0, 0}));
  constexpr double kTrue = 0.2341716274413939;  // certified: lower = upper to 1e-15
  const ReferenceResult r = ReferenceScaling(A, X_WA, B, X_WB);
  EXPECT_EQ(r.source, ReferenceSource::kCertificate);
  EXPECT_LT(RelErr(r.alpha, kTrue), 1e-12);
  EXPECT_LT(RelErr(r.bounds.lower, kTrue), 1e-12);
  EXPECT_LT(RelErr(r.bounds.upper, kTrue), 1e-12);
  // FCL itself: the scaled shapes overlap at 1.02 alpha*, yet FCL reports no
  // collision and a positive distance (its oracle converges to ~0.24302).
  const auto witness = CertifyScaling(A, X_WA, B, X_WB, r.bounds.n_W, r.bounds.p_W);
  EXPECT_LT(witness.upper, kTrue * (1 + 1e-12));  // a point inside both at alpha*
  const bool fcl_collides = fcl_oracle::FclCollide(A, X_WA, B, X_WB, 1.02 * kTrue);
  const auto fa = fcl_oracle::MakeFclShape(A, 1.02 * kTrue), fb = fcl_oracle::MakeFclShape(B, 1.02 * kTrue);
  const auto d = fcl_oracle::FclDistance(fa, fcl_oracle::FclTransform(X_WA, fa), fb,
                                         fcl_oracle::FclTransform(X_WB, fb), fcl_oracle::MakeGjkSolver({}));
  RecordProperty("fcl_collides_at_1.02_alpha", fcl_collides ? "true" : "false");
  RecordProperty("fcl_distance_at_1.02_alpha", Num(d.distance));
  RecordProperty("fcl_oracle_alpha", Num(r.fcl.alpha));
}

TEST(FclOracle, KnownFclDefectOverlappingBoxes) {
  // FCL's GJK distance returns a positive distance (~0.22) for these boxes
  // scaled by alpha in [1.66, 1.70], although they overlap from alpha* = 1.654.
  const Shape A = Shape::Box(Eigen::Vector3d(1.2955837518531577, 0.17727155130164401, 0.69909444459220704));
  const Pose X_WA(Eigen::Vector3d(0.92392966060831982, -1.513449353270683, 1.8136326406485024),
                  Rows({0.52074696541330767, 0.82831959073282957, 0.20666217269018838, -0.55526517963229072,
                        0.1447515640853414, 0.8189795876471937, 0.64846216412428515, -0.54123344344473501,
                        0.53531596407748161}));
  const Shape B = Shape::Box(Eigen::Vector3d(0.50220551102551414, 0.45879259329188882, 1.3626360959425032));
  const Pose X_WB(Eigen::Vector3d(1.1646238420947683, -1.7766379545782118, 3.3989339159492555),
                  Rows({-0.42454101838098435, 0.70968907360665989, 0.56223335236835392, -0.86679413601172484,
                        -0.49799233859344061, -0.025914406763874159, 0.26159673065182643, -0.49834230154137715,
                        0.82657250196623333}));
  const ReferenceResult r = ReferenceScaling(A, X_WA, B, X_WB);
  EXPECT_NE(r.source, ReferenceSource::kUnresolved);
  EXPECT_TRUE(r.fcl.ok) << r.fcl.message;  // the plausibility checks reject the bogus distances
  EXPECT_LT(r.bounds.upper - r.bounds.lower, 1e-9 * r.alpha);
  EXPECT_LT(RelErr(r.fcl.alpha, r.alpha), 1e-9);
  int bogus = 0;
  const auto solver = fcl_oracle::MakeGjkSolver({});
  for (double a = 1.66; a < 1.70; a += 0.001) {
    const auto fa = fcl_oracle::MakeFclShape(A, a), fb = fcl_oracle::MakeFclShape(B, a);
    bogus += fcl_oracle::FclDistance(fa, fcl_oracle::FclTransform(X_WA, fa), fb, fcl_oracle::FclTransform(X_WB, fb),
                                     solver)
                 .separated;
  }
  RecordProperty("fcl_bogus_separations_of_40", bogus);
}

TEST(FclOracle, KnownFclDefectPolytopes) {
  // With B placed for alpha >= alpha* = 1.11725..., FCL's GJK returns positive
  // distances (0.14 at alpha*, 0.07 at 1.35) with plausible-looking normals;
  // only the support-function separation proof rejects them (before it the
  // oracle converged to 1.4323, 28% too large).
  const Shape A = Shape::Polytope(
      (Eigen::MatrixXd(8, 3) << -1, -1, -1, 1, -1, -1, -1, 1, -1, 1, 1, -1, -1, -1, 1, 1, -1, 1, -1, 1, 1, 1, 1, 1)
              .finished() /
          std::sqrt(3.0),
      (Eigen::VectorXd(8) << 0.55514905090278599, 0.27879100416869773, 0.46003520696225952, 0.53452610770747855,
       0.40858629734106067, 0.45724270981055504, 0.15984494065328952, 0.34404624578919846)
          .finished());
  const Pose X_WA(Eigen::Vector3d(-0.10063347494938135, 1.990944395452062, 1.3213846393060726),
                  Rows({-0.37445827614364102, -0.85155887275427466, 0.36691754613400784, -0.061486718274660068,
                        -0.37203276482975567, -0.92618087076388078, 0.92520288742704715, -0.36937664805263043,
                        0.086951187283773601}));
  const Shape B = Shape::Polytope(
      (Eigen::MatrixXd(10, 3) << 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0.24207140327779825,
       0.68171309632418209, 0.69041197122820386, 0.52150014315359994, 0.64792831451761079, 0.55518150179661341,
       0.8992653566521337, 0.32082254300667218, -0.29731248581928571, -0.19298491866295314, -0.93120127853258738,
       -0.30922645428217821)
          .finished(),
      (Eigen::VectorXd(10) << 0.18686861182200723, 0.35604241070510845, 0.28058247155206861, 0.55924596346076982,
       0.39959525739164442, 0.35718453399760314, 0.51218151002600487, 0.41823365417461877, 0.28111850558117724,
       0.50533670512259077)
          .finished());
  const Pose X_WB(Eigen::Vector3d(-0.95219234770365602, 1.6189116306223064, 0.95200799125344227),
                  Rows({0.30995352390363562, 0.87665531710099986, 0.36797318926555489, 0.0015053366900744658,
                        0.38658095800213688, -0.9222542474131521, -0.95075051773910069, 0.28640987746356722,
                        0.11850246879342463}));
  constexpr double kTrue = 1.1172521094792534;  // certified bracket, width 1e-15
  const ReferenceResult r = ReferenceScaling(A, X_WA, B, X_WB);
  EXPECT_LT(r.bounds.upper - r.bounds.lower, 1e-12);
  EXPECT_LT(RelErr(r.alpha, kTrue), 1e-12);
  EXPECT_TRUE(r.fcl.ok) << r.fcl.message;
  EXPECT_LT(RelErr(r.fcl.alpha, kTrue), 1e-9);
  EXPECT_EQ(r.source, ReferenceSource::kFcl);
}

class FclOracleRandom : public ::testing::TestWithParam<Pair> {};

// On random poses of every pair:
//  * the reference is resolved (FCL corroborated, or a tight certificate) for
//    >= 90% of the configurations;
//  * where FCL is accepted, its oracle is invariant (to 1e-8) under swapping
//    A and B and under a rigid change of the world frame (both change FCL's
//    numerical path). Agreement of fcl::collide 1e-6 below / above alpha* is
//    recorded (fcl_collide_wrong), not required.
TEST_P(FclOracleRandom, ConsistencyAndCertificates) {
  constexpr int kCases = 40;
  constexpr double kInvarianceTol = 1e-8;
  const auto [ta, tb] = GetParam();
  Rng rng(PairSeed(ta, tb, 17));
  int by_source[3] = {0, 0, 0};
  double worst_invariance = 0, worst_fcl_vs_lower = 0;
  int collide_checks = 0, collide_wrong = 0;
  for (int i = 0; i < kCases; ++i) {
    Case c{RandomShape(ta, rng), RandomShape(tb, rng), Pose(), Pose()};
    RandomPosesUnit(rng, &c.X_WA, &c.X_WB);
    c.X_WB.translation() = c.X_WA.translation() + Uniform(rng, 0.2, 3.0) * (c.X_WB.translation() - c.X_WA.translation());
    const ReferenceResult r = ReferenceScaling(c.A, c.X_WA, c.B, c.X_WB);
    c.alpha_ref = r.alpha;
    c.source = r.source;
    c.fcl_alpha = r.fcl.alpha;
    c.lower = r.bounds.lower;
    c.upper = r.bounds.upper;
    ++by_source[static_cast<int>(r.source)];
    // The certified bracket must be consistent whatever FCL did.
    EXPECT_LE(r.bounds.lower, r.bounds.upper * (1 + 1e-12)) << Describe(c);
    if (r.source != ReferenceSource::kFcl) continue;
    worst_fcl_vs_lower = std::max(worst_fcl_vs_lower, RelErr(r.fcl.alpha, r.bounds.lower));

    const OracleResult swapped = FclOracleScaling(c.B, c.X_WB, c.A, c.X_WA);
    const Pose T(Eigen::Vector3d(Uniform(rng, -5, 5), Uniform(rng, -5, 5), Uniform(rng, -5, 5)), RandomRotation(rng));
    const auto move = [&](const Pose& X) { return T * X; };
    const OracleResult moved = FclOracleScaling(c.A, move(c.X_WA), c.B, move(c.X_WB));
    const double inv = std::max(RelErr(swapped.alpha, r.alpha), RelErr(moved.alpha, r.alpha));
    worst_invariance = std::max(worst_invariance, inv);
    EXPECT_LT(inv, kInvarianceTol) << "swapped " << Num(swapped.alpha) << " (" << swapped.message << "), moved "
                                   << Num(moved.alpha) << " (" << moved.message << ")\n"
                                   << Describe(c);
    if (i % 4 == 0) {
      // fcl::collide is itself occasionally wrong (e.g. no collision reported
      // for a polytope and a box overlapping at 1.000001 alpha*): counted only.
      ++collide_checks;
      collide_wrong += fcl_oracle::FclCollide(c.A, c.X_WA, c.B, c.X_WB, r.alpha * (1 - 1e-6));
      collide_wrong += !fcl_oracle::FclCollide(c.A, c.X_WA, c.B, c.X_WB, r.alpha * (1 + 1e-6));
    }
  }
  RecordProperty("fcl_collide_checks", 2 * collide_checks);
  RecordProperty("fcl_collide_wrong", collide_wrong);
  EXPECT_LE(by_source[2], kCases / 10) << "too many configurations without a reliable reference";
  RecordProperty("fcl_accepted", by_source[0]);
  RecordProperty("certificate_used", by_source[1]);
  RecordProperty("unresolved", by_source[2]);
  RecordProperty("worst_invariance", Num(worst_invariance));
  RecordProperty("worst_fcl_vs_certified_lower", Num(worst_fcl_vs_lower));
}

INSTANTIATE_TEST_SUITE_P(AllPairs, FclOracleRandom, ::testing::ValuesIn(AllPairs()), PairParamName);

// ==================================================== part 2: ComputeScaling

// Under AddressSanitizer (TVCBF_SANITIZE) the references are ~12x slower, so
// fewer configurations keep the sanitized suite short; the release build runs
// the full 1000 per pair.
#if defined(__SANITIZE_ADDRESS__)
#define TVCBF_FCL_TEST_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define TVCBF_FCL_TEST_SANITIZED 1
#endif
#endif
#ifdef TVCBF_FCL_TEST_SANITIZED
constexpr int kCasesPerPair = 250;
#else
constexpr int kCasesPerPair = 1000;
#endif
constexpr double kAlphaTol = 1e-6;
constexpr double kWitnessTol = 1e-7;
constexpr int kMaxReported = 5;

struct MethodStats {
  int failures = 0;
  double worst = 0;
  double seconds = 0;
};

// Settings that run `method` alone: no fallback to the other method.
ScalingSettings MethodOnly(ScalingMethod method) {
  ScalingSettings settings;
  settings.method = method;
  settings.fallback_to_interior_point = false;
  return settings;
}

MethodStats CheckMethod(ShapeType ta, ShapeType tb, const std::vector<Case>& cases, const ScalingSettings& settings,
                        std::string_view label) {
  MethodStats stats;
  const auto t0 = std::chrono::steady_clock::now();
  for (const Case& c : cases) {
    const ScalingResult r = ComputeScaling(c.A, c.X_WA, c.B, c.X_WB, settings);
    const double err = RelErr(r.alpha, c.alpha_ref);
    const double gA = c.A.Gauge(c.X_WA.rotation().transpose() * (r.p_W - c.X_WA.translation()));
    const double gB = c.B.Gauge(c.X_WB.rotation().transpose() * (r.p_W - c.X_WB.translation()));
    const bool witness_ok = gA <= r.alpha * (1 + kWitnessTol) && gB <= r.alpha * (1 + kWitnessTol);
    if (std::isfinite(err)) stats.worst = std::max(stats.worst, err);
    if (r.ok() && err <= kAlphaTol && witness_ok) continue;
    if (++stats.failures <= kMaxReported) {
      ADD_FAILURE() << label << " " << PairName(ta, tb) << ": status "
                    << ScalingStatusName(r.status) << ", alpha " << Num(r.alpha) << " vs reference "
                    << Num(c.alpha_ref) << " (rel err " << err << "), witness p_W " << r.p_W.transpose()
                    << " gauges A " << Num(gA) << " B " << Num(gB) << ", iterations " << r.iterations << "\n"
                    << Describe(c);
    }
  }
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(stats.failures, 0) << label << " " << PairName(ta, tb) << ": " << stats.failures
                               << " of " << cases.size() << " cases failed (first " << kMaxReported
                               << " printed); worst finite rel err " << stats.worst;
  return stats;
}

class ScalingVsFcl : public ::testing::TestWithParam<Pair> {};

// One test per pair checks each method alone and the default settings on the
// same cases (building the references dominates the runtime).
TEST_P(ScalingVsFcl, AllMethods) {
  const auto [ta, tb] = GetParam();
  CaseStats cs;
  const std::vector<Case> cases = MakeCases(ta, tb, kCasesPerPair, PairSeed(ta, tb, 0), &cs);
  int separated = 0;
  double fcl_worst = 0;  // FCL oracle error where the certificate replaced it
  for (const Case& c : cases) {
    separated += c.alpha_ref > 1;
    if (c.source == ReferenceSource::kCertificate) fcl_worst = std::max(fcl_worst, RelErr(c.fcl_alpha, c.alpha_ref));
  }
  EXPECT_GT(separated, kCasesPerPair / 4);
  EXPECT_GT(kCasesPerPair - separated, kCasesPerPair / 4);
  const MethodStats ipm = CheckMethod(ta, tb, cases, MethodOnly(ScalingMethod::kInteriorPoint), "interior_point");
  const MethodStats ray = CheckMethod(ta, tb, cases, MethodOnly(ScalingMethod::kSupportRaycast), "support_raycast");
  const MethodStats def = CheckMethod(ta, tb, cases, ScalingSettings{}, "default_settings");
  std::printf("[ pair     ] %-20s refs fcl %d / certificate %d (FCL off by <= %.1e) / replaced %d (%.2f s); "
              "ipm %d failed, worst %.1e (%.3f s); raycast %d failed, worst %.1e (%.3f s); default %d failed\n",
              PairName(ta, tb).c_str(), cs.fcl, cs.certificate, fcl_worst, cs.unresolved, cs.seconds, ipm.failures, ipm.worst,
              ipm.seconds, ray.failures, ray.worst, ray.seconds, def.failures);
  RecordProperty("references_fcl", cs.fcl);
  RecordProperty("references_certificate", cs.certificate);
  RecordProperty("references_replaced", cs.unresolved);
  RecordProperty("fcl_worst_rel_err_where_replaced", Num(fcl_worst));
  RecordProperty("ipm_failures", ipm.failures);
  RecordProperty("ipm_worst_rel_err", Num(ipm.worst));
  RecordProperty("raycast_failures", ray.failures);
  RecordProperty("raycast_worst_rel_err", Num(ray.worst));
  RecordProperty("default_failures", def.failures);
}

INSTANTIATE_TEST_SUITE_P(AllPairs, ScalingVsFcl, ::testing::ValuesIn(AllPairs()), PairParamName);

}  // namespace
}  // namespace tvcbf
