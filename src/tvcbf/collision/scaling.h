#pragma once
// Minimum uniform scaling factor alpha* between two convex primitives and its
// exact derivatives with respect to both poses (paper eq. differentiable_collision).
//
//   alpha* = min alpha  s.t.  p in r_A + alpha R_A A,  p in r_B + alpha R_B B,
//
// each shape scaled about its own body origin. alpha* > 1: separated;
// alpha* <= 1: touching or overlapping. Equivalently alpha* is the gauge of the
// Minkowski difference R_A A - R_B B evaluated at r_B - r_A.
//
// Derivatives (envelope theorem at the solution): with n the optimal
// separating normal scaled so that d alpha*/d r_B = n,
//   grad_A = [-n;  n x (p* - r_A)]   grad_B = [n; -n x (p* - r_B)]
// in the world-frame convention [d/dp, d/dtheta] with R <- exp([dtheta]x) R.
// They are exact wherever alpha* is differentiable (n unique). At coincident
// origins (alpha* = 0) alpha* is not differentiable and both gradients are 0.

#include <cstdint>
#include <string_view>

#include "tvcbf/geometry/pose.h"
#include "tvcbf/geometry/shape.h"
#include "tvcbf/common/enum_names.h"

namespace tvcbf {

enum class ScalingStatus : std::uint8_t {
  kSolved,          ///< converged to the requested tolerance
  kMaxIterations,   ///< iteration limit hit; alpha is the last iterate (ray cast: an upper bound on alpha*)
  kNumericalError,  ///< loss of definiteness or non-finite iterate; alpha is the last good iterate
  kInvalidInput,    ///< non-finite pose; alpha is reported as 0 (treated as collision)
};
std::string_view ScalingStatusName(ScalingStatus status);

inline constexpr EnumNames<ScalingStatus, 4> kScalingStatusNames{{{ScalingStatus::kSolved, "solved"}, {ScalingStatus::kMaxIterations, "max_iterations"}, {ScalingStatus::kNumericalError, "numerical_error"}, {ScalingStatus::kInvalidInput, "invalid_input"}}};
constexpr const auto& NamesOf(ScalingStatus) { return kScalingStatusNames; }

enum class ScalingMethod : std::uint8_t {
  kInteriorPoint,   ///< primal-dual conic IPM (reference method)
  kSupportRaycast,  ///< ray cast on the support-mapped Minkowski difference (fast method)
};
std::string_view ScalingMethodName(ScalingMethod method);

inline constexpr EnumNames<ScalingMethod, 2> kScalingMethodNames{{{ScalingMethod::kInteriorPoint, "interior_point"}, {ScalingMethod::kSupportRaycast, "support_raycast"}}};
constexpr const auto& NamesOf(ScalingMethod) { return kScalingMethodNames; }

struct ScalingSettings {
  /// Stopping tolerance: relative duality gap (IPM) or relative bracket
  /// width (ray cast) on alpha*. alpha* is then accurate to about this
  /// relative error; the gradients, which depend on the contact normal and
  /// witness point, to about its square root.
  double tolerance = 1e-12;
  /// Iteration cap (IPM iterations or ray-cast refinements).
  int max_iterations = 60;
  /// The ray cast is the default (fast); the interior-point method is the
  /// reference.
  ScalingMethod method = ScalingMethod::kSupportRaycast;
  /// With the ray cast: if it does not report kSolved, solve again with the
  /// interior-point method and return that result (iterations add up).
  bool fallback_to_interior_point = true;
  /// With the ray cast: pairs of spheres, capsules and boxes (any order) are
  /// solved in closed form (closed_form.cc: the exit of a ray from a rounded
  /// zonotope, accepted only when its primal and dual bounds agree to 1e-10);
  /// the ray cast runs for the other pairs and whenever the closed form
  /// declines. false: always the ray cast (the reference for tests).
  bool closed_form = true;
  bool compute_gradients = true;
};

struct ScalingResult {
  ScalingStatus status = ScalingStatus::kInvalidInput;
  double alpha = 0;                                  ///< alpha*
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();     ///< witness point p* (world)
  Eigen::Vector3d n_W = Eigen::Vector3d::Zero();     ///< d alpha*/d r_B (world, 1/m)
  Vector6d grad_A = Vector6d::Zero();                ///< d alpha*/d pose_A
  Vector6d grad_B = Vector6d::Zero();                ///< d alpha*/d pose_B
  int iterations = 0;
  bool ok() const { return status == ScalingStatus::kSolved; }
};

/// Solves the minimum-scaling problem for the ordered pair (A, B). Never
/// throws; allocates no heap memory.
ScalingResult ComputeScaling(const Shape& A, const Pose& X_WA, const Shape& B, const Pose& X_WB,
                             const ScalingSettings& settings = {});

/// The same problem with A replaced by scale_A * A and B by scale_B * B, each
/// shape scaled about its own origin (for example an obstacle inflated by the
/// actuation-aware factor s_a). Gradients are those of the scaled problem with
/// the scales held fixed. A non-finite or non-positive scale gives
/// kInvalidInput.
ScalingResult ComputeScaling(const Shape& A, const Pose& X_WA, double scale_A, const Shape& B, const Pose& X_WB,
                             double scale_B, const ScalingSettings& settings = {});

/// Fills result.grad_A / grad_B from result.alpha, p_W and n_W (envelope theorem).
void FillScalingGradients(const Pose& X_WA, const Pose& X_WB, ScalingResult& result);

namespace internal {
// The two solvers; both fill status, alpha, p_W, n_W and iterations only.
// Positions are passed relative to a common origin chosen by the caller.
// scale_A, scale_B > 0 multiply the shapes about their origins.
void SolveScalingInteriorPoint(const Shape& A, const Pose& X_WA, double scale_A, const Shape& B, const Pose& X_WB,
                               double scale_B, const ScalingSettings& settings, ScalingResult& result);
void SolveScalingSupportRaycast(const Shape& A, const Pose& X_WA, double scale_A, const Shape& B, const Pose& X_WB,
                                double scale_B, const ScalingSettings& settings, ScalingResult& result);
// Closed form for sphere / capsule / box pairs: returns false (result
// untouched) for other types or when its certificate fails.
bool SolveScalingClosedForm(const Shape& A, const Pose& X_WA, double scale_A, const Shape& B, const Pose& X_WB,
                            double scale_B, ScalingResult& result);
}  // namespace internal

}  // namespace tvcbf
