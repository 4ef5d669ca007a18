#pragma once
// The TVCBF-QP safety filter (paper eq:tvcbfqp):
//
//   min_u  (u - u_ref)^T W (u - u_ref)
//   s.t.   u_min <= u <= u_max                                  (the input set U)
//          dh_ij/dx xdot + dh_ij/dt >= -gamma_j h_ij            (every robot primitive i x obstacle primitive j)
//
// with xdot's effect on primitive i given by its world-aligned Jacobian
// (twist [v; w] = J_i u), so each barrier row is grad_robot^T J_i u >= -gamma h - dh/dt.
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
// (always feasible) and reports kRelaxed with the largest slack. On numerical
// failure or non-finite input it returns the documented fallback command: the
// point of U nearest to zero (stop), with kFallback / kInvalidInput. The
// command is always finite. Everything is allocated in the constructor; Step
// allocates nothing.

#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include "tvcbf/barrier/barrier.h"
#include "tvcbf/filter/cbf_qp.h"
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
  ScalingSettings scaling;
  double relaxation_weight = 1e6;  ///< rho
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
};

/// A robot primitive's current state: pose, origin velocity (for a_v) and its
/// 6 x num_inputs world-aligned Jacobian ([v; w] = J u).
struct RobotPrimitiveState {
  PrimitiveState state;
  Eigen::Matrix<double, 6, Eigen::Dynamic> J;
};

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
  Eigen::VectorXd u;                 ///< the command (always finite, within U)
  std::vector<PairBarrier> pairs;    ///< per obstacle pair (robot primitive major), as the controller used them
  std::vector<SelfPairBarrier> self; ///< per self pair (config.self_pairs order)
  /// Per QP row, num_pairs + num_self_pairs entries: the obstacle rows (in
  /// `pairs` order) then the self rows (in `self` order); active at the solution.
  std::vector<char> active;
  QpStatus qp_status = QpStatus::kInvalidInput;
  double max_slack = 0;              ///< kRelaxed: the largest slack (over every row)
  int num_pairs = 0;                 ///< obstacle pairs (size of `pairs`)
  int num_self_pairs = 0;            ///< self pairs (size of `self`)
};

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
  const Eigen::MatrixXd& barrier_rows() const { return C_; }
  const Eigen::VectorXd& barrier_bounds() const { return l_; }
  const SafetyFilterConfig& config() const { return config_; }
  /// The fallback command: the point of U nearest to zero.
  const Eigen::VectorXd& fallback_command() const { return qp_.fallback_command(); }

 private:
  void Fallback(FilterStatus status);
  static CbfQpSettings QpConfig(const SafetyFilterConfig& config);

  SafetyFilterConfig config_;
  std::vector<Shape> robot_;
  std::vector<ObstacleModel> obstacles_;
  int num_pairs_ = 0;
  int num_self_ = 0;
  FilterOutput out_;
  CbfQp qp_;
  Eigen::MatrixXd C_;
  Eigen::VectorXd l_;
};

}  // namespace tvcbf
