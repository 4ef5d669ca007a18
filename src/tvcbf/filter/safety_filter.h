#pragma once
// The TVCBF-QP safety filter (paper eq:tvcbfqp):
//
//   min_u  (u - u_ref)^T W (u - u_ref)
//   s.t.   u_min <= u <= u_max                                  (the input set U)
//          dh_ij/dx xdot + dh_ij/dt >= -gamma_j h_ij            (every robot primitive i x obstacle primitive j)
//
// with xdot's effect on primitive i given by its world-aligned Jacobian
// (twist [v; w] = J_i u), so each barrier row is grad_robot^T J_i u >= -gamma h - dh/dt.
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
};

/// A robot primitive's current state: pose, origin velocity (for a_v) and its
/// 6 x num_inputs world-aligned Jacobian ([v; w] = J u).
struct RobotPrimitiveState {
  PrimitiveState state;
  Eigen::Matrix<double, 6, Eigen::Dynamic> J;
};

// FilterStatus (ok, relaxed, fallback, invalid_input): tvcbf/filter/cbf_qp.h.

struct FilterOutput {
  FilterStatus status = FilterStatus::kFallback;
  Eigen::VectorXd u;                 ///< the command (always finite, within U)
  std::vector<PairBarrier> pairs;    ///< per pair (robot primitive major), as the controller used them
  std::vector<char> active;          ///< per pair: barrier row active at the solution
  QpStatus qp_status = QpStatus::kInvalidInput;
  double max_slack = 0;              ///< kRelaxed: the largest slack
  int num_pairs = 0;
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
  int num_pairs() const { return num_pairs_; }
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
  FilterOutput out_;
  CbfQp qp_;
  Eigen::MatrixXd C_;
  Eigen::VectorXd l_;
};

}  // namespace tvcbf
