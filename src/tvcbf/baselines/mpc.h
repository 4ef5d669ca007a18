#pragma once
// The MPC baseline the paper compares against (White et al. 2022, as used in
// the paper's moving-rectangle experiment): a linear MPC for a planar single
// integrator that models the robot and every obstacle as spheres and keeps
// them apart with half-space constraints re-linearised every tick around the
// previous plan and the obstacles' predicted (constant-velocity) paths,
// softened by slacks weighted by w_avoid. Signed distances come from FCL.
// The formulation is written out in docs/baselines.md.
//
// Allocation: everything is sized in the constructor.

#include <cstdint>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "tvcbf/qp/dense_qp.h"
#include "tvcbf/common/enum_names.h"

namespace tvcbf::baselines {

struct MpcSettings {
  double horizon = 1.5;   ///< T (s)
  double step = 0.05;     ///< knot spacing dt (s); N = round(T / dt) knots
  double d_risk = 1.5;    ///< see docs/baselines.md
  double d_obs = 1.5;     ///< see docs/baselines.md
  double w_target = 0.1;  ///< weight of |p_k - goal|^2
  double w_effort = 0.1;  ///< weight of |u_k|^2
  double w_avoid = 10.0;  ///< weight of the avoidance slacks
  QpSettings qp;
};
/// Throws std::invalid_argument naming the field and value.
void Validate(const MpcSettings& settings, const char* where = "mpc");

/// An obstacle as the MPC sees it: estimated centre and velocity (world),
/// predicted with constant velocity over the horizon.
struct MpcObstacle {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
};

enum class MpcStatus : std::uint8_t {
  kOk,            ///< the QP was solved; u is the first input of the plan
  kFallback,      ///< the QP failed; u is the fallback (point of U nearest 0)
  kInvalidInput,  ///< non-finite / mis-sized input; u is the fallback
};
std::string_view MpcStatusName(MpcStatus status);

inline constexpr EnumNames<MpcStatus, 3> kMpcStatusNames{{{MpcStatus::kOk, "ok"}, {MpcStatus::kFallback, "fallback"}, {MpcStatus::kInvalidInput, "invalid_input"}}};
constexpr const auto& NamesOf(MpcStatus) { return kMpcStatusNames; }

struct MpcOutput {
  MpcStatus status = MpcStatus::kFallback;
  QpStatus qp_status = QpStatus::kInvalidInput;
  Eigen::Vector2d u = Eigen::Vector2d::Zero();
  int num_avoidance_rows = 0;       ///< half-space rows in this tick's QP (pairs inside the risk zone)
  /// Smallest sphere-sphere signed distance over the linearisation points
  /// (+inf without obstacles).
  double min_signed_distance = 0;
  double max_slack = 0;             ///< largest avoidance slack of the solution (0 on fallback)
  int qp_iterations = 0;
};

class PlanarMpc {
 public:
  /// robot_radius: radius of the robot's sphere; num_obstacles: fixed number
  /// of obstacles Step will be given; u_min/u_max: input bounds per axis
  /// (finite, u_min <= u_max). Throws std::invalid_argument naming the field
  /// (settings via Validate(settings, "mpc"), settings.qp via DenseQp).
  PlanarMpc(const MpcSettings& settings, double robot_radius, int num_obstacles, const Eigen::Vector2d& u_min,
            const Eigen::Vector2d& u_max);

  /// One tick: plan from the robot position (z ignored) towards goal and
  /// return the first input. Allocation-free, never throws, u always finite
  /// and inside [u_min, u_max]. Obstacles are taken in the plane (z ignored).
  /// On kInvalidInput the plan is left unchanged; on kFallback it becomes the
  /// fallback input held over the horizon.
  const MpcOutput& Step(const Eigen::Vector3d& p_robot, const Eigen::Vector3d& goal,
                        const std::vector<MpcObstacle>& obstacles);

  int num_knots() const { return N_; }
  /// The current plan: positions p_1..p_N (x, y) after the last Step.
  const Eigen::Matrix2Xd& planned_positions() const { return plan_p_; }
  const MpcSettings& settings() const { return settings_; }

  /// Forgets the plan (the next Step linearises around the robot's position,
  /// as on the first tick) and the QP's warm start.
  void Reset();
  int num_obstacles() const { return M_; }

  // Inspection of the last tick (tests, diagnostics). Decision vector
  // z = [u_0 .. u_{N-1} (x, y interleaved, 2N); s (N M)], the slack of knot k
  // (1..N) and obstacle j at 2N + (k - 1) M + j, and the QP
  //   min 1/2 z^T H z + g^T z  s.t.  lb <= z <= ub,  l <= C z <= u,
  // row (k - 1) M + j of C the half-space of knot k and obstacle j (l = -inf
  // when that pair is outside the risk zone). Valid after a Step that got
  // past input validation.
  /// The linearisation points pbar_1..pbar_N used by the last Step.
  const Eigen::Matrix2Xd& linearization_points() const { return lin_p_; }
  const Eigen::MatrixXd& qp_hessian() const { return H_; }
  const Eigen::VectorXd& qp_gradient() const { return g_; }
  const Eigen::VectorXd& qp_lower_bounds() const { return lb_; }
  const Eigen::VectorXd& qp_upper_bounds() const { return ub_; }
  const Eigen::MatrixXd& qp_constraints() const { return C_; }
  const Eigen::VectorXd& qp_constraint_lower() const { return l_; }
  const Eigen::VectorXd& qp_constraint_upper() const { return u_; }
  const QpResult& qp_result() const { return qp_.result(); }

 private:
  void Fallback(MpcStatus status, const Eigen::Vector2d& p0, bool store_plan);

  MpcSettings settings_;
  int N_ = 0;
  Eigen::Matrix2Xd plan_p_;
  MpcOutput out_;
  // Workspace, all sized in the constructor.
  int M_ = 0;                 // number of obstacles
  double robot_radius_ = 0;
  Eigen::Vector2d u_min_, u_max_, fallback_;
  bool has_plan_ = false;     // plan_p_ holds a plan to shift
  Eigen::Matrix2Xd lin_p_;    // linearisation points pbar_1..pbar_N
  Eigen::VectorXd gain_;      // N - i, i = 0..N-1: number of knots u_i moves
  Eigen::MatrixXd H_, C_;     // H constant; C: slack columns constant, u part per tick
  Eigen::VectorXd g_, lb_, ub_, l_, u_;
  DenseQp qp_;
};

}  // namespace tvcbf::baselines
