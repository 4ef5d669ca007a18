#pragma once
// The planar simulation harness: scenario -> obstacle motion -> sensor ->
// estimator -> controller -> single-integrator plant, with ground truth from
// FCL. No files are read or written here (the tool layer does that).
//
// Per control tick t_i = i dt (i = 0 .. floor(duration / dt)):
//  1. the true obstacle poses at t_i; ground truth per robot-primitive x
//     obstacle-primitive pair: FCL signed distance and h_true = alpha* - beta
//     at the true poses without inflation or noise handling;
//  2. the sensor measures each obstacle's position (world or robot frame,
//     Gaussian noise on x and y); the estimator updates and predicts
//     predict_steps periods ahead;
//  3. the reference u_ref and the controller's command u (timed: this is
//     step_time_us, the controller's computation alone);
//  4. the plant integrates p_dot = [u; 0] over the period in plant_substeps
//     steps (exact for the integrator; the substeps give the obstacle-robot
//     distance between ticks, which the collision check also uses).
// A run collides if any pair's FCL distance is <= 0 at a tick or substep.

#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "tvcbf/barrier/barrier.h"

#include "tvcbf/sim/scenario.h"

namespace tvcbf::sim {

/// What a planar controller sees at a tick.
struct ControllerInput {
  Eigen::Vector3d p_robot = Eigen::Vector3d::Zero();  ///< robot origin (world)
  Eigen::Vector3d v_robot = Eigen::Vector3d::Zero();  ///< its velocity (the last command)
  std::vector<ObstacleState> obstacles;               ///< one estimate per obstacle
  Eigen::VectorXd u_ref;                              ///< size 2
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();     ///< the reference's goal (MPC)
};

struct ControllerOutput {
  Eigen::Vector2d u = Eigen::Vector2d::Zero();
  std::string_view status, qp_status;
  Eigen::VectorXd values;  ///< the barrier values the controller used (log columns h_ctrl_<value_names()>)
  double max_slack = 0;
  // Arms only:
  double max_joint_deviation = 0;  ///< largest |q_i - qbar_i| (rad)
  std::vector<std::pair<std::string, double>> min_h_true_per_primitive;  ///< per robot primitive (name, min over obstacles and time)
  std::vector<std::pair<std::string, double>> min_distance_per_obstacle;  ///< per obstacle (name, min over primitives and time)
};

struct ArmTickInput;

/// A planar controller built from a scenario's `controller` section: our
/// TVCBF-QP (or the static CBF), the circular CBF, the MPC, or none.
class Controller {
 public:
  virtual ~Controller() = default;
  /// One tick; allocation-free after construction for the TVCBF and the
  /// circular CBF. `out->values` must be sized value_names().size().
  virtual void Step(const ControllerInput& in, ControllerOutput* out) = 0;
  const std::vector<std::string>& value_names() const { return names_; }

 protected:
  std::vector<std::string> names_;
};

std::unique_ptr<Controller> MakeController(const Scenario& scenario);

/// Per-tick numeric log, row-major, plus the per-tick status strings.
struct RunLog {
  std::vector<std::string> columns;
  std::vector<double> data;  ///< rows() x columns.size()
  std::vector<std::string> qp_status, status;
  int rows() const { return columns.empty() ? 0 : static_cast<int>(data.size() / columns.size()); }
  double at(int row, int col) const { return data[static_cast<size_t>(row) * columns.size() + col]; }
  int column(const std::string& name) const;  ///< index, or -1
};

struct StepTimes {
  double median = 0, p99 = 0, max = 0;  ///< microseconds
};

struct RunSummary {
  std::string scenario, controller;
  std::uint64_t seed = 0;
  int ticks = 0;
  bool collided = false;
  double first_collision_time = -1;  ///< s; -1 if none
  double min_distance = 0;           ///< smallest FCL signed distance over all pairs, ticks and substeps (m)
  double min_h_true = 0;             ///< smallest h at the true poses (no inflation, no psi_D)
  double min_h_true_time = 0;
  bool goal_reached = false;         ///< false when the scenario has no goal
  double time_to_goal = -1;          ///< s; -1 if not reached
  double max_abs_y = 0;              ///< largest |y - y_start| of the robot (m)
  Eigen::Vector3d final_position = Eigen::Vector3d::Zero();
  StepTimes step_time_us;
  std::map<std::string, int> qp_status_counts;  ///< per tick: the controller's QP status
  std::map<std::string, int> status_counts;     ///< per tick: ok / relaxed / fallback / invalid_input
  double max_slack = 0;
  /// Fraction of ticks at which some pair's h_true < 0 (the paper's notion of
  /// unsafe: alpha* < beta at the true poses).
  double unsafe_tick_fraction = 0;
  /// Sensor and estimator bookkeeping: taken, dropped, outliers, delivered,
  /// accepted, rejected_outlier, rejected_invalid (empty for the truth estimator).
  std::map<std::string, int> measurement_counts;
  /// Largest |p_est - p_true| over ticks and obstacles, both at the time the
  /// estimate is for (t + predict_steps dt); ticks before the first
  /// measurement are skipped (m; 0 for the truth estimator).
  double max_position_error = 0;
  /// Fraction of (tick, obstacle) estimates whose true position lies within
  /// Mahalanobis distance k of the estimate under its covariance, i.e. in
  /// S_k (paper Sec. measurement noise); -1 when no estimate has a covariance.
  double mahalanobis_coverage = -1;
  // Arms only:
  double max_joint_deviation = 0;  ///< largest |q_i - qbar_i| (rad)
  std::vector<std::pair<std::string, double>> min_h_true_per_primitive;  ///< per robot primitive (name, min over obstacles and time)
  std::vector<std::pair<std::string, double>> min_distance_per_obstacle;  ///< per obstacle (name, min over primitives and time)
};

struct ArmTickInput;

struct RunResult {
  RunLog log;
  RunSummary summary;
  std::vector<ControllerInput> inputs;  ///< per tick, if RunOptions::record_inputs (planar)
  std::vector<std::shared_ptr<ArmTickInput>> arm_inputs;  ///< per tick, if RunOptions::record_inputs (arm)
};

struct RunOptions {
  bool record_inputs = false;  ///< keep every tick's ControllerInput (for benchmarks)
};

/// Runs a validated scenario (Validate is called first; throws
/// std::invalid_argument on a bad one).
RunResult RunScenario(const Scenario& scenario, const RunOptions& options = {});

/// Names of the ground-truth pairs: "r{i}_o{j}_p{l}" (robot primitive i,
/// obstacle j, obstacle primitive l).
std::vector<std::string> PairNames(const Scenario& scenario);

}  // namespace tvcbf::sim
