// The closed-form solvers (sphere / capsule / box pairs) against three
// independent references: the general ray cast (closed_form = false), the
// conic interior-point method, and FCL (the shapes scaled by alpha* (1 -+ eps)
// are separated / in contact) plus the support/gauge certificate of
// fcl_oracle.h. Every configuration class of the issue: separated, touching,
// deep overlap, parallel and perpendicular capsules, face-to-face boxes, huge
// aspect ratios, 1e3 m from the origin, scaled shapes.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "fcl_oracle.h"
#include "test_shapes.h"
#include "tvcbf/collision/scaling.h"

namespace tvcbf {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using testing::PoseSampler;

struct Named {
  std::string name;
  Shape shape;
};

std::vector<Named> Shapes() {
  return {
      {"sphere", Shape::Sphere(0.4)},
      {"small_sphere", Shape::Sphere(0.02)},
      {"capsule", Shape::Capsule(0.15, 0.7)},
      {"needle", Shape::Capsule(0.005, 2.0)},  // aspect ratio 400
      {"fat_capsule", Shape::Capsule(0.5, 0.1)},
      {"box", Shape::Box(Vector3d(0.5, 0.3, 0.7))},
      {"board", Shape::Box(Vector3d(0.9, 0.6, 0.02))},
      {"rod", Shape::Box(Vector3d(3.0, 0.01, 0.02))},  // aspect ratio 300
      {"cube", Shape::Box(Vector3d(0.4, 0.4, 0.4))},
  };
}

ScalingSettings General() {
  ScalingSettings s;
  s.closed_form = false;
  return s;
}

ScalingSettings Ipm() {
  ScalingSettings s;
  s.method = ScalingMethod::kInteriorPoint;
  return s;
}

// FCL's GJK misses contacts of very thin shapes (aspect ratio >= 50); those
// are checked against the two solvers and the certificate only.
bool FclReliable(const Shape& s) {
  if (s.type() == ShapeType::kCapsule) return s.length() < 50 * s.radius();
  if (s.type() == ShapeType::kBox) return s.half_size().maxCoeff() < 50 * s.half_size().minCoeff();
  return true;
}

struct Stats {
  int calls = 0, closed = 0;
};

// Compares one configuration. generic: the contact is a single point, so the
// rotational gradients are unique and must match; otherwise (parallel faces or
// edges) only alpha and the translational gradient are unique and the witness
// must be a point of both scaled shapes (a valid subgradient).
void Check(const Shape& A, const Pose& X_WA, double sA, const Shape& B, const Pose& X_WB, double sB, bool generic,
           Stats& stats) {
  ScalingResult cf;
  const Pose X_A(Vector3d::Zero(), X_WA.rotation());
  const Pose X_B(X_WB.translation() - X_WA.translation(), X_WB.rotation());
  const bool used = internal::SolveScalingClosedForm(A, X_A, sA, B, X_B, sB, cf);
  ++stats.calls;
  stats.closed += used;
  if (generic) {
    EXPECT_TRUE(used) << "closed form declined a generic configuration";
  }
  const ScalingResult r = ComputeScaling(A, X_WA, sA, B, X_WB, sB);
  const ScalingResult g = ComputeScaling(A, X_WA, sA, B, X_WB, sB, General());
  const ScalingResult ipm = ComputeScaling(A, X_WA, sA, B, X_WB, sB, Ipm());
  ASSERT_TRUE(r.ok());
  ASSERT_TRUE(g.ok());
  const double tol_a = 1e-9 * std::max(1.0, r.alpha);
  EXPECT_NEAR(r.alpha, g.alpha, tol_a);
  if (ipm.ok()) {
    EXPECT_NEAR(r.alpha, ipm.alpha, 1e-7 * std::max(1.0, r.alpha));
  }
  const double gscale = std::max(1.0, g.grad_A.norm());
  EXPECT_LE((r.grad_A.head<3>() - g.grad_A.head<3>()).norm(), 1e-7 * gscale);
  EXPECT_LE((r.grad_B.head<3>() - g.grad_B.head<3>()).norm(), 1e-7 * gscale);
  if (generic) {
    EXPECT_LE((r.grad_A - g.grad_A).norm(), 1e-7 * gscale) << r.grad_A.transpose() << " vs " << g.grad_A.transpose();
    EXPECT_LE((r.grad_B - g.grad_B).norm(), 1e-7 * gscale) << r.grad_B.transpose() << " vs " << g.grad_B.transpose();
  }
  // Witness in both scaled shapes and normal certifying alpha (fcl_oracle.h's
  // certificate evaluates Shape::Support and Shape::Gauge, not this code).
  const double gauge_A = A.Gauge(X_WA.rotation().transpose() * (r.p_W - X_WA.translation())) / sA;
  const double gauge_B = B.Gauge(X_WB.rotation().transpose() * (r.p_W - X_WB.translation())) / sB;
  EXPECT_LE(std::max(gauge_A, gauge_B), r.alpha * (1 + 1e-9));
  if (sA == 1 && sB == 1) {
    const auto bounds = fcl_oracle::CertifyScaling(A, X_WA, B, X_WB, r.n_W, r.p_W);
    EXPECT_GE(bounds.lower, r.alpha * (1 - 1e-9));
    // FCL: contact exactly at alpha* (relative 1e-6 either side).
    if (FclReliable(A) && FclReliable(B) && r.alpha > 1e-3) {
      EXPECT_TRUE(fcl_oracle::FclCollide(A, X_WA, B, X_WB, r.alpha * (1 + 1e-6)));
      EXPECT_FALSE(fcl_oracle::FclCollide(A, X_WA, B, X_WB, r.alpha * (1 - 1e-6)));
    }
  }
}

// B placed along direction u from A so that alpha* = target (alpha* is
// homogeneous of degree 1 in r_B - r_A).
Pose PlaceAt(const Shape& A, const Pose& X_WA, const Shape& B, const Matrix3d& R_B, const Vector3d& u, double target) {
  Pose X_WB(X_WA.translation() + u, R_B);
  const ScalingResult r = ComputeScaling(A, X_WA, B, X_WB, General());
  X_WB.translation() = X_WA.translation() + (target / r.alpha) * u;
  return X_WB;
}

TEST(ClosedForm, RandomConfigurationsEveryPairAndRegime) {
  const auto shapes = Shapes();
  PoseSampler rng(7);
  Stats stats;
  for (const auto& A : shapes) {
    for (const auto& B : shapes) {
      SCOPED_TRACE(A.name + " vs " + B.name);
      for (double target : {0.05, 0.3, 0.7, 0.999999, 1.0, 1.000001, 1.3, 2.5, 40.0}) {
        for (int t = 0; t < 6; ++t) {
          const Vector3d centre = t < 4 ? Vector3d::Zero() : Vector3d(1e3, -7e2, 5e2);
          const Pose X_WA = rng.Random(centre, 0.5);
          const Matrix3d R_B = rng.Random(Vector3d::Zero(), 1).rotation();
          const Vector3d u = rng.Gaussian3(1).normalized();
          const Pose X_WB = PlaceAt(A.shape, X_WA, B.shape, R_B, u, target);
          SCOPED_TRACE("target " + std::to_string(target) + " trial " + std::to_string(t));
          Check(A.shape, X_WA, 1, B.shape, X_WB, 1, true, stats);
          if (::testing::Test::HasFatalFailure()) return;
        }
      }
    }
  }
  EXPECT_EQ(stats.closed, stats.calls);
}

TEST(ClosedForm, ScaledShapesMatchTheScaledProblem) {
  const auto shapes = Shapes();
  PoseSampler rng(11);
  Stats stats;
  for (const auto& A : shapes) {
    for (const auto& B : shapes) {
      SCOPED_TRACE(A.name + " vs " + B.name);
      for (int t = 0; t < 8; ++t) {
        const Pose X_WA = rng.Random(Vector3d::Zero(), 0.5);
        const Pose X_WB = rng.Random(Vector3d::Zero(), 1.0);
        const double sA = rng.Uniform(0.5, 2.0), sB = rng.Uniform(1.0, 3.0);
        Check(A.shape, X_WA, sA, B.shape, X_WB, sB, true, stats);
        if (::testing::Test::HasFatalFailure()) return;
      }
    }
  }
}

TEST(ClosedForm, ParallelAndPerpendicularCapsules) {
  const Shape A = Shape::Capsule(0.1, 0.8), B = Shape::Capsule(0.2, 0.5);
  PoseSampler rng(3);
  Stats generic, degenerate;
  for (int t = 0; t < 60; ++t) {
    const Matrix3d R = rng.Random(Vector3d::Zero(), 1).rotation();
    const Pose X_WA(rng.Gaussian3(0.3), R);
    // Perpendicular: B's axis along R's y axis (single contact point).
    const Matrix3d R_perp = R * Eigen::AngleAxisd(M_PI / 2, Vector3d::UnitZ()).toRotationMatrix();
    for (double target : {0.4, 1.0, 1.8}) {
      const Vector3d u = rng.Gaussian3(1).normalized();
      Check(A, X_WA, 1, B, PlaceAt(A, X_WA, B, R_perp, u, target), 1, true, generic);
      // Parallel, side by side (offset perpendicular to the axis, axial offset
      // within the overlap): the contact is a segment.
      const Vector3d side = (R.col(1) * std::cos(t) + R.col(2) * std::sin(t)) + 0.1 * R.col(0);
      Check(A, X_WA, 1, B, PlaceAt(A, X_WA, B, R, side.normalized(), target), 1, false, degenerate);
      // Parallel, end to end along the axis: a single point, closed form.
      Check(A, X_WA, 1, B, PlaceAt(A, X_WA, B, R, R.col(0), target), 1, true, generic);
      if (::testing::Test::HasFatalFailure()) return;
    }
  }
  EXPECT_EQ(generic.closed, generic.calls);
  // Side-by-side parallel capsules are solved in closed form too (the minimum-
  // norm witness is on the contact segment).
  EXPECT_EQ(degenerate.closed, degenerate.calls);
}

TEST(ClosedForm, FaceToFaceBoxes) {
  const Shape A = Shape::Box(Vector3d(0.5, 0.3, 0.7)), B = Shape::Box(Vector3d(0.4, 0.4, 0.2));
  PoseSampler rng(5);
  Stats stats;
  for (int t = 0; t < 80; ++t) {
    const Matrix3d R = rng.Random(Vector3d::Zero(), 1).rotation();
    const Pose X_WA(rng.Gaussian3(0.3), R);
    // Same orientation, or turned about one shared face normal.
    const Matrix3d R_B = t % 2 ? R : R * Eigen::AngleAxisd(0.3 * t, Vector3d::Unit(t % 3)).toRotationMatrix();
    const Vector3d u = (R.col(t % 3) + 0.05 * rng.Gaussian3(1)).normalized();
    for (double target : {0.5, 1.0, 2.0}) {
      Check(A, X_WA, 1, B, PlaceAt(A, X_WA, B, R_B, u, target), 1, false, stats);
      if (::testing::Test::HasFatalFailure()) return;
    }
  }
  // Reported, not required: face-to-face contacts whose minimum-norm witness
  // leaves a face go to the ray cast.
  RecordProperty("closed_form_fraction", std::to_string(double(stats.closed) / stats.calls));
  EXPECT_GT(stats.closed, stats.calls / 2);
}

TEST(ClosedForm, DeclinesOtherTypesAndLeavesTheResultAlone) {
  ScalingResult r;
  r.alpha = -7;
  const Pose X_A, X_B(Vector3d(1, 0, 0), Matrix3d::Identity());
  EXPECT_FALSE(internal::SolveScalingClosedForm(Shape::Cylinder(0.2, 0.5), X_A, 1, Shape::Sphere(0.3), X_B, 1, r));
  EXPECT_FALSE(internal::SolveScalingClosedForm(Shape::Sphere(0.3), X_A, 1, testing::TestPolytope(), X_B, 1, r));
  EXPECT_EQ(r.alpha, -7);
  // Coincident origins are ComputeScaling's case, not the closed form's.
  EXPECT_FALSE(internal::SolveScalingClosedForm(Shape::Sphere(0.3), X_A, 1, Shape::Sphere(0.3), X_A, 1, r));
}

}  // namespace
}  // namespace tvcbf
