#pragma once
// The arm harness (the paper's FR3 loop, docs/arm.md): obstacles on prescribed
// motions, a motion-capture sensor (noisy poses at its own rate), one pose
// EKF per obstacle predicting one control period ahead, the kinematics of
// every collision primitive, and the TVCBF-QP over every primitive x obstacle
// primitive with the joint-velocity limits as U, at the control period dt;
// the plant (kinematic: first-order lag + acceleration limit; or MuJoCo) at
// dt / plant_substeps.

#include <memory>
#include <vector>

#include "tvcbf/estimation/pose_ekf.h"
#include "tvcbf/filter/safety_filter.h"
#include "tvcbf/sim/run.h"
#include "tvcbf/sim/sensor_faults.h"

namespace tvcbf::sim {

/// The controller side of the arm loop: estimators, kinematics, safety filter.
/// Allocation-free per tick after construction (with at most
/// kMaxMeasurementsPerTick measurements per tick).
class ArmController {
 public:
  /// The scenario's arm defaults are completed (CompleteDefaults) in a copy it keeps.
  explicit ArmController(const Scenario& scenario);

  /// One control tick: feeds the measurements to the estimators, predicts
  /// them to t + predict_steps dt, computes every primitive's pose and
  /// Jacobian at q, u_ref = kp (qbar - q) - kd qdot, the input bounds
  /// max(-qdot_max, g (q_min - q)) <= u <= min(qdot_max, g (q_max - q)), and
  /// the filter command.
  const FilterOutput& Step(const ArmTickInput& in);

  const std::vector<ObstacleState>& estimates() const { return obstacles_; }
  const RobotData& robot_data() const { return data_; }
  const SafetyFilter& filter() const { return filter_; }
  const Eigen::VectorXd& u_ref() const { return u_ref_; }
  int num_pairs() const { return filter_.num_pairs(); }
  /// True once obstacle j's estimator has a measurement (or for the truth estimator).
  bool has_estimate(size_t j) const { return ekf_.empty() || ekf_[j].initialized(); }
  /// Time stamp of obstacle j's last accepted measurement; -1 before the first.
  double last_accepted(size_t j) const { return last_accepted_[j]; }
  /// What the estimators did with the measurements so far (delivered,
  /// accepted, rejected_outlier, rejected_invalid).
  const internal::MeasurementCounts& measurement_counts() const { return counts_; }

 private:
  Scenario s_;
  std::shared_ptr<const RobotModel> model_;
  RobotData data_;
  SafetyFilter filter_;
  std::vector<PoseEkf> ekf_;
  std::vector<ObstacleState> obstacles_;
  std::vector<RobotPrimitiveState> robot_;
  Eigen::VectorXd u_ref_, lb_, ub_, q_min_, q_max_;
  FilterOutput none_;  ///< controller type none: u = u_ref clipped to the bounds
  std::vector<double> last_accepted_;
  internal::MeasurementCounts counts_;
};

/// Runs a validated arm scenario (RunScenario dispatches here).
RunResult RunArmScenario(const Scenario& scenario, const RunOptions& options = {});

/// The arm's plant: integrates the commanded joint velocity.
class ArmPlant {
 public:
  virtual ~ArmPlant() = default;
  /// Advances by h seconds with the command u (joint velocities).
  virtual void Step(double h, const Eigen::VectorXd& u) = 0;
  /// Places the obstacles (a dynamic plant shows them as mocap bodies).
  virtual void SetObstacles(const std::vector<MotionState>& /*truth*/) {}
  virtual const Eigen::VectorXd& q() const = 0;
  virtual const Eigen::VectorXd& qdot() const = 0;
};

/// qddot = clamp((u - qdot) / lag, +-qddot_max), semi-implicit Euler, joint
/// positions clamped to their limits (the velocity into a limit is zeroed).
std::unique_ptr<ArmPlant> MakeKinematicArmPlant(const Scenario& scenario);
/// MuJoCo 2.2 plant (mujoco_plant.cc); throws std::runtime_error when tvcbf
/// was built without MuJoCo.
std::unique_ptr<ArmPlant> MakeMujocoArmPlant(const Scenario& scenario);
/// The self-collision pairs of an arm (ArmSpec::self_collision): primitives
/// whose frames are two or more joints apart, minus the SRDF-disabled link
/// pairs and the pairs closer than self_collision_margin (FCL distance) at
/// qbar (or self_collision_q); empty when self_collision is off. Indices
/// into model->shapes.
std::vector<SelfCollisionPair> SelfCollisionPairs(const ArmSpec& arm);

/// The MJCF the MuJoCo plant builds for a scenario (for inspection).
std::string MujocoModelXml(const Scenario& scenario);
/// World pose of every chain frame in the generated MuJoCo model at q (a
/// cross-check of the MJCF against ForwardKinematics); throws
/// std::runtime_error without MuJoCo.
std::vector<Pose> MujocoFramePoses(const Scenario& scenario, const Eigen::VectorXd& q);
/// The diagonal of MuJoCo's joint-space inertia matrix of the generated
/// model at q (armature included; a cross-check of JointInertiaDiagonal);
/// throws std::runtime_error without MuJoCo.
Eigen::VectorXd MujocoMassMatrixDiagonal(const Scenario& scenario, const Eigen::VectorXd& q);

}  // namespace tvcbf::sim
