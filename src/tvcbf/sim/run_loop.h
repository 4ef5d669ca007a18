#pragma once
// The run loop and the pieces of it that do not depend on the robot
// (implemented in run.cc). A harness (planar_sim.cc, arm_sim.cc) implements
// RobotHarness: its plant, sensor, estimators and controller, the log columns
// in front of the shared ones and the summary fields only it knows; RunLoop
// drives either the same way (run.h describes a tick):
//
//   for each tick t:   truth.Check(t, X_WR)      FCL distance, h_true at the true poses
//                      summary bookkeeping       min h_true, unsafe ticks, collisions
//                      harness.Sense(t)          sensor, faults, estimator updates
//                      harness.Control()         the controller's command (timed)
//                      log row                   harness columns, obstacles, h_ctrl, h_true, dist, step_us, max_slack
//                      for each substep:         harness.Substep(t + k h), truth.Check (between ticks)
//
// Log columns after the harness's own (docs/scenarios.md, "Outputs"): per
// obstacle j obs<j>_{x,y,z,qw,qx,qy,qz} (truth), obs<j>_est_{...} and
// obs<j>_est_{vx,vy,vz} (estimate), obs<j>_meas_{x,y,z} (last measurement),
// obs<j>_est_std, obs<j>_meas_age; then h_ctrl_<name>, h_true_<pair>,
// dist_<pair>, step_us, max_slack.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tvcbf/estimation/pose_ekf.h"
#include "tvcbf/fcl/fcl_geometry.h"
#include "tvcbf/filter/safety_filter.h"
#include "tvcbf/sim/run.h"
#include "tvcbf/sim/sensor_faults.h"

namespace tvcbf::sim::internal {

/// The scenario's obstacles as the safety filter's models (global parameters).
std::vector<ObstacleModel> ObstacleModels(const Scenario& s);

/// The safety filter's configuration for a scenario's controller section
/// with `num_inputs` inputs in [u_min, u_max].
SafetyFilterConfig FilterConfigFor(const Scenario& s, int num_inputs, const Eigen::VectorXd& u_min,
                                   const Eigen::VectorXd& u_max);

/// The PoseEkf settings of a scenario's estimator and sensor sections (arm
/// and planar harnesses). Arm: isotropic R_p = noise_std^2 I, R_r =
/// rotation_noise_std^2 I, q_a, q_w isotropic. Planar (`planar`): the world is
/// the x-y plane, so z position and rotations about x and y are measured
/// exactly; they get a small variance (1e-4 m / rad standard deviation, as the
/// noiseless floor) and 1e-6 of the process noise: R_p = diag(sp^2, sp^2,
/// 1e-8), R_r = diag(1e-8, 1e-8, sr^2). sp, sr are floored at 1e-4.
PoseEkfSettings EkfSettings(const Scenario& s, bool planar);

/// The pose measurement's orientation: R(z_q) = exp([dtheta]x) R_WO (the
/// world-frame small-rotation noise dtheta), as a unit quaternion [w, x, y, z].
Eigen::Vector4d NoisyQuaternion(const Eigen::Matrix3d& R_WO, const Eigen::Vector3d& dtheta);

/// The controller's estimate from a PoseEkf predicted to t (PredictMeanAt, so
/// bit for bit the position-only estimate): X_WO, v_WO, w_WO, Sigma_p, and
/// X_WO_next extrapolated over dt. With `orientation` (the pose danger modes)
/// also Sigma_theta and Sigma_ptheta from the full prediction PredictAt(t)
/// (its Sigma_p is PredictMeanAt's, bit for bit); otherwise they are zero.
/// False (o unchanged) if the filter cannot predict to t. Allocation-free.
bool FillFromPoseEkf(const PoseEkf& ekf, double t, double dt, bool orientation, ObstacleState* o);

/// Median, p99 and max of the per-tick controller times.
StepTimes SummarizeStepTimes(const std::vector<double>& us);

/// Ground truth of every robot-primitive x obstacle-primitive pair (in
/// PairNames order): the true obstacle states at t, FCL signed distances,
/// and at ticks h_true = alpha* - beta without inflation or noise handling.
class TruthMonitor {
 public:
  TruthMonitor(const Scenario& s, const std::vector<Shape>& robot_shapes);

  /// Evaluates the obstacles at t and the distances of the robot primitives
  /// at X_WR (one per robot primitive); with `full` also dist() and h_true().
  /// Returns the smallest distance.
  double Check(double t, const std::vector<Pose>& X_WR, bool full);

  const std::vector<MotionState>& truth() const { return truth_; }
  const std::vector<double>& h_true() const { return h_true_; }
  const std::vector<double>& dist() const { return dist_; }
  int num_pairs() const { return static_cast<int>(pairs_.size()); }
  /// Per robot primitive: the smallest h_true at ticks; per obstacle: the smallest distance.
  const std::vector<double>& min_h_per_primitive() const { return min_h_prim_; }
  const std::vector<double>& min_distance_per_obstacle() const { return min_d_obs_; }
  /// Pairs with a mesh obstacle primitive: the largest (distance to the mesh
  /// - distance to its hull) seen, i.e. how conservative the hull was (m);
  /// 0 without mesh obstacles. has_meshes(): any such pair.
  double max_hull_gap() const { return max_hull_gap_; }
  bool has_meshes() const { return has_meshes_; }

 private:
  struct Pair {
    int robot = 0, obstacle = 0, primitive = 0;
    FclShape fa, fb;
    std::optional<FclShape> hull;  // fb is a mesh: its hull (the controller's shape)
  };
  const Scenario* s_;
  const std::vector<Shape>* robot_shapes_;
  std::vector<Pair> pairs_;
  std::vector<std::vector<Pose>> X_OP_;
  std::vector<MotionState> truth_;
  std::vector<double> h_true_, dist_, min_h_prim_, min_d_obs_;
  double beta_;
  double max_hull_gap_ = 0;
  bool has_meshes_ = false;
};

/// What a harness reports of its controller's tick.
struct TickStatus {
  std::string_view status, qp_status;
  double max_slack = 0;
  bool escaped = false;  ///< the command is the escape's (FilterOutput::escaped)
};

/// One robot's half of the loop.
class RobotHarness {
 public:
  virtual ~RobotHarness() = default;
  virtual const std::vector<Shape>& robot_shapes() const = 0;
  /// The log columns in front of the obstacle columns (the first is "t").
  virtual std::vector<std::string> LeadingColumns() const = 0;
  /// Names of the controller's barrier values (log columns h_ctrl_<name>).
  virtual std::vector<std::string> ValueNames() const = 0;
  /// The true world pose of every robot primitive at the plant's state.
  virtual const std::vector<Pose>& RobotPoses() = 0;
  /// Sensor and estimators at tick t (the true obstacle states at t given).
  virtual void Sense(double t, const std::vector<MotionState>& truth, RunResult* result, const RunOptions& options) = 0;
  /// The controller's computation (timed by the loop).
  virtual void Control() = 0;
  /// After the controller: its status; the command the plant gets is made finite.
  virtual TickStatus AfterControl(double t) = 0;
  // The estimate of obstacle j for the log and the estimate quality.
  virtual const ObstacleState& estimate(size_t j) const = 0;
  virtual bool has_estimate(size_t j) const = 0;        ///< an estimate from a measurement (used when estimated)
  virtual double last_accepted(size_t j) const = 0;     ///< time of the last accepted measurement; -1 before
  virtual const Eigen::Vector3d& last_measurement(size_t j) const = 0;
  /// Appends the leading columns' values of the tick t.
  virtual void AppendLeading(double t, std::vector<double>* row) const = 0;
  /// Appends the controller's barrier values.
  virtual void AppendValues(std::vector<double>* row) const = 0;
  /// Per-tick summary fields only this robot knows (max_abs_y, the goal, ...).
  virtual void UpdateSummary(double t, RunSummary* summary) = 0;
  /// Before the substeps of the period starting at t.
  virtual void StartPeriod(double /*t*/) {}
  /// Advances the plant by h to time t_next (= t + k h).
  virtual void Substep(double t_next, double h) = 0;
  /// At a substep time strictly between two ticks, after the truth check.
  virtual void BetweenTicks(double /*t*/) {}
  /// Sensor and estimator counts over the run.
  virtual MeasurementCounts Counts() const = 0;
  /// The summary fields set at the end (final_position, the arm's fields).
  virtual void Finish(const TruthMonitor& truth, RunSummary* summary) = 0;
};

/// Runs the loop of run.h with `harness` for the scenario (validated).
void RunLoop(const Scenario& s, RobotHarness& harness, const RunOptions& options, RunResult* result);

}  // namespace tvcbf::sim::internal
