// Tests of the support-mapped ray cast (ScalingMethod::kSupportRaycast):
// closed forms, solver-independent certificates (gauge upper bound from the
// witness, support-function lower bound from the normal), the normal against
// finite differences, thin / far / deeply overlapping configurations, iteration
// limits and degenerate inputs, and agreement with the interior-point method.
#include "tvcbf/collision/scaling.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "shape_pair_checks.h"
#include "test_shapes.h"

namespace tvcbf {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using testing::AllTestShapes;
using testing::ForEachShapePair;
using testing::NamedShape;
using testing::PoseSampler;

ScalingSettings Raycast(double tol = ScalingSettings{}.tolerance) {
  ScalingSettings s;
  s.method = ScalingMethod::kSupportRaycast;
  s.tolerance = tol;
  s.fallback_to_interior_point = false;  // the ray cast on its own
  return s;
}

ScalingSettings Ipm() {
  ScalingSettings s;
  s.method = ScalingMethod::kInteriorPoint;
  return s;
}

Pose At(const Vector3d& p, const Matrix3d& R = Matrix3d::Identity()) { return Pose(p, R); }
Pose At(double x, double y, double z) { return At(Vector3d(x, y, z)); }

double RelErr(double a, double b) { return std::abs(a - b) / std::max(std::abs(b), 1e-300); }

// Gauge of p in shape S at pose X (<= alpha: p in r + alpha R S).
double GaugeAt(const Shape& S, const Pose& X, const Vector3d& p) { return S.Gauge(X.rotation().transpose() * (p - X.translation())); }

double SupportAt(const Shape& S, const Pose& X, const Vector3d& n_W) {
  const Vector3d n = X.rotation().transpose() * n_W;
  return n.dot(S.Support(n));
}

// Bounds on alpha* independent of the solver: the witness gives an upper
// bound (the least alpha containing it in both shapes); the normal n gives a
// lower bound n . z / h_D(n), h_D(n) = h_A(n) + h_B(-n) (weak duality).
struct Certificate {
  double lower, upper;
};

Certificate Certify(const Shape& A, const Pose& XA, const Shape& B, const Pose& XB, const ScalingResult& r) {
  Certificate c;
  c.upper = std::max(GaugeAt(A, XA, r.p_W), GaugeAt(B, XB, r.p_W));
  const Vector3d n = r.n_W.normalized();
  c.lower = n.dot(XB.translation() - XA.translation()) / (SupportAt(A, XA, n) + SupportAt(B, XB, -n));
  return c;
}

// Checks a solved result: status, certificate of alpha (relative width
// cert_tol), Euler's identity n . z = alpha and the witness inside both shapes.
void ExpectCertified(const Shape& A, const Pose& XA, const Shape& B, const Pose& XB, const ScalingResult& r,
                     double cert_tol = 1e-9) {
  ASSERT_EQ(r.status, ScalingStatus::kSolved) << "iterations " << r.iterations;
  ASSERT_TRUE(std::isfinite(r.alpha) && r.p_W.allFinite() && r.n_W.allFinite());
  const Certificate c = Certify(A, XA, B, XB, r);
  EXPECT_LE(c.lower, r.alpha * (1 + cert_tol)) << "alpha " << r.alpha;
  EXPECT_GE(c.upper, r.alpha * (1 - cert_tol)) << "alpha " << r.alpha;
  EXPECT_LE(c.upper - c.lower, cert_tol * r.alpha) << "certificate [" << c.lower << ", " << c.upper << "]";
  EXPECT_LE(GaugeAt(A, XA, r.p_W), r.alpha * (1 + 1e-8));
  EXPECT_LE(GaugeAt(B, XB, r.p_W), r.alpha * (1 + 1e-8));
  EXPECT_LT(std::abs(r.n_W.dot(XB.translation() - XA.translation()) - r.alpha), 1e-12 * r.alpha);
}

// alpha*(i, s) of the ray cast (tolerance 1e-14) with B translated by s along
// world axis i: its gradient in s is the normal n_W.
auto AlphaAlongRB(const Shape& A, const Pose& XA, const Shape& B, const Pose& XB) {
  return [&A, XA, &B, XB](int i, double s) {
    return ComputeScaling(A, XA, B, testing::Translated(XB, i, s), Raycast(1e-14)).alpha;
  };
}

// ------------------------------------------------------------ closed forms

TEST(SupportRaycast, SphereSphere) {
  PoseSampler rng(21);
  for (int t = 0; t < 300; ++t) {
    const double ra = rng.Uniform(0.01, 2), rb = rng.Uniform(0.01, 2);
    const Pose XA = rng.Random(Vector3d::Zero(), 3), XB = rng.Random(Vector3d::Zero(), 3);
    const Vector3d z = XB.translation() - XA.translation();
    const auto r = ComputeScaling(Shape::Sphere(ra), XA, Shape::Sphere(rb), XB, Raycast());
    ASSERT_EQ(r.status, ScalingStatus::kSolved);
    EXPECT_LT(RelErr(r.alpha, z.norm() / (ra + rb)), 1e-12);
    EXPECT_LT((r.n_W - z.normalized() / (ra + rb)).norm(), 1e-12 * r.n_W.norm());
    EXPECT_LT((r.p_W - (XA.translation() + z * ra / (ra + rb))).norm(), 1e-12 * z.norm());
  }
}

struct ClosedForm {
  std::string name;
  Shape a, b;
  Pose XA, XB;
  double alpha;
  Vector3d normal_dir;  // direction of n_W (zero: not checked)
};

Matrix3d Rot(double angle, const Vector3d& axis) { return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix(); }

std::vector<ClosedForm> ClosedForms() {
  std::vector<ClosedForm> v;
  const Shape ball = Shape::Sphere(0.2);
  const Vector3d half(0.3, 0.2, 0.4);
  const Shape box = Shape::Box(2 * half);
  // Sphere against each face of a box (the Minkowski sum's face is flat there).
  for (int i = 0; i < 3; ++i) {
    for (double s : {1.0, -1.0}) {
      Vector3d e = Vector3d::Zero();
      e[i] = s;
      v.push_back({"sphere_box_axis" + std::to_string(i) + (s > 0 ? "+" : "-"), ball, box, At(0, 0, 0),
                   At(2.5 * e + 0.05 * Vector3d(1, -1, 1).cwiseProduct(Vector3d::Ones() - e.cwiseAbs())), 0, e});
      // z = (2.5 e + offset): alpha = (2.5) / (R + h_i), the offset stays inside the face.
      v.back().alpha = 2.5 / (0.2 + half[i]);
    }
  }
  // Sphere against each face of the octahedron |x| + |y| + |z| <= 0.6.
  Eigen::MatrixXd Oct(8, 3);
  for (int i = 0; i < 8; ++i) Oct.row(i) << (i & 1 ? 1 : -1), (i & 2 ? 1 : -1), (i & 4 ? 1 : -1);
  const Shape octahedron = Shape::Polytope(Oct, Eigen::VectorXd::Constant(8, 0.6));
  for (int i = 0; i < 8; ++i) {
    const Vector3d nf = Oct.row(i).transpose().normalized();
    // B's face with outward normal nf faces A: z = -L nf.
    v.push_back({"sphere_octahedron_face" + std::to_string(i), ball, octahedron, At(0, 0, 0), At(-1.7 * nf),
                 1.7 / (0.2 + 0.6 / std::sqrt(3.0)), -nf});
  }
  // Axis-aligned boxes: a box of summed half sizes.
  v.push_back({"box_box", Shape::Box({0.4, 0.6, 0.2}), Shape::Box({1.0, 0.2, 0.4}), At(0, 0, 0), At(1.3, -0.2, 0.1),
               1.3 / 0.7, Vector3d::UnitX()});
  // Thin board: ball above its face, and two boards face to face.
  const Shape board = Shape::Box({0.9, 0.6, 0.02});
  v.push_back({"board_ball", board, ball, At(0, 0, 0), At(0.1, -0.1, 0.5), 0.5 / (0.01 + 0.2), Vector3d::UnitZ()});
  v.push_back({"board_board", board, board, At(0, 0, 0), At(0.2, 0.1, 0.3), 0.3 / 0.02, Vector3d::UnitZ()});
  // Capsules: parallel side by side, end to end.
  v.push_back({"capsules_side", Shape::Capsule(0.1, 1.0), Shape::Capsule(0.15, 0.5), At(0, 0, 0), At(0.1, 0.9, 0),
               0.9 / 0.25, Vector3d::UnitY()});
  v.push_back({"capsules_end", Shape::Capsule(0.1, 1.0), Shape::Capsule(0.15, 0.5), At(0, 0, 0), At(3, 0, 0),
               3 / (0.5 + 0.1 + 0.25 + 0.15), Vector3d::UnitX()});
  // Cylinders end to end along the axis (cap faces) and side by side.
  v.push_back({"cylinders_caps", Shape::Cylinder(0.3, 0.8), Shape::Cylinder(0.2, 0.5), At(0, 0, 0), At(2, 0.05, 0),
               2 / (0.4 + 0.25), Vector3d::UnitX()});
  v.push_back({"cylinder_ball_radial", Shape::Cylinder(0.3, 0.8), ball, At(0, 0, 0), At(0.1, 0.6, -0.8),
               1.0 / (0.3 + 0.2), Vector3d(0, 0.6, -0.8)});
  v.push_back({"cylinder_ball_cap", Shape::Cylinder(0.3, 0.8), ball, At(0, 0, 0), At(-1.5, 0.05, 0.1),
               1.5 / (0.4 + 0.2), -Vector3d::UnitX()});
  // Cone: base face and apex.
  v.push_back({"cone_base", Shape::Cone(0.8, 0.5), ball, At(0, 0, 0), At(2, 0.02, 0), 2 / (0.2 + 0.2),
               Vector3d::UnitX()});
  v.push_back({"cone_apex", Shape::Cone(0.8, 0.5), ball, At(0, 0, 0), At(-2, 0, 0), 2 / (0.6 + 0.2),
               -Vector3d::UnitX()});
  // Ellipsoid (rotated) along a principal axis.
  const Matrix3d Re = Rot(0.7, Vector3d(1, 2, 3));
  v.push_back({"ellipsoid_axis", Shape::Ellipsoid({0.3, 0.5, 0.7}), ball, At(Vector3d(0, 0, 0), Re),
               At(-3 * Re.col(1)), 3 / (0.5 + 0.2), -Re.col(1)});
  // Padded polygon along its normal and along an edge normal.
  Eigen::MatrixXd Sq(4, 2);
  Sq << 1, 0, -1, 0, 0, 1, 0, -1;
  const Shape square = Shape::PaddedPolygon(Sq, Eigen::VectorXd::Constant(4, 0.3), 0.05);
  v.push_back({"polygon_normal", square, ball, At(0, 0, 0), At(0.1, 0, 1.25), 1.25 / (0.05 + 0.2), Vector3d::UnitZ()});
  v.push_back({"polygon_edge", square, ball, At(0, 0, 0), At(-2.2, 0.1, 0), 2.2 / (0.3 + 0.05 + 0.2),
               -Vector3d::UnitX()});
  // 100 m apart; near 1e3 m from the world origin.
  v.push_back({"far_apart", ball, box, At(0, 0, 0), At(100, 0, 0), 100 / (0.2 + 0.3), Vector3d::UnitX()});
  v.push_back({"far_from_origin", Shape::Box({0.4, 0.6, 0.2}), Shape::Box({1.0, 0.2, 0.4}), At(1000, -1000, 1000),
               At(1001.3, -1000.2, 1000.1), 1.3 / 0.7, Vector3d::UnitX()});
  // Deep overlap.
  v.push_back({"deep_overlap", box, ball, At(0, 0, 0), At(0.005, 0, 0), 0.005 / (0.3 + 0.2), Vector3d::UnitX()});
  return v;
}

TEST(SupportRaycast, ClosedForms) {
  for (const auto& c : ClosedForms()) {
    SCOPED_TRACE(c.name);
    for (bool swap : {false, true}) {
      const auto r = swap ? ComputeScaling(c.b, c.XB, c.a, c.XA, Raycast()) : ComputeScaling(c.a, c.XA, c.b, c.XB, Raycast());
      ASSERT_EQ(r.status, ScalingStatus::kSolved) << "swap " << swap;
      EXPECT_LT(RelErr(r.alpha, c.alpha), 1e-11) << "swap " << swap << " alpha " << r.alpha << " expected " << c.alpha;
      if (swap) {
        ExpectCertified(c.b, c.XB, c.a, c.XA, r);
      } else {
        ExpectCertified(c.a, c.XA, c.b, c.XB, r);
      }
      if (c.normal_dir.norm() > 0) {
        const Vector3d n = (swap ? -1.0 : 1.0) * c.normal_dir.normalized();
        EXPECT_LT((r.n_W.normalized() - n).norm(), 1e-9) << "swap " << swap << " n_W " << r.n_W.transpose();
      }
    }
  }
}

// ------------------------------------------------------------ random poses

// All ordered pairs of the test shapes, in separated, near-touching and deeply
// overlapping configurations (alpha* = 1.7, 1 and 0.01, built from one solve by
// homogeneity), also 100 m apart: certified alpha and witness.
TEST(SupportRaycast, CertifiedOnRandomPosesOfAllPairs) {
  PoseSampler rng(31);
  long total_iterations = 0, solves = 0;
  int worst_iterations = 0;
  ForEachShapePair(30, [&](const NamedShape& A, const NamedShape& B, int) {
    const Pose XA = rng.Random(Vector3d::Zero(), 1);
    const Pose XB = rng.Random(Vector3d::Zero(), 1);
    const auto r0 = ComputeScaling(A.shape, XA, B.shape, XB, Raycast());
    ASSERT_NO_FATAL_FAILURE(ExpectCertified(A.shape, XA, B.shape, XB, r0));
    // 100 m apart: alpha* = r0.alpha * 100 / |z0|.
    const double far = r0.alpha * 100 / (XB.translation() - XA.translation()).norm();
    for (double target : {1.7, 1.0, 0.01, far}) {
      Pose XB2 = XB;
      XB2.translation() = XA.translation() + (XB.translation() - XA.translation()) * (target / r0.alpha);
      const auto r = ComputeScaling(A.shape, XA, B.shape, XB2, Raycast());
      ASSERT_NO_FATAL_FAILURE(ExpectCertified(A.shape, XA, B.shape, XB2, r));
      EXPECT_LT(RelErr(r.alpha, target), 1e-10) << "target " << target;
      total_iterations += r.iterations;
      worst_iterations = std::max(worst_iterations, r.iterations);
      ++solves;
    }
  });
  RecordProperty("mean_iterations", std::to_string(double(total_iterations) / solves));
  RecordProperty("worst_iterations", worst_iterations);
  EXPECT_LT(double(total_iterations) / solves, 12);
  EXPECT_LE(worst_iterations, 45);
}

// A common rigid motion to 1e3 m from the origin and swapping A and B leave
// alpha* unchanged.
TEST(SupportRaycast, InvariantUnderRigidMotionAndSwap) {
  PoseSampler rng(41);
  ForEachShapePair(10, [&](const NamedShape& A, const NamedShape& B, int) {
    const Pose XA = rng.Random(Vector3d::Zero(), 1.2), XB = rng.Random(Vector3d::Zero(), 1.2);
    const auto r = ComputeScaling(A.shape, XA, B.shape, XB, Raycast());
    ASSERT_EQ(r.status, ScalingStatus::kSolved);
    const auto rs = ComputeScaling(B.shape, XB, A.shape, XA, Raycast());
    ASSERT_EQ(rs.status, ScalingStatus::kSolved);
    EXPECT_LT(RelErr(rs.alpha, r.alpha), 1e-11);
    const Pose T = rng.Random(Vector3d(1e3, -1e3, 5e2), 1);
    const Pose XA2 = T * XA, XB2 = T * XB;
    const auto rt = ComputeScaling(A.shape, XA2, B.shape, XB2, Raycast());
    ASSERT_EQ(rt.status, ScalingStatus::kSolved);
    EXPECT_LT(RelErr(rt.alpha, r.alpha), 1e-10);
    EXPECT_LE(GaugeAt(A.shape, XA2, rt.p_W), rt.alpha * (1 + 1e-8));
    EXPECT_LE(GaugeAt(B.shape, XB2, rt.p_W), rt.alpha * (1 + 1e-8));
  });
}

// The normal is the gradient d alpha*/d r_B: central differences with two step
// sizes; samples where they disagree (a kink: non-unique normal) are skipped.
TEST(SupportRaycast, NormalIsTheGradient) {
  PoseSampler rng(51);
  int checked = 0, kinks = 0;
  double worst = 0;
  ForEachShapePair(8, [&](const NamedShape& A, const NamedShape& B, int) {
    const Pose XA = rng.Random(Vector3d::Zero(), 1), XB = rng.Random(Vector3d::Zero(), 1);
    const auto r = ComputeScaling(A.shape, XA, B.shape, XB, Raycast());
    ASSERT_EQ(r.status, ScalingStatus::kSolved);
    const double h = 1e-5 * std::max(1.0, (XB.translation() - XA.translation()).norm());
    const auto d = testing::CentralDifferencesTwoSteps<3>(AlphaAlongRB(A.shape, XA, B.shape, XB), h);
    const double scale = r.n_W.norm();
    if ((d.fd - d.fd2).norm() > 1e-6 * scale) {
      ++kinks;
      return;
    }
    ++checked;
    worst = std::max(worst, (r.n_W - d.fd).norm() / scale);
    EXPECT_LT((r.n_W - d.fd).norm(), 1e-6 * scale) << "n_W " << r.n_W.transpose() << "\nfd  " << d.fd.transpose();
  });
  RecordProperty("worst_relative_error", std::to_string(worst));
  EXPECT_GT(checked, 10 * kinks);
}

// Curved pairs converge to the true normal, not just a coarse portal normal:
// for two ellipsoids the gradient is checked against finite differences of all
// 12 pose coordinates at 1e-7.
TEST(SupportRaycast, CurvedPairGradientsAreAccurate) {
  const Shape A = Shape::Ellipsoid({0.3, 0.5, 0.2});
  const Shape B = testing::TestEllipsoidGeneral();
  PoseSampler rng(61);
  for (int t = 0; t < 20; ++t) {
    const Pose XA = rng.Random(Vector3d::Zero(), 1), XB = rng.Random(Vector3d::Zero(), 1);
    const auto r = ComputeScaling(A, XA, B, XB, Raycast());
    ASSERT_EQ(r.status, ScalingStatus::kSolved);
    const Eigen::Matrix<double, 12, 1> g = testing::StackedGradient(r);
    const auto fd = testing::CentralDifferences<12>(
        [&](int k, double s) {
          const auto [pa, pb] = testing::PerturbedPair(XA, XB, k, s);
          return ComputeScaling(A, pa, B, pb, Raycast(1e-14)).alpha;
        },
        1e-5);
    EXPECT_LT((g - fd).norm(), 1e-7 * g.norm()) << "analytic " << g.transpose() << "\nfd " << fd.transpose();
  }
}

// ------------------------------------------------------------ hard inputs

TEST(SupportRaycast, ThinFarAndOverlapping) {
  const Shape board = Shape::Box({0.9, 0.6, 0.02});
  const Shape sliver = Shape::Box({1.0, 1e-4, 1e-4});
  const auto shapes = AllTestShapes();
  PoseSampler rng(71);
  for (const auto& S : shapes) {
    SCOPED_TRACE(S.name);
    for (int t = 0; t < 20; ++t) {
      const Pose XA = rng.Random(Vector3d::Zero(), 0.5);
      const Vector3d u = rng.Gaussian3(1).normalized();
      for (double dist : {1e-3, 0.05, 0.5, 100.0}) {
        const Pose XB = Pose::FromPositionQuaternion(XA.translation() + dist * u, rng.Quaternion());
        for (const Shape* T : {&board, &sliver}) {
          const auto r = ComputeScaling(*T, XA, S.shape, XB, Raycast());
          ASSERT_NO_FATAL_FAILURE(ExpectCertified(*T, XA, S.shape, XB, r, 1e-9));
          const auto ri = ComputeScaling(S.shape, XB, *T, XA, Raycast());
          ASSERT_EQ(ri.status, ScalingStatus::kSolved);
          EXPECT_LT(RelErr(ri.alpha, r.alpha), 1e-10);
        }
      }
    }
  }
}

TEST(SupportRaycast, DegenerateInputsGiveFiniteResults) {
  ForEachShapePair([&](const NamedShape& A, const NamedShape& B) {
    // Origins 1e-12 m apart (not coincident), and exactly aligned axes.
    for (const Vector3d& z : {Vector3d(1e-12, 0, 0), Vector3d(0, 0, 2), Vector3d(0.3, 0.3, 0.3)}) {
      const auto r = ComputeScaling(A.shape, At(0, 0, 0), B.shape, At(z), Raycast());
      EXPECT_TRUE(std::isfinite(r.alpha) && r.p_W.allFinite() && r.n_W.allFinite() && r.grad_A.allFinite() &&
                  r.grad_B.allFinite());
      ASSERT_EQ(r.status, ScalingStatus::kSolved) << "z " << z.transpose();
      const auto ri = ComputeScaling(A.shape, At(0, 0, 0), B.shape, At(z), Ipm());
      if (ri.status == ScalingStatus::kSolved && z.norm() > 1e-6) {
        EXPECT_LT(RelErr(r.alpha, ri.alpha), 1e-8);
      }
      EXPECT_LT(std::abs(r.n_W.dot(z) - r.alpha), 1e-10 * r.alpha);
    }
  });
}

TEST(SupportRaycast, IterationLimitIsHonest) {
  PoseSampler rng(81);
  ForEachShapePair([&](const NamedShape& A, const NamedShape& B) {
    const Pose XA = rng.Random(Vector3d::Zero(), 1), XB = rng.Random(Vector3d::Zero(), 1);
    const auto ref = ComputeScaling(A.shape, XA, B.shape, XB, Raycast());
    ASSERT_EQ(ref.status, ScalingStatus::kSolved);
    for (int cap : {1, 2, 3, 5}) {
      ScalingSettings s = Raycast();
      s.max_iterations = cap;
      const auto r = ComputeScaling(A.shape, XA, B.shape, XB, s);
      EXPECT_TRUE(std::isfinite(r.alpha) && r.p_W.allFinite() && r.grad_A.allFinite() && r.grad_B.allFinite());
      EXPECT_LE(r.iterations, cap);
      if (r.status == ScalingStatus::kSolved) {
        EXPECT_LT(RelErr(r.alpha, ref.alpha), 1e-10) << A.name << " vs " << B.name << " cap " << cap;
      } else {
        EXPECT_EQ(r.status, ScalingStatus::kMaxIterations) << A.name << " vs " << B.name << " cap " << cap;
        // The MPR estimate is feasible: alpha >= alpha* (up to rounding).
        EXPECT_GE(r.alpha, ref.alpha * (1 - 1e-12));
      }
    }
  });
}

// ------------------------------------------------------------ vs the IPM

// Random poses of every ordered pair: alpha to 1e-8 relative, gradients to
// 1e-5 where alpha* is smooth (finite differences with two steps agree).
TEST(SupportRaycast, AgreesWithInteriorPoint) {
  PoseSampler rng(91);
  double worst_alpha = 0, worst_grad = 0;
  ForEachShapePair(20, [&](const NamedShape& A, const NamedShape& B, int t) {
    const Pose XA = rng.Random(Vector3d::Zero(), 1), XB = rng.Random(Vector3d::Zero(), 1);
    const auto ri = ComputeScaling(A.shape, XA, B.shape, XB, Ipm());
    if (ri.status != ScalingStatus::kSolved) GTEST_SKIP() << "interior-point method unavailable";
    const auto rr = ComputeScaling(A.shape, XA, B.shape, XB, Raycast());
    ASSERT_EQ(rr.status, ScalingStatus::kSolved);
    const double ea = RelErr(rr.alpha, ri.alpha);
    worst_alpha = std::max(worst_alpha, ea);
    EXPECT_LT(ea, 1e-8) << "raycast " << rr.alpha << " ipm " << ri.alpha;
    if (t % 4 != 0) return;
    // Smoothness test on alpha along r_B.
    const auto d = testing::CentralDifferencesTwoSteps<3>(AlphaAlongRB(A.shape, XA, B.shape, XB), 1e-5);
    if (!d.Smooth(1e-7 * rr.n_W.norm())) return;
    const Eigen::Matrix<double, 12, 1> gi = testing::StackedGradient(ri), gr = testing::StackedGradient(rr);
    const double eg = (gi - gr).norm() / gi.norm();
    worst_grad = std::max(worst_grad, eg);
    EXPECT_LT(eg, 1e-5) << "raycast " << gr.transpose() << "\nipm     " << gi.transpose();
  });
  if (IsSkipped()) return;
  RecordProperty("worst_alpha_rel_err", std::to_string(worst_alpha));
  RecordProperty("worst_grad_rel_err", std::to_string(worst_grad));
}

}  // namespace
}  // namespace tvcbf
