#pragma once
// Time-varying barrier for one robot primitive x obstacle primitive pair
// (paper sections sec:method-tvcbf, sec:measurement_noise, sec:method-actuation):
//
//   h = alpha*(robot primitive, obstacle primitive scaled by s_a at psi_D) - beta
//
// with
//   s_a   = max(1, b a_v),  a_v = (v_o - v_r)^T (p_r - p_o) / |p_r - p_o|
//           (actuation-aware inflation about the obstacle's own origin; off when b = 0),
//   psi_D = (p_D, R_mean), p_D = mu_p + k d / sqrt(d^T Sigma_p^-1 d)
//           (noise-aware "most dangerous" pose on the k-Mahalanobis ellipsoid; off
//           when k = 0). d is the unit direction that DECREASES h, i.e. moves the
//           obstacle towards the robot: d = -grad_{p_o} h / |grad_{p_o} h| at the mean
//           (the paper leaves the sign implicit; this is the choice that makes
//           Theorem 1's bound meaningful).
//   Pose modes (DangerMode::kPose, kPoseExact): psi_D = (mu_p + delta_p,
//           exp([delta_theta]x) R_mean), the worst pose on the k-ellipsoid of the
//           joint 6-D distribution of the pose error [dp; dtheta] (covariance
//           Sigma = [[Sigma_p, Sigma_ptheta], [Sigma_ptheta^T, Sigma_theta]]):
//           delta = -k Sigma g / sqrt(g^T Sigma g), g = grad_B (the 6-D
//           [d/dp, d/dtheta] gradient of h w.r.t. the obstacle pose) at the mean.
//           delta minimises the linearised h on the ellipsoid
//           {delta : delta^T Sigma^+ delta <= k^2, delta in range(Sigma)}; no inverse
//           is formed, so a singular Sigma (e.g. zero orientation covariance) is
//           fine. With zero orientation covariance it is the position-only
//           linearised minimiser -k Sigma_p g_p / sqrt(g_p^T Sigma_p g_p), which
//           equals eq:p_danger when g_p is an eigenvector of Sigma_p (e.g. an
//           isotropic Sigma_p) and otherwise lowers the linearised h by more
//           (Cauchy-Schwarz); kPoseExact refines it like kExact.
//
// The TVCBF constraint (eq:tvcbf-constraint) for the pair is
//   (dh/dx) xdot + dh/dt >= -gamma h,
// with dh/dx = grad_A^T J for the primitive's world-aligned Jacobian J (twist
// [v; w] = J u) and dh/dt = grad_B . [v_o; w_o] (analytic), a finite difference
// over the estimator's prediction, or 0 (static, time-invariant CBF).
// Far-field options (docs/spinning.md): the filter may replace gamma h by an
// extended class-K function kappa(h) (ClassKMode, ClassK) and scale the
// rotational part of the analytic dh/dt (RotationMode::kClearance); both are
// today's at and below h = 0.

#include <cstdint>

#include "tvcbf/collision/scaling.h"
#include "tvcbf/common/enum_names.h"

namespace tvcbf {

/// Barrier parameters (paper: gamma = 1, beta = 1.03 in all experiments).
struct BarrierParams {
  double gamma = 1.0;  ///< class-K gain in dh/dt >= -gamma h
  double beta = 1.03;  ///< offset: h = alpha* - beta
  double k = 0.0;      ///< Mahalanobis radius of psi_D; 0 disables the noise-aware pose
  double b = 0.0;      ///< inflation gain of s_a = max(1, b a_v); 0 disables inflation
  double gamma2 = 1.0; ///< ClassKMode::kQuadratic: kappa(h) = gamma h + gamma2 h^2 for h >= 0 (unused otherwise)
};
/// Throws std::invalid_argument naming the field and value if a parameter is
/// out of range (gamma > 0, beta > 0, k >= 0, b >= 0, gamma2 >= 0, all finite).
void Validate(const BarrierParams& params, const char* where = "barrier");

enum class DhDtMode : std::uint8_t {
  kAnalytic,          ///< grad_B . [v_o; w_o] from the estimated twist
  kFiniteDifference,  ///< (h(psi(t + dt)) - h(psi(t))) / dt over the estimator's prediction
  kStatic,            ///< dh/dt = 0 (time-invariant CBF)
};

inline constexpr EnumNames<DhDtMode, 3> kDhDtModeNames{{{DhDtMode::kAnalytic, "analytic"}, {DhDtMode::kFiniteDifference, "finite_difference"}, {DhDtMode::kStatic, "static"}}};
constexpr const auto& NamesOf(DhDtMode) { return kDhDtModeNames; }

/// Where the actuation-aware inflation s_a enters the constraint.
enum class InflationMode : std::uint8_t {
  /// The paper's wording (sec:method-actuation: "on the right-hand side of the
  /// TVCBFQP constraint ... we use alpha*(x, psi_B(s_a)) - beta"): the
  /// constraint's gradient and dh/dt come from the uninflated obstacle at
  /// psi_D, and the inflated barrier replaces h in -gamma h only.
  kRightHandSide,
  /// Every term (h, its gradients, dh/dt) from the inflated obstacle.
  kWholeConstraint,
};

inline constexpr EnumNames<InflationMode, 2> kInflationModeNames{{{InflationMode::kRightHandSide, "right_hand_side"}, {InflationMode::kWholeConstraint, "whole_constraint"}}};
constexpr const auto& NamesOf(InflationMode) { return kInflationModeNames; }

enum class DangerMode : std::uint8_t {
  kPaper,  ///< eq:p_danger along the descent direction of h (position only)
  kExact,  ///< iterative minimisation of h over the k-ellipsoid (Theorem 1), started from kPaper
  /// The linearised worst pose on the k-ellipsoid of the 6-D pose error
  /// [dp; dtheta] (position and orientation; top of this file, DangerPoseOffset).
  kPose,
  /// kPose refined by minimising h over the 6-D k-ellipsoid (backtracking
  /// along the linearised minimisers, accepting only decreases of h; every
  /// iterate stays in the ellipsoid), started from the better (lower h) of
  /// kPose's pose and the mean, so its h is <= both. kPose is first order:
  /// with a large rotational uncertainty (tens of degrees) its pose can have
  /// a higher h than the mean; kPoseExact cannot.
  kPoseExact,
};

inline constexpr EnumNames<DangerMode, 4> kDangerModeNames{{{DangerMode::kPaper, "paper"}, {DangerMode::kExact, "exact"}, {DangerMode::kPose, "pose"}, {DangerMode::kPoseExact, "pose_exact"}}};
constexpr const auto& NamesOf(DangerMode) { return kDangerModeNames; }
/// True for the modes that use the orientation covariance (kPose, kPoseExact).
constexpr bool IsPoseDangerMode(DangerMode m) { return m == DangerMode::kPose || m == DangerMode::kPoseExact; }

/// The extended class-K function kappa of the row dh/dt >= -kappa(h) (far-field
/// shaping, docs/spinning.md). Every mode is gamma h for h <= 0 and has slope
/// gamma at h = 0, so the row at h = 0 and the safe set {h >= 0} are today's;
/// for h > 0 kappa(h) >= gamma h (faster than linear far from the boundary):
enum class ClassKMode : std::uint8_t {
  kLinear,     ///< kappa(h) = gamma h (the paper's)
  kQuadratic,  ///< kappa(h) = gamma h + gamma2 h^2 for h >= 0
  /// kappa(h) = gamma alpha ln(alpha / beta), alpha = h + beta, for h >= 0:
  /// the row of the log barrier ln(alpha* / beta) (gain gamma) multiplied by alpha* > 0.
  kLog,
};

inline constexpr EnumNames<ClassKMode, 3> kClassKModeNames{{{ClassKMode::kLinear, "linear"}, {ClassKMode::kQuadratic, "quadratic"}, {ClassKMode::kLog, "log"}}};
constexpr const auto& NamesOf(ClassKMode) { return kClassKModeNames; }

/// kappa(h) of `mode` with params.gamma, params.beta, params.gamma2 (above).
/// Increasing, convex, C^1; finite for finite h (h = +inf gives +inf).
double ClassK(ClassKMode mode, const BarrierParams& params, double h);
/// d kappa / dh (the slope; gamma for h <= 0).
double ClassKSlope(ClassKMode mode, const BarrierParams& params, double h);
/// min over alpha >= alpha_lb of kappa(alpha - beta) - c alpha (c >= 0): the
/// culling bound of the alpha-proportional rotational terms (safety_filter.h).
/// -inf when unbounded below (kLinear with c > gamma).
double ClassKMinusLinearMin(ClassKMode mode, const BarrierParams& params, double alpha_lb, double c);

/// How the obstacle's rotation enters the analytic dh/dt.
enum class RotationMode : std::uint8_t {
  /// grad_theta alpha* . w_o (the derivative of alpha*). It grows with alpha*
  /// (the witness point of the scaled obstacle is alpha* s b*), so a spinning
  /// elongated obstacle demands robot speed proportional to its distance.
  kFull,
  /// grad_theta alpha* . w_o times min(1, beta / alpha_l): what the rotation
  /// does to the unscaled obstacle's surface (its speed |w x s b*|, not
  /// |w x alpha s b*|), identical for alpha_l <= beta (at and inside h = 0).
  /// Bounded by |n| s tau_B |w_o| beta at every distance. The dropped part is
  /// at most |n| s tau_B |w_o| h, so the row still implies
  /// dh/dt >= -(gamma + |n| s tau_B |w_o|) h: a CBF condition with a larger gain.
  kClearance,
};

inline constexpr EnumNames<RotationMode, 2> kRotationModeNames{{{RotationMode::kFull, "full"}, {RotationMode::kClearance, "clearance"}}};
constexpr const auto& NamesOf(RotationMode) { return kRotationModeNames; }

/// The obstacle as the estimator sees it at the current time.
struct ObstacleState {
  Pose X_WO;                                          ///< mean pose
  Eigen::Vector3d v_WO = Eigen::Vector3d::Zero();     ///< linear velocity of the origin
  Eigen::Vector3d w_WO = Eigen::Vector3d::Zero();     ///< angular velocity (world)
  Eigen::Matrix3d Sigma_p = Eigen::Matrix3d::Zero();  ///< position covariance (used when k > 0)
  /// Covariance (rad^2) of the orientation error dtheta: a world-frame small
  /// rotation about the obstacle's origin, R_true = exp([dtheta]x) R_WO (the
  /// library's pose convention, PoseEstimate::pose_covariance). Used only by
  /// the pose danger modes (kPose, kPoseExact) when k > 0; zero by default.
  Eigen::Matrix3d Sigma_theta = Eigen::Matrix3d::Zero();
  /// Cross covariance E[dp dtheta^T] (m rad) of the position error dp (of the
  /// origin, world frame) and dtheta. Pose danger modes only; zero by default.
  Eigen::Matrix3d Sigma_ptheta = Eigen::Matrix3d::Zero();
  /// Predicted mean pose at t + fd_dt (used by kFiniteDifference only).
  Pose X_WO_next;
  double fd_dt = 0;
};

/// The robot primitive's pose and velocity.
struct PrimitiveState {
  Pose X_WR;
  Eigen::Vector3d v_WR = Eigen::Vector3d::Zero();  ///< velocity of the primitive's origin (for a_v)
};

/// A robot primitive's current state for a controller: pose, origin velocity
/// (for a_v) and its 6 x num_inputs world-aligned Jacobian ([v; w] = J u).
struct RobotPrimitiveState {
  PrimitiveState state;
  Eigen::Matrix<double, 6, Eigen::Dynamic> J;
};

struct PairOptions {
  BarrierParams params;
  DhDtMode dhdt = DhDtMode::kAnalytic;
  DangerMode danger = DangerMode::kPaper;
  InflationMode inflation = InflationMode::kRightHandSide;
  RotationMode rotation = RotationMode::kFull;  ///< kAnalytic's rotational term (kFiniteDifference: always full)
  int exact_iterations = 8;  ///< kExact, kPoseExact: maximum refinement iterations
  ScalingSettings scaling;
};

/// kCulled: the filter proved the pair's row inactive without solving it
/// (SafetyFilterConfig::cull_far_pairs); its h and alpha are lower bounds.
enum class PairStatus : std::uint8_t { kOk, kScalingFailed, kCulled };

inline constexpr EnumNames<PairStatus, 3> kPairStatusNames{{{PairStatus::kOk, "ok"}, {PairStatus::kScalingFailed, "scaling_failed"}, {PairStatus::kCulled, "culled"}}};
constexpr const auto& NamesOf(PairStatus) { return kPairStatusNames; }

struct PairBarrier {
  PairStatus status = PairStatus::kScalingFailed;
  double h = 0;                                      ///< alpha* - beta at psi_D with s_a (the -gamma h term)
  double alpha = 0;                                  ///< alpha* at psi_D with s_a
  double alpha_lhs = 0;  ///< alpha* of the solve that gives the gradients (= alpha unless kRightHandSide and s_a > 1)
  double dhdt = 0;                                   ///< partial dh/dt
  Vector6d grad_robot = Vector6d::Zero();            ///< dh/d pose of the robot primitive
  Vector6d grad_obstacle = Vector6d::Zero();         ///< dh/d pose of the obstacle (at psi_D)
  double a_v = 0;                                    ///< approach speed
  double s_a = 1;                                    ///< inflation used
  Eigen::Vector3d p_D = Eigen::Vector3d::Zero();     ///< obstacle position used (= mean if k = 0)
  /// Orientation offset of psi_D (world frame): R_D = exp([dtheta_D]x) R_mean;
  /// nonzero only in the pose danger modes.
  Eigen::Vector3d dtheta_D = Eigen::Vector3d::Zero();
};

/// Evaluates the barrier of one pair. Allocation-free. One alpha* solve without
/// inflation or noise handling, one more at psi_D when k > 0, one more with
/// the inflation when s_a > 1 under kRightHandSide. On a scaling failure the
/// status says so and h is a conservative -beta (alpha = 0: treated as collision).
PairBarrier EvaluatePair(const Shape& robot, const PrimitiveState& robot_state, const Shape& obstacle,
                         const ObstacleState& obstacle_state, const PairOptions& options);

/// The noise-aware position p_D of eq:p_danger for a descent direction of h
/// given as the position gradient g = dh/dp_o: p_D = mu + k d / sqrt(d^T Sigma^-1 d),
/// d = -g / |g|. Returns mu if g = 0, k = 0 or Sigma is not positive definite.
Eigen::Vector3d DangerPosition(const Eigen::Vector3d& mu, const Eigen::Matrix3d& Sigma, double k,
                               const Eigen::Vector3d& g);

/// The obstacle's 6 x 6 pose-error covariance [[Sigma_p, Sigma_ptheta],
/// [Sigma_ptheta^T, Sigma_theta]] (symmetrised: (S + S^T) / 2).
Matrix6d PoseCovariance(const ObstacleState& state);

/// The pose-error covariance of a point rigidly attached to the obstacle at
/// r_W = p_WP - p_WO (world frame) from the obstacle origin's Sigma_O: to first
/// order dp_P = dp_O + dtheta x r_W = dp_O - [r_W]x dtheta and dtheta_P = dtheta,
/// so Sigma_P = A Sigma_O A^T with A = [[I, -[r_W]x], [0, I]]. The k-ellipsoid
/// of Sigma_P is the image of Sigma_O's under A (same Mahalanobis distances).
Matrix6d PrimitivePoseCovariance(const Matrix6d& Sigma_O, const Eigen::Vector3d& r_W);

/// The linearised worst pose offset [delta_p; delta_theta] on the k-ellipsoid
/// of Sigma for the pose gradient g = dh/d[p, theta]: delta = -k Sigma g /
/// sqrt(g^T Sigma g), the minimiser of g^T delta over the ellipsoid (its
/// Mahalanobis distance is exactly k; g^T delta = -k sqrt(g^T Sigma g)). No
/// inverse is formed, so a singular Sigma is fine. Returns zero if k = 0,
/// g^T Sigma g = 0 (g in Sigma's null space), an input is not finite, or Sigma
/// (symmetrised) is not positive semidefinite (a relative tolerance of 1e-12
/// on its LDLT pivots). Allocation-free.
Vector6d DangerPoseOffset(const Matrix6d& Sigma, double k, const Vector6d& g);

/// Actuation-aware inflation: a_v and s_a = max(1, b a_v).
double ApproachSpeed(const Eigen::Vector3d& p_r, const Eigen::Vector3d& v_r, const Eigen::Vector3d& p_o,
                     const Eigen::Vector3d& v_o);

}  // namespace tvcbf
