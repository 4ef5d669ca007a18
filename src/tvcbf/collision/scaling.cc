#include "tvcbf/collision/scaling.h"

#include <cmath>

namespace tvcbf {

std::string_view ScalingStatusName(ScalingStatus status) { return EnumName(status); }

std::string_view ScalingMethodName(ScalingMethod method) { return EnumName(method); }

void FillScalingGradients(const Pose& X_WA, const Pose& X_WB, ScalingResult& r) {
  const Eigen::Vector3d& n = r.n_W;
  r.grad_A.head<3>() = -n;
  r.grad_A.tail<3>() = n.cross(r.p_W - X_WA.translation());
  r.grad_B.head<3>() = n;
  r.grad_B.tail<3>() = -n.cross(r.p_W - X_WB.translation());
}

ScalingResult ComputeScaling(const Shape& A, const Pose& X_WA, const Shape& B, const Pose& X_WB,
                             const ScalingSettings& settings) {
  return ComputeScaling(A, X_WA, 1.0, B, X_WB, 1.0, settings);
}

ScalingResult ComputeScaling(const Shape& A, const Pose& X_WA, double sA, const Shape& B, const Pose& X_WB,
                             double sB, const ScalingSettings& settings) {
  ScalingResult r;
  // A finite sum proves every pose entry finite (the common case, one test);
  // otherwise the entries are checked one by one (a sum of huge finite
  // values can overflow).
  const double pose_sum =
      X_WA.translation().sum() + X_WA.rotation().sum() + X_WB.translation().sum() + X_WB.rotation().sum();
  const bool poses_finite = std::isfinite(pose_sum) || (X_WA.translation().allFinite() && X_WA.rotation().allFinite() &&
                                                        X_WB.translation().allFinite() && X_WB.rotation().allFinite());
  if (!poses_finite || !std::isfinite(sA) || !(sA > 0) || !std::isfinite(sB) || !(sB > 0)) {
    r.status = ScalingStatus::kInvalidInput;
    return r;
  }
  const double scale = std::max(sA * A.bounding_radius(), sB * B.bounding_radius());
  if ((X_WB.translation() - X_WA.translation()).norm() <= 1e-15 * scale) {
    // Coincident origins: alpha* = 0, not differentiable there.
    r.status = ScalingStatus::kSolved;
    r.alpha = 0;
    r.p_W = X_WA.translation();
    return r;
  }
  // The closed form works on r_B - r_A directly; the general solvers relative
  // to r_A (coordinates far from the origin lose no precision).
  if (settings.method == ScalingMethod::kSupportRaycast && settings.closed_form &&
      internal::SolveScalingClosedForm(A, X_WA, sA, B, X_WB, sB, r)) {
    // solved in closed form
  } else {
    const Pose X_A(Eigen::Vector3d::Zero(), X_WA.rotation());
    const Pose X_B(X_WB.translation() - X_WA.translation(), X_WB.rotation());
    if (settings.method == ScalingMethod::kSupportRaycast) {
      internal::SolveScalingSupportRaycast(A, X_A, sA, B, X_B, sB, settings, r);
      if (r.status != ScalingStatus::kSolved && settings.fallback_to_interior_point) {
        const int raycast_iterations = r.iterations;
        r = ScalingResult{};
        internal::SolveScalingInteriorPoint(A, X_A, sA, B, X_B, sB, settings, r);
        r.iterations += raycast_iterations;
      }
    } else {
      internal::SolveScalingInteriorPoint(A, X_A, sA, B, X_B, sB, settings, r);
    }
  }
  r.p_W += X_WA.translation();
  if (settings.compute_gradients) FillScalingGradients(X_WA, X_WB, r);
  // The gradients can overflow on their own (p* - r_A near the largest double).
  // One sum tests every output in the common case, as for the inputs.
  const double sum = r.alpha + r.p_W.sum() + r.n_W.sum() + r.grad_A.sum() + r.grad_B.sum();
  if (!std::isfinite(sum) && !(std::isfinite(r.alpha) && r.p_W.allFinite() && r.n_W.allFinite() &&
                               r.grad_A.allFinite() && r.grad_B.allFinite())) {
    r.status = ScalingStatus::kNumericalError;
    r.alpha = 0;
    r.p_W = X_WA.translation();
    r.n_W.setZero();
    r.grad_A.setZero();
    r.grad_B.setZero();
    return r;
  }
  return r;
}

}  // namespace tvcbf
