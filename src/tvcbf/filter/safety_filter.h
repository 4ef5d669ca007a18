#pragma once
// The TVCBF-QP safety filter (paper eq:tvcbfqp):
//
//   min_u  (u - u_ref)^T W (u - u_ref)
//   s.t.   u_min <= u <= u_max                                  (the input set U)
//          dh_ij/dx xdot + dh_ij/dt >= -gamma_j h_ij            (every robot primitive i x obstacle primitive j)
//
// with xdot's effect on primitive i given by its world-aligned Jacobian
// (twist [v; w] = J_i u), so each barrier row is grad_robot^T J_i u >= -gamma h - dh/dt.
// More generally the row is grad_robot^T J_i u >= -kappa(h) - dh/dt with the
// extended class-K function of SafetyFilterConfig::class_k (kappa = gamma h
// by default; quadratic and log options, equal to gamma h for h <= 0), and
// the rotational part of dh/dt per SafetyFilterConfig::rotation (barrier.h,
// docs/spinning.md).
//
// Self-collision rows (SafetyFilterConfig::self_pairs): for every listed pair
// (a, b) of robot primitives, one more row after all the obstacle rows,
//
//   h_ab = alpha*(primitive a at X_WA, primitive b at X_WB) - self_beta
//   dh_ab/dq u = (grad_A^T J_a + grad_B^T J_b) u >= -self_gamma h_ab,
//
// with h defined as for the obstacle rows (alpha* - beta) but without psi_D,
// inflation or dh/dt: both primitives move only with u, so the rows are
// time-invariant. grad_A, grad_B are ComputeScaling's [d/dp, d/dtheta]
// world-frame pose gradients of alpha* and J_a, J_b the primitives'
// world-aligned Jacobians, so dh/dq = grad_A^T J_a + grad_B^T J_b. Every
// row (obstacle and self) takes part in the relaxation below.
// When the QP is infeasible the filter solves the relaxation
//
//   min_{u, s}  (u - u_ref)^T W (u - u_ref) + rho |s|^2
//   s.t.        u_min <= u <= u_max (kept hard),  s >= 0,
//               grad_robot^T J_i u + s_ij >= -gamma h_ij - dh_ij/dt,
//
// (always feasible) and reports kRelaxed with the largest slack
// (SafetyFilterConfig::relaxation selects it: this is kHardBounds, the
// default; the least-squares modes kSoftBounds / kSoftBoundsClip of
// tvcbf/filter/cbf_qp.h soften the input bounds too). On numerical
// failure or non-finite input it returns the documented fallback command: the
// point of U nearest to zero (stop), with kFallback / kInvalidInput. The
// command is always finite. Everything is allocated in the constructor; Step
// allocates nothing.
//
// Exact culling of far pairs (SafetyFilterConfig::cull_far_pairs, default on)
// ---------------------------------------------------------------------------
// A pair whose row is provably inactive gets no alpha* solve and no QP row.
// Notation (all vectors in the world frame W): robot primitive A at origin
// r_A (X_WR), obstacle primitive B at origin mu (X_WO X_OP, the mean),
// z0 = |mu - r_A|; R_X = bounding_radius(), rho_X = inscribed_radius() of
// shape X about its own origin; tau_X >= |u x a| for every unit u and every
// support point a of X in direction u (the torque arm: 0 for a sphere, L/2
// for a capsule, R - r for a padded polygon, R otherwise), plus 1e-3 R_X to
// cover the solvers' witness-point error (documented ~sqrt(tolerance)).
//
// alpha* of (A, scale 1) and (B, scale s) is the gauge of
// D = R_WA A (-) s R_WB B at z = p - r_A (p the obstacle position used).
// D contains the ball of radius rho(s) = rho_A + s rho_B and lies in the ball
// of radius R(s) = R_A + s R_B, hence
//   (1) |z| / R(s) <= alpha* <= |z| / rho(s),
//   (2) |n| = |d alpha*/d r_B| <= 1 / rho(s)   (n lies in the polar of D),
//   (3) the witness p* = r_A + alpha R_WA a* = r_B + alpha s R_WB b* with a*,
//       b* support points in directions +-n, so the rotational gradient parts
//       |n x (p* - r_A)| <= |n| alpha tau_A, |n x (p* - r_B)| <= |n| alpha s tau_B.
// psi_D moves the obstacle by at most delta = k sqrt(lambda_max(Sigma_p))
// (eq:p_danger and DangerMode::kExact stay in the k-ellipsoid); lambda_max is
// bounded by Gershgorin's bound on the lower triangle LLT reads (kExact needs
// a symmetric Sigma_p, else the obstacle is not culled), so
// |z| in [zl, zu] = [max(0, z0 - delta), z0 + delta].
// The pose danger modes (DangerMode::kPose, kPoseExact) also rotate the
// obstacle: psi_D = X_WO X_OP perturbed by [delta_p; delta_theta] in the
// k-ellipsoid of the primitive's 6-D pose covariance Sigma_P (the body's
// carried to the primitive origin r = p_WP - p_WO, dp_P = dp_O - [r]x dtheta;
// EvaluateRow). The position marginal of a 6-D k-ellipsoid is the k-ellipsoid
// of its position block, so |delta_p| <= delta = k sqrt(lambda_max(Sigma_P,pp))
// (Sigma_P,pp = Sigma_p for a primitive at the body origin; larger by the
// lever arm [r]x Sigma_theta [r]x^T otherwise), per primitive, Gershgorin again.
// The rotation about the primitive's own origin changes none of the bounds
// below: R_X, rho_X and tau_X are rotation-invariant, alpha*'s bounds (1)-(3)
// depend on |z| only, and s_a, v_o use the mean (as EvaluatePair does). s_a = max(1, b a_v) is
// computed exactly (ApproachSpeed); the solve giving the gradients and dh/dt
// uses s_l = s_a under kWholeConstraint, 1 under kRightHandSide, and h uses
// s_a. With N = 1 / rho(s_l) and alpha_l <= zu N (1), every term of the row
//   grad_robot^T J u + gamma h + dh/dt >= 0   (the row, moved to one side)
// is bounded:
//   gamma h                >= gamma (zl / R(s_a) - beta)
//   |dh/dt| (kAnalytic)    <= N |v_o| + N (zu N) s_l tau_B |w_o|   (v_o of the
//                             primitive's origin: v_O + w_O x (mu - p_O); 0 for kStatic)
//   |grad_robot^T J u|     <= N |J_v u| + N (zu N) tau_A |J_w u|,
// i.e. the row's value is >= LB(t_v, t_w) = S - N t_v - N zu N tau_A t_w
// with S = kappa(zl / R(s_a) - beta) - |dh/dt|_ub and any t_v >= |J_v u|,
// t_w >= |J_w u| (J_v, J_w: the translational and rotational rows of the
// primitive's Jacobian). The upper bound zu N on alpha is what makes the
// alpha-growing rotational terms rigorous. A row is certified at (t_v, t_w)
// when LB > 1e-6 (|kappa(h_lb)| + gamma beta + |dh/dt|_ub + N t_v + N zu N tau_A t_w)
// (a relative margin well above the solvers' accuracy, so rounding cannot
// flip it).
// A second, alpha-wise bound is often much tighter (zu N overestimates alpha
// by up to R / rho): the rotational terms scale with the gradient solve's own
// alpha_l, and alpha_l <= (s_a / s_l) alpha_h (D at scale s_a lies in s_a / s_l
// times D at scale s_l), with alpha_h the h solve's alpha, so with
// rho_s = s_a / s_l
//   row >= kappa(alpha_h - beta) - c alpha_h - N (|v_o| + t_v) - D_c
//   c = rho_s N (s_l tau_B |w_o| + tau_A t_w),  D_c = 0      (kFull)
//   c = rho_s N tau_A t_w,  D_c = N s_l tau_B |w_o| beta      (kClearance: the
//       scaled rotational term is at most N s_l tau_B |w_o| beta at every alpha)
// (|w_o|, |v_o| terms: kAnalytic). kappa is convex, so the minimum over
// alpha_h >= zl / R(s_a) of kappa(alpha_h - beta) - c alpha_h is at the lower
// end when kappa' >= c there, else at kappa' = c (ClassKMinusLinearMin; -inf
// for kLinear with c > gamma: no certificate).
// A row is certified when either bound exceeds the margin (RowBound).
//  - For every u in U: t_v = sum_i |J_v e_i| max(|u_min_i|, |u_max_i|), same
//    for t_w (per robot primitive per tick; infinite if a used input is
//    unbounded). A row certified there is dropped outright (under the
//    least-squares relaxations, whose optimum may lie outside U, it is
//    dropped tentatively instead, as below).
//  - Otherwise, if S > 0 (certified at u = 0), the row is dropped
//    tentatively: the QP is solved over the kept rows, then every tentative
//    pair is checked at the optimum u* (t_v = |J_v u*|, t_w = |J_w u*|; u*
//    is the relaxation's solution before the clip of kSoftBoundsClip, and
//    under that mode the larger of these and the clipped command's); a pair
//    that fails is evaluated exactly (EvaluatePair) and its row added; if any
//    added row is violated at u* (C u* < l) the QP is solved again (at most
//    one solve per tentative pair).
// Why the command is unchanged: both problems are strictly convex (W > 0,
// rho > 0). If the kept-row QP is feasible with optimum u* and every dropped
// row holds at u*, u* is feasible for the full QP and optimal (the kept-row
// problem is a relaxation of it), so it is the unique full optimum; if the
// kept-row QP is infeasible so is the full one, and for the slack relaxation
// (u*, s*) extended by zero slacks is feasible for the full relaxation with
// the same cost, while dropping rows and slacks from any full-relaxation
// point gives a kept-row point of no larger cost: again the same optimum
// (the same holds for the least-squares relaxations, whose box slacks are
// not dropped and whose dropped rows have zero slack at u*, checked at the
// unclipped optimum; the clip of kSoftBoundsClip is then applied to the same
// point, and the dropped rows are certified at the clipped command too, so
// max_slack, computed there, is the same). So
// the command, status and max_slack equal the unculled filter's up to the QP
// tolerance (and the solvers' rounding; the equivalence assumes the far
// pairs' solves would have succeeded). Culled pairs report
// PairStatus::kCulled with h = zl / R(s_a) - beta and alpha = alpha_lhs =
// zl / R(s_a): LOWER BOUNDS, not the exact values (loggers of h get a lower
// bound); a_v and s_a are exact, p_D = mu, dhdt = 0, zero gradients. Their
// rows are inactive in `active` and zero rows with bound -inf in
// barrier_rows() / barrier_bounds() (0 >= -inf: no constraint). Self rows
// and DhDtMode::kFiniteDifference (no rigorous dh/dt bound) are never culled.
// With cull_far_pairs = false the filter is exactly the unculled one.

#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include "tvcbf/barrier/barrier.h"
#include "tvcbf/filter/cbf_qp.h"
#include "tvcbf/filter/escape.h"
#include "tvcbf/qp/dense_qp.h"

namespace tvcbf {

/// One rigid obstacle: primitives at fixed poses X_OP in the obstacle frame O.
struct ObstacleModel {
  std::vector<Shape> shapes;
  std::vector<Pose> X_OP;  ///< empty: every primitive at the obstacle origin
  std::optional<BarrierParams> params;  ///< this obstacle's gamma, beta, k, b; unset: the global ones
};

/// A pair of robot primitives kept apart by a self-collision row: indices
/// into the filter's robot_shapes, a != b, both in [0, number of primitives).
/// a is ComputeScaling's A, b its B (the order does not change h). Pair only
/// primitives that can be separated: adjacent links usually overlap at
/// their joint (alpha* < 1 at every configuration), which gives a row that
/// can never be satisfied. Duplicates are allowed (each gives its own row).
struct SelfCollisionPair {
  int a = 0;
  int b = 0;
};

struct SafetyFilterConfig {
  int num_inputs = 2;
  BarrierParams params;          ///< global gamma, beta, k, b (an obstacle may override them)
  Eigen::VectorXd u_min, u_max;  ///< size num_inputs; +-infinity allowed
  Eigen::VectorXd weights;       ///< diagonal of W (> 0); empty: all ones
  DhDtMode dhdt = DhDtMode::kAnalytic;
  DangerMode danger = DangerMode::kPaper;
  InflationMode inflation = InflationMode::kRightHandSide;
  /// The row's class-K function: grad^T J u >= -kappa(h) - dh/dt (barrier.h;
  /// kQuadratic uses each obstacle's params.gamma2). kLinear: the paper's.
  ClassKMode class_k = ClassKMode::kLinear;
  /// The rotational part of the analytic dh/dt (barrier.h). kFull: the paper's.
  RotationMode rotation = RotationMode::kFull;
  ScalingSettings scaling;
  double relaxation_weight = 1e6;  ///< rho
  /// What an infeasible tick solves (tvcbf/filter/cbf_qp.h): the slack
  /// relaxation with U hard (default), or the least squared violation over
  /// the barrier and box rows together, unclipped (the command may leave U)
  /// or clipped to U.
  RelaxationMode relaxation = RelaxationMode::kHardBounds;
  QpSettings qp;
  /// Self-collision rows, one per pair, after the obstacle rows (see the top
  /// of this file). Empty (default): none, and the filter is exactly the
  /// obstacle-only filter.
  std::vector<SelfCollisionPair> self_pairs;
  /// gamma of the self rows (finite, > 0). Unset: params.gamma. The
  /// constructor fills it in (config().self_gamma always has a value).
  std::optional<double> self_gamma;
  /// beta of the self rows, h = alpha* - self_beta (finite, > 0). Unset:
  /// params.beta. The constructor fills it in.
  std::optional<double> self_beta;
  /// Exact culling of far obstacle pairs (see the top of this file): a pair
  /// whose row is provably satisfied gets no alpha* solve and no QP row; the
  /// command is the unculled filter's (to the QP tolerance). Culled pairs
  /// report PairStatus::kCulled with lower bounds for h and alpha. Off: every
  /// pair is solved, exactly as without this option. No effect (nothing is
  /// culled) under DhDtMode::kFiniteDifference; self rows are never culled.
  bool cull_far_pairs = true;
  /// What a relaxed tick does next (tvcbf/filter/escape.h, docs/safety_filter.md
  /// "Escape"): kNone (default) keeps the relaxation's command; kHorizon scores
  /// constant candidate commands over escape.horizon against the estimated
  /// obstacle motion and, when one is strictly better than the relaxed
  /// command, blends it in through the QP (a trust region around it).
  /// Needs a finite escape.speed when U is unbounded.
  EscapeSettings escape;
};

// RobotPrimitiveState (pose, velocity and Jacobian of a robot primitive): tvcbf/barrier/barrier.h.

// FilterStatus (ok, relaxed, fallback, invalid_input): tvcbf/filter/cbf_qp.h.

/// The barrier of one self-collision pair as the controller used it.
/// On a scaling failure (alpha* solve not kSolved) it is treated like an
/// obstacle pair's failure (EvaluatePair): status kScalingFailed, alpha = 0,
/// h = -self_beta, zero gradients (the row 0 >= self_gamma self_beta is then
/// met only through the relaxation's slack; never NaN).
struct SelfPairBarrier {
  PairStatus status = PairStatus::kScalingFailed;
  double alpha = 0;                    ///< alpha*(primitive a, primitive b)
  double h = 0;                        ///< alpha - self_beta
  Vector6d grad_a = Vector6d::Zero();  ///< d alpha*/d pose of primitive a ([d/dp, d/dtheta], world)
  Vector6d grad_b = Vector6d::Zero();  ///< d alpha*/d pose of primitive b
};

struct FilterOutput {
  FilterStatus status = FilterStatus::kFallback;
  Eigen::VectorXd u;                 ///< the command (always finite; within U except under kSoftBounds when relaxed)
  /// Per obstacle pair (robot primitive major), as the controller used them;
  /// culled pairs (status kCulled) hold lower bounds of h and alpha only.
  std::vector<PairBarrier> pairs;
  std::vector<SelfPairBarrier> self; ///< per self pair (config.self_pairs order)
  /// Per QP row, num_pairs + num_self_pairs entries: the obstacle rows (in
  /// `pairs` order) then the self rows (in `self` order); active at the solution.
  std::vector<char> active;
  QpStatus qp_status = QpStatus::kInvalidInput;
  double max_slack = 0;              ///< kRelaxed: the largest slack (over every row)
  int num_pairs = 0;                 ///< obstacle pairs (size of `pairs`)
  int num_self_pairs = 0;            ///< self pairs (size of `self`)
  int num_culled = 0;                ///< obstacle pairs culled this tick (status kCulled)
  int num_solves = 0;                ///< CbfQp solves this tick (> 1: culled rows bound at the first solution, or the escape's blend)
  /// Obstacles with k > 0 whose covariance is zero this tick (Sigma_p, and
  /// for the pose danger modes Sigma_theta too): for them psi_D is the mean
  /// and k has no effect (a covariance not filled in, e.g. ObstacleState
  /// built by hand; ObstacleStateFrom fills it from an estimate).
  int num_k_without_covariance = 0;
  /// escape = horizon, on a relaxed tick: the command is the escape's (a
  /// candidate, or the blend QP's solution near it), not the relaxation's.
  bool escaped = false;
  int escape_candidates = 0;   ///< candidates scored this tick (0: no escape planned)
  int escape_solves = 0;       ///< alpha* solves of the escape's rollouts this tick
  double escape_h = 0;         ///< predicted worst h along the horizon of the chosen candidate
  double escape_h_relaxed = 0; ///< the same for the relaxation's command
};

namespace internal {
/// The culling bounds' shape constants (top of this file): the torque arm
/// tau >= |u x a| over unit u and support points a in direction u (with the
/// witness allowance), and an upper bound on lambda_max of the symmetric
/// matrix of Sigma's lower triangle (Gershgorin, >= 0).
double TorqueArm(const Shape& shape);
double LambdaMaxBound(const Eigen::Matrix3d& Sigma);
}  // namespace internal

class SafetyFilter {
 public:
  /// Throws std::invalid_argument (field and value named) on a bad configuration.
  SafetyFilter(const SafetyFilterConfig& config, std::vector<Shape> robot_shapes, std::vector<ObstacleModel> obstacles);

  /// One control tick. robot: one entry per robot primitive (J sized 6 x
  /// num_inputs); obstacles: one estimate per obstacle (pose of O).
  const FilterOutput& Step(const std::vector<RobotPrimitiveState>& robot, const std::vector<ObstacleState>& obstacles,
                           const Eigen::VectorXd& u_ref);
  /// The same with this tick's input bounds in place of config.u_min / u_max
  /// (e.g. joint-position limits as velocity bounds); needs u_min <= u_max,
  /// otherwise kInvalidInput.
  const FilterOutput& Step(const std::vector<RobotPrimitiveState>& robot, const std::vector<ObstacleState>& obstacles,
                           const Eigen::VectorXd& u_ref, const Eigen::VectorXd& u_min, const Eigen::VectorXd& u_max);

  const FilterOutput& output() const { return out_; }
  /// Obstacle pairs (robot primitives x obstacle primitives).
  int num_pairs() const { return num_pairs_; }
  int num_self_pairs() const { return num_self_; }
  /// QP barrier rows: num_pairs() + num_self_pairs().
  int num_rows() const { return num_pairs_ + num_self_; }
  /// The last Step's barrier rows C (num_rows x num_inputs) and bounds l,
  /// C u >= l (obstacle rows then self rows; stale after an invalid input).
  /// A culled pair's row is zero with bound -inf (no constraint).
  const Eigen::MatrixXd& barrier_rows() const { return C_; }
  const Eigen::VectorXd& barrier_bounds() const { return l_; }
  const SafetyFilterConfig& config() const { return config_; }
  /// The fallback command: the point of U nearest to zero.
  const Eigen::VectorXd& fallback_command() const { return qp_.fallback_command(); }

 private:
  void Fallback(FilterStatus status);
  static CbfQpSettings QpConfig(const SafetyFilterConfig& config);
  // Pair k = i * num_obstacle_prims + q evaluated exactly into out_.pairs[k], C_, l_.
  void EvaluateRow(int k, const std::vector<RobotPrimitiveState>& robot, const std::vector<ObstacleState>& obstacles,
                   PairOptions& opt);
  // Self pair t evaluated into out_.self[t] and row num_pairs() + t of C_, l_.
  void SelfRow(int t, const std::vector<RobotPrimitiveState>& robot);
  // Appends full row k to the packed rows Cp_, lp_.
  void PackRow(int k);
  // escape = horizon on a relaxed tick: plans over the rows C u >= l (the
  // first `rows`; row_map: packed row -> full row, or null) and replaces
  // out_.u, max_slack and active when a candidate is better.
  void Escape(const std::vector<RobotPrimitiveState>& robot, const std::vector<ObstacleState>& obstacles,
              const Eigen::VectorXd& u_ref, const Eigen::VectorXd& u_min, const Eigen::VectorXd& u_max,
              const Eigen::MatrixXd& C, const Eigen::VectorXd& l, int rows, const int* row_map);
  const FilterOutput& StepCulled(const std::vector<RobotPrimitiveState>& robot,
                                 const std::vector<ObstacleState>& obstacles, const Eigen::VectorXd& u_ref,
                                 const Eigen::VectorXd& u_min, const Eigen::VectorXd& u_max);

  // Culling data (allocated in the constructor).
  struct PrimBounds {
    double R = 0, rho = 0, tau = 0;  // bounding, inscribed radius, torque arm
  };
  // The two lower bounds of a culled row's value at robot twist bounds t_v, t_w
  // (derivation at the top of this file):
  //   uniform:     S - cv t_v - cw t_w,
  //   alpha-wise:  min_{alpha >= a_lb} [kappa(alpha - beta) - (c0 + cwa t_w) alpha] + base - cv t_v;
  // the row is certified if the larger exceeds the margin 1e-6 (scale + t terms).
  struct RowBound {
    double S = 0, cv = 0, cw = 0, scale = 0;
    double a_lb = 0, c0 = 0, cwa = 0, base = 0;
    ClassKMode class_k = ClassKMode::kLinear;
    const BarrierParams* params = nullptr;  // the obstacle's (gamma, beta, gamma2 of kappa)
    bool Certified(double tv, double tw) const;
  };
  struct Tentative {
    int k = 0;
    RowBound b;
  };
  bool cull_ = false;
  int num_obs_prims_ = 0;
  std::vector<PrimBounds> robot_bounds_, obs_bounds_;
  std::vector<int> prim_body_, prim_index_;  // obstacle primitive q -> (body j, shape l)
  std::vector<Eigen::Vector3d> prim_p_, prim_v_;
  std::vector<double> prim_vn_, body_wn_, body_delta_, prim_delta_;
  std::vector<double> tvU_, twU_, tv_, tw_;
  std::vector<Tentative> tentative_;
  std::vector<int> row_of_;  // packed row -> full row
  int num_packed_ = 0;
  Eigen::MatrixXd Cp_;
  Eigen::VectorXd lp_;
  SafetyFilterConfig config_;
  std::vector<Shape> robot_;
  std::vector<ObstacleModel> obstacles_;
  int num_pairs_ = 0;
  int num_self_ = 0;
  FilterOutput out_;
  CbfQp qp_;
  std::optional<EscapePlanner> escape_;
  Eigen::VectorXd trust_lo_, trust_hi_, last_escape_;
  std::vector<Eigen::Vector3d> escape_offsets_;  // per obstacle pair: psi_D's p_D - mean
  bool escaping_ = false, was_escaping_ = false;  // this / the previous tick escaped
  Eigen::MatrixXd C_;
  Eigen::VectorXd l_;
};

}  // namespace tvcbf
