#pragma once
// Running a scenario: what goes into a run and comes out of it, what the loop
// hands the controller at a tick, and the pieces of the loop that do not
// depend on the robot (run_loop.h). The two robots' halves of the loop are
// planar_sim.h and arm_sim.h; RunScenario dispatches on Scenario::robot_type.
//
// Per control tick t_i = i dt (i = 0 .. floor(duration / dt)):
//  1. the true obstacle poses at t_i; ground truth per robot-primitive x
//     obstacle-primitive pair: FCL signed distance and h_true = alpha* - beta
//     at the true poses without inflation or noise handling;
//  2. the sensor measures the obstacles; the estimators update and predict
//     predict_steps periods ahead;
//  3. the reference and the controller's command (timed: step_time_us is the
//     controller's computation alone);
//  4. the plant integrates the command over the period in plant_substeps
//     steps, with the ground-truth distance checked at every substep.
// A run collides if any pair's FCL distance is <= 0 at a tick or substep.
// No files are read or written here (the io module does that).

#include <cstdint>
#include <map>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "tvcbf/filter/safety_filter.h"
#include "tvcbf/sim/motion.h"
#include "tvcbf/sim/scenario.h"

namespace tvcbf::sim {

struct RunOptions {
  /// Keep every tick's controller input in RunResult::inputs (planar) or
  /// RunResult::arm_inputs (arm), e.g. to replay the controller in a benchmark.
  bool record_inputs = false;
};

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

/// What only an arm run reports.
struct ArmRunSummary {
  double max_joint_deviation = 0;  ///< largest |q_i - qbar_i| (rad)
  std::vector<std::pair<std::string, double>> min_h_true_per_primitive;   ///< per robot primitive (name, min over obstacles and time)
  std::vector<std::pair<std::string, double>> min_distance_per_obstacle;  ///< per obstacle (name, min over primitives and time)
  int self_pairs = 0;               ///< self-collision rows (SelfCollisionPairs)
  double min_h_self = std::numeric_limits<double>::infinity();          ///< smallest self-row h over the run (inf: no rows)
  double min_self_distance = std::numeric_limits<double>::infinity();   ///< smallest FCL distance of the self pairs at the ticks (m)
  std::string min_self_pair;        ///< "a/b": the primitives of min_self_distance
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
  /// Planar: largest |y - y_start| of the robot; arm: of the last primitive (m).
  double max_abs_y = 0;
  /// Mesh obstacles (ObstacleSpec::meshes): the largest (FCL distance to the
  /// mesh - distance to its hull) at the ticks, how conservative the hull
  /// the controller used was (m); unset without mesh obstacles.
  std::optional<double> max_hull_gap;
  /// Planar: the robot's origin; arm: the last primitive's origin (m).
  Eigen::Vector3d final_position = Eigen::Vector3d::Zero();
  StepTimes step_time_us;
  std::map<std::string, int> qp_status_counts;  ///< per tick: the controller's QP status
  std::map<std::string, int> status_counts;     ///< per tick: ok / relaxed / fallback / invalid_input
  double max_slack = 0;
  /// Ticks whose command came from the escape (controller.escape: horizon;
  /// FilterOutput::escaped), a subset of the relaxed ticks.
  int escaped_ticks = 0;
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
  std::optional<ArmRunSummary> arm;  ///< arm runs only
};

/// What a planar controller sees at a tick.
struct ControllerInput {
  Eigen::Vector3d p_robot = Eigen::Vector3d::Zero();  ///< robot origin (world)
  Eigen::Vector3d v_robot = Eigen::Vector3d::Zero();  ///< its velocity (the last command)
  std::vector<ObstacleState> obstacles;               ///< one estimate per obstacle
  Eigen::VectorXd u_ref;                              ///< size 2
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();     ///< the reference's goal (MPC)
};

/// One motion-capture measurement of an obstacle's pose.
struct PoseMeasurement {
  int obstacle = 0;
  double t = 0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector4d q = Eigen::Vector4d(1, 0, 0, 0);  ///< [w, x, y, z]
};

/// What the arm's controller receives at one tick.
struct ArmTickInput {
  double t = 0;
  Eigen::VectorXd q, qdot;
  std::vector<PoseMeasurement> measurements;  ///< taken since the previous tick, in time order
  std::vector<MotionState> truth;             ///< the true obstacle states (used by the `truth` estimator only)
};

struct RunResult {
  RunLog log;
  RunSummary summary;
  std::vector<ControllerInput> inputs;    ///< per tick, if RunOptions::record_inputs (planar)
  std::vector<ArmTickInput> arm_inputs;   ///< per tick, if RunOptions::record_inputs (arm)
};

/// Runs a scenario: fills the defaults it leaves open (CompleteDefaults),
/// validates it (throws std::invalid_argument naming the field and value) and
/// runs the planar or the arm harness.
RunResult RunScenario(const Scenario& scenario, const RunOptions& options = {});

/// Names of the ground-truth pairs: "r{i}_o{j}_p{l}" (robot primitive i,
/// obstacle j, obstacle primitive l).
std::vector<std::string> PairNames(const Scenario& scenario);

}  // namespace tvcbf::sim
