// collision_query: the minimum scaling factor alpha* between two convex
// primitives and its pose gradients, with both methods; then two spheres
// against the closed form alpha* = |d| / (R1 + R2).
// The Python twin is examples/python/collision_query.py (same output).

#include <cmath>
#include <cstdio>

#include "tvcbf/collision/scaling.h"

namespace {

void PrintVec(const char* label, const Eigen::VectorXd& v) {
  std::printf("  %-7s [", label);
  for (int i = 0; i < v.size(); ++i) std::printf("%s%.6f", i ? ", " : "", v[i]);
  std::printf("]\n");
}

}  // namespace

int main() {
  using namespace tvcbf;
  // A robot link (capsule) below a board (thin box), as in README.md.
  const Shape link = Shape::Capsule(0.09, 0.15);
  const Shape board = Shape::Box({0.9, 0.6, 0.02});
  const Pose X_WL = Pose::FromPositionQuaternion({0, 0, 0.5}, {1, 0, 0, 0});
  const Pose X_WB = Pose::FromPositionQuaternion({0.2, 0.1, 1.2}, {0.9659258262890683, 0.0, 0.25881904510252074, 0.0});

  for (const ScalingMethod method : {ScalingMethod::kSupportRaycast, ScalingMethod::kInteriorPoint}) {
    ScalingSettings settings;
    settings.method = method;
    const ScalingResult r = ComputeScaling(link, X_WL, board, X_WB, settings);
    std::printf("capsule vs box (%s): status %s, alpha %.6f\n", ScalingMethodName(method).data(),
                ScalingStatusName(r.status).data(), r.alpha);
    PrintVec("p_W", r.p_W);
    PrintVec("grad_A", r.grad_A);
    PrintVec("grad_B", r.grad_B);
  }

  // Two spheres: alpha* = |d| / (R1 + R2), d alpha*/d r_B = d / (|d| (R1 + R2)).
  const double R1 = 0.5, R2 = 1.5;
  const Pose X1(Eigen::Vector3d(0, 0, 0), Eigen::Matrix3d::Identity());
  const Pose X2(Eigen::Vector3d(3, 4, 0), Eigen::Matrix3d::Identity());
  const ScalingResult s = ComputeScaling(Shape::Sphere(R1), X1, Shape::Sphere(R2), X2);
  const double closed = (X2.translation() - X1.translation()).norm() / (R1 + R2);
  std::printf("sphere vs sphere: alpha %.6f, closed form %.6f, %s\n", s.alpha, closed,
              s.alpha > 1 ? "separated" : "touching or overlapping");
  PrintVec("n_W", s.n_W);
  return s.ok() && std::abs(s.alpha - closed) < 1e-9 ? 0 : 1;
}
