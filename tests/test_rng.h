#pragma once
// A seeded random source for the randomised tests: uniform, normal and
// integer draws, random vectors, unit directions and rotations.
#include <random>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace tvcbf::testing {

struct Rng {
  std::mt19937 gen;
  explicit Rng(unsigned seed) : gen(seed) {}
  double U(double a, double b) { return std::uniform_real_distribution<double>(a, b)(gen); }
  double N() { return std::normal_distribution<double>(0.0, 1.0)(gen); }
  int I(int a, int b) { return std::uniform_int_distribution<int>(a, b)(gen); }
  /// s times a standard normal 3-vector.
  Eigen::Vector3d Vec(double s = 1.0) { return s * Eigen::Vector3d(N(), N(), N()); }
  Eigen::Vector3d Dir() { return Vec(1.0).normalized(); }
  /// A uniformly random rotation (normalised Gaussian quaternion).
  Eigen::Matrix3d Rot() {
    Eigen::Quaterniond q(N(), N(), N(), N());
    q.normalize();
    return q.toRotationMatrix();
  }
};

/// How many random scenes a heavy randomised test runs: all n in a normal
/// build, the first half (the same seeds, at least 1) under AddressSanitizer,
/// where these tests are the slowest of the suite (SafetyFilterCull.* up to
/// 44 s each). Every scene is checked by the release build's run.
inline int ScenesFor(int n) {
#if defined(__SANITIZE_ADDRESS__)
  return n > 1 ? (n + 1) / 2 : n;
#else
  return n;
#endif
}

}  // namespace tvcbf::testing
