#pragma once
// Loops and finite differences shared by the scaling, ray-cast and barrier
// tests: every ordered pair of the test shapes (tests/test_shapes.h) under a
// trace naming the pair, central differences with kink detection, and the
// 12 pose coordinates of a pair.

#include <utility>

#include <Eigen/Core>
#include <gtest/gtest.h>

#include "test_shapes.h"
#include "tvcbf/geometry/pose.h"

namespace tvcbf::testing {

// True once the running test has failed fatally or been skipped: a loop
// helper stops then, as a plain loop in the test body would have returned.
inline bool TestStopped() { return ::testing::Test::HasFatalFailure() || ::testing::Test::IsSkipped(); }

// body(A, B) for every ordered pair of AllTestShapes(), under a SCOPED_TRACE
// "A vs B"; stops at the first fatal failure or skip in body.
template <class Body>
void ForEachShapePair(Body&& body) {
  const auto shapes = AllTestShapes();
  for (const auto& A : shapes) {
    for (const auto& B : shapes) {
      SCOPED_TRACE(A.name + " vs " + B.name);
      body(A, B);
      if (TestStopped()) return;
    }
  }
}

// The same with `trials` trials per pair: body(A, B, t), t = 0..trials-1.
template <class Body>
void ForEachShapePair(int trials, Body&& body) {
  ForEachShapePair([&](const NamedShape& A, const NamedShape& B) {
    for (int t = 0; t < trials; ++t) {
      body(A, B, t);
      if (TestStopped()) return;
    }
  });
}

// Central difference (f(h) - f(-h)) / (2 h) of a scalar function.
template <class F>
double CentralDifference(F&& f, double h) {
  return (f(h) - f(-h)) / (2 * h);
}

// Central differences, k = 0..N-1, of a function f(k, s) whose coordinate k
// is displaced by s.
template <int N, class F>
Eigen::Matrix<double, N, 1> CentralDifferences(F&& f, double h) {
  Eigen::Matrix<double, N, 1> fd;
  for (int k = 0; k < N; ++k) fd[k] = CentralDifference([&](double s) { return f(k, s); }, h);
  return fd;
}

// Central differences at steps h and 2h. Where they disagree by more than
// kink_tol (absolute, per coordinate) the function has a kink nearby (e.g. a
// non-unique contact normal) and the sample is not smooth.
template <int N>
struct TwoStepDifferences {
  Eigen::Matrix<double, N, 1> fd, fd2;
  bool Smooth(double kink_tol) const { return ((fd - fd2).cwiseAbs().array() < kink_tol).all(); }
};

template <int N, class F>
TwoStepDifferences<N> CentralDifferencesTwoSteps(F&& f, double h) {
  return {CentralDifferences<N>(f, h), CentralDifferences<N>(f, 2 * h)};
}

// The pair (XA, XB) with pose coordinate k of 12 displaced by s: k < 6 A's
// twist coordinate k, else B's coordinate k - 6 (Pose::Perturbed).
inline std::pair<Pose, Pose> PerturbedPair(const Pose& XA, const Pose& XB, int k, double s) {
  Vector6d d = Vector6d::Zero();
  d[k % 6] = s;
  return k < 6 ? std::pair{XA.Perturbed(d), XB} : std::pair{XA, XB.Perturbed(d)};
}

// X translated by s along world axis i.
inline Pose Translated(const Pose& X, int i, double s) {
  Pose Y = X;
  Y.translation()[i] += s;
  return Y;
}

// [grad_A; grad_B] of a result with the two 6-vector pose gradients.
template <class Result>
Eigen::Matrix<double, 12, 1> StackedGradient(const Result& r) {
  Eigen::Matrix<double, 12, 1> g;
  g << r.grad_A, r.grad_B;
  return g;
}

}  // namespace tvcbf::testing
