#pragma once
// A planar experiment, as data: the robot, the obstacles and their motion,
// the sensor, the estimator, the controller, the clock. Scenario files
// (YAML, docs/scenarios.md) are parsed into this struct by the io module;
// the rest of the library reads no files.
//
// The robot is either the paper's planar single integrator
// (eq:circle_robot_dyn): p_dot = [u_x, u_y, 0], u in U = [u_min, u_max]
// (components may be infinite), primitives at fixed offsets that do not
// rotate; or a serial arm (a RobotModel: URDF chain + collision primitives)
// under joint-velocity control qdot_cmd = u, |u| <= qdot_max, on a
// kinematic or a MuJoCo plant (docs/arm.md).

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "tvcbf/baselines/mpc.h"
#include "tvcbf/barrier/barrier.h"
#include "tvcbf/estimation/defaults.h"
#include "tvcbf/filter/cbf_qp.h"
#include "tvcbf/filter/escape.h"
#include "tvcbf/common/enum_names.h"
#include "tvcbf/geometry/shape.h"
#include "tvcbf/geometry/triangle_mesh.h"
#include "tvcbf/kinematics/serial_chain.h"
#include "tvcbf/sim/motion.h"

namespace tvcbf::sim {

struct RobotSpec {
  std::vector<Shape> shapes;            ///< primitives (>= 1)
  std::vector<Eigen::Vector3d> offsets;  ///< per primitive, in the robot frame; empty: all at the origin
  Eigen::Vector3d start = Eigen::Vector3d::Zero();
  Eigen::Vector2d u_min = Eigen::Vector2d::Constant(-1), u_max = Eigen::Vector2d::Constant(1);
};

enum class RobotType { kPlanar, kArm };

/// A serial arm under joint-velocity control (the paper's FR3 loop). The
/// per-joint vectors left empty take their defaults (CompleteDefaults, which
/// RunScenario and the scenario loader call): one value for every joint.
struct ArmSpec {
  static constexpr double kDefaultKp = 1.0;          ///< 1/s
  static constexpr double kDefaultKd = 0.0;
  // Defaults of qddot_max and the servo gains for a model without inertials
  // or effort limits. With them, CompleteDefaults derives per-joint values
  // from I_i, the diagonal of the joint-space inertia M(qbar) plus the MuJoCo
  // plant's armature (kServoArmature): servo_kp = I w^2, servo_kd = 2 zeta w I
  // (a critically damped second-order servo of natural frequency w =
  // kServoOmega), qddot_max = clamp(kEffortShare effort / I, kMinQddotMax,
  // kMaxQddotMax) (the share of the effort left after gravity, over the inertia).
  static constexpr double kDefaultQddotMax = 10.0;   ///< rad/s^2
  static constexpr double kDefaultServoKp = 400.0;   ///< N m / rad
  static constexpr double kDefaultServoKd = 40.0;    ///< N m s / rad
  static constexpr double kServoOmega = 20.0;        ///< rad/s
  static constexpr double kServoZeta = 1.0;
  static constexpr double kServoArmature = 0.1;      ///< kg m^2 (the MJCF joints' armature)
  static constexpr double kEffortShare = 0.5;
  static constexpr double kMinQddotMax = 1.0, kMaxQddotMax = 20.0;  ///< rad/s^2
  static constexpr double kDefaultSelfCollisionMargin = 0.01;  ///< m

  std::string model_file;                    ///< the robot file it was loaded from (for the record)
  std::shared_ptr<const RobotModel> model;   ///< loaded by the io module
  Eigen::VectorXd q0;                        ///< initial configuration (empty: qbar)
  Eigen::VectorXd qbar;                      ///< nominal configuration of the PD reference (required)
  Eigen::VectorXd kp, kd;                    ///< u_ref = kp (qbar - q) - kd qdot (diagonal gains; empty: kDefaultKp, kDefaultKd)
  Eigen::VectorXd qdot_max;                  ///< U = [-qdot_max, qdot_max] (empty: the model's velocity limits)
  Eigen::VectorXd qddot_max;                 ///< plant acceleration limit (empty: kDefaultQddotMax)
  double lag = 0.03;                         ///< kinematic plant: first-order lag time constant (s)
  /// Joint-position limits enter U as velocity bounds
  /// g (q_min - q) <= u <= g (q_max - q) (a CBF on each limit), g in 1/s.
  double joint_limit_gain = 5.0;
  /// MuJoCo plant: the joint-velocity servo tau = servo_kp (q_target - q) +
  /// servo_kd (qdot_cmd - qdot) + gravity/Coriolis compensation, clamped to
  /// the effort limits; q_target integrates qdot_cmd (empty: kDefaultServoKp, kDefaultServoKd).
  Eigen::VectorXd servo_kp, servo_kd;
  /// Self-collision rows (SafetyFilterConfig::self_pairs) between primitives
  /// two or more joints apart on the chain, except the link pairs of
  /// self_collision_disabled (an SRDF's <disable_collisions>) and the pairs
  /// closer than self_collision_margin (m, FCL distance) at qbar
  /// (SelfCollisionPairs, arm_sim.h).
  bool self_collision = true;
  double self_collision_margin = kDefaultSelfCollisionMargin;
  Eigen::VectorXd self_collision_q;  ///< where the margin is checked (empty: qbar)
  std::vector<std::pair<std::string, std::string>> self_collision_disabled;  ///< link names (links off the chain are ignored)
};

inline constexpr EnumNames<RobotType, 2> kRobotTypeNames{{{RobotType::kPlanar, "planar"}, {RobotType::kArm, "arm"}}};
constexpr const auto& NamesOf(RobotType) { return kRobotTypeNames; }

enum class PlantType {
  kKinematic,  ///< planar: exact integrator; arm: first-order lag + acceleration limit
  kMujoco,     ///< arm only: MuJoCo rigid-body dynamics with the joint-velocity servo
};

inline constexpr EnumNames<PlantType, 2> kPlantTypeNames{{{PlantType::kKinematic, "kinematic"}, {PlantType::kMujoco, "mujoco"}}};
constexpr const auto& NamesOf(PlantType) { return kPlantTypeNames; }

enum class ReferenceType {
  kConstant,  ///< u_ref = u (the moving-circles runs)
  kGoal,      ///< u_ref = kp (goal - p) (the rectangle runs' P controller)
};

inline constexpr EnumNames<ReferenceType, 2> kReferenceTypeNames{{{ReferenceType::kConstant, "constant"}, {ReferenceType::kGoal, "goal"}}};
constexpr const auto& NamesOf(ReferenceType) { return kReferenceTypeNames; }

struct ReferenceSpec {
  ReferenceType type = ReferenceType::kConstant;
  Eigen::Vector2d u = Eigen::Vector2d::Zero();
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();
  double kp = 2.0;
  double goal_tolerance = 0.1;  ///< m: the goal counts as reached within this distance
};

struct ObstacleSpec {
  std::string name;
  std::vector<Shape> shapes;  ///< primitives (>= 1)
  std::vector<Pose> X_OP;     ///< per primitive, in the obstacle frame; empty: all at the origin
  /// Per primitive (or empty): the mesh a polytope primitive is the convex
  /// hull of, in the primitive's body frame. The controller uses the hull;
  /// the ground truth (FCL) uses the mesh itself.
  std::vector<std::shared_ptr<const TriangleMesh>> meshes;
  Motion motion;
};

enum class SensorFrame {
  kWorld,  ///< z = p_o + n
  kRobot,  ///< egocentric: z = R_WR^T (p_o - p_r) + n (R_WR = I for the planar robot)
};

inline constexpr EnumNames<SensorFrame, 2> kSensorFrameNames{{{SensorFrame::kWorld, "world"}, {SensorFrame::kRobot, "robot"}}};
constexpr const auto& NamesOf(SensorFrame) { return kSensorFrameNames; }

struct SensorSpec {
  double noise_std = 0;  ///< m, standard deviation of the position noise (planar: x and y, z exact; arm: x, y, z)
  SensorFrame frame = SensorFrame::kWorld;
  double rotation_noise_std = 0;  ///< rad, world-frame small-rotation noise on the orientation (pose_ekf)
  double rate = 0;                ///< Hz; 0: one measurement per control tick
  // Faults (docs/safety.md). A fault's random draws come from their own
  // generator, so adding a fault leaves the noise of the other measurements
  // unchanged.
  /// [start, end) intervals (s) in which no measurement arrives.
  std::vector<std::pair<double, double>> dropouts;
  double outlier_probability = 0;  ///< per measurement: probability of an outlier
  /// An outlier's position is displaced by outlier_sigma * noise_std in a
  /// uniformly random direction (planar: in the x-y plane).
  double outlier_sigma = 10;
  /// A measurement taken at t reaches the estimator at t + delay_ticks * dt,
  /// stamped with t (the estimator fuses it at its true time and predicts).
  int delay_ticks = 0;
};

enum class EstimatorType {
  kKalman,   ///< CvKalmanFilter (constant velocity) on the measured position; orientation from the truth
  kPoseEkf,  ///< PoseEkf (quaternion EKF, constant velocity and angular velocity) on the measured pose
  kTruth,    ///< the true pose and twist (no sensor, no estimator)
};

inline constexpr EnumNames<EstimatorType, 3> kEstimatorTypeNames{{{EstimatorType::kKalman, "kalman"}, {EstimatorType::kPoseEkf, "pose_ekf"}, {EstimatorType::kTruth, "truth"}}};
constexpr const auto& NamesOf(EstimatorType) { return kEstimatorTypeNames; }

struct EstimatorSpec {
  EstimatorType type = EstimatorType::kKalman;
  /// q, m^2/s^3, per axis (planar kalman: x, y; z gets 1e-6 of it)
  double process_noise = estimation_defaults::kProcessNoise;
  double angular_process_noise = estimation_defaults::kAngularProcessNoise;  ///< pose_ekf: rad^2/s^3 per axis
  double initial_angular_velocity_std = estimation_defaults::kInitialAngularVelocityStd;  ///< pose_ekf: rad/s
  double initial_velocity_std = estimation_defaults::kInitialVelocityStd;                 ///< m/s
  double gate_chi2 = 0;                 ///< 0: no gating
  /// The estimate handed to the controller is predicted this many control
  /// periods ahead (the paper's FR3 loop predicts one step).
  int predict_steps = 1;
};

enum class ControllerType {
  kTvcbf,        ///< our diffOpt TVCBF-QP (static CBF: dhdt = kStatic)
  kCircularCbf,  ///< the circles baseline (docs/baselines.md)
  kMpc,          ///< the MPC baseline (docs/baselines.md)
  kNone,         ///< u = u_ref clipped to U (no safety filter)
};

inline constexpr EnumNames<ControllerType, 4> kControllerTypeNames{{{ControllerType::kTvcbf, "tvcbf"}, {ControllerType::kCircularCbf, "circular_cbf"}, {ControllerType::kMpc, "mpc"}, {ControllerType::kNone, "none"}}};
constexpr const auto& NamesOf(ControllerType) { return kControllerTypeNames; }

struct CircleCover {
  double radius = 0.5;
  std::vector<Eigen::Vector3d> centres;  ///< in the obstacle frame
};

struct ControllerSpec {
  ControllerType type = ControllerType::kTvcbf;
  BarrierParams params;  ///< gamma, beta, k, b, gamma2
  DhDtMode dhdt = DhDtMode::kAnalytic;
  DangerMode danger = DangerMode::kPaper;
  InflationMode inflation = InflationMode::kRightHandSide;
  ClassKMode class_k = ClassKMode::kLinear;    ///< kTvcbf: SafetyFilterConfig::class_k (docs/spinning.md)
  RotationMode rotation = RotationMode::kFull;  ///< kTvcbf: SafetyFilterConfig::rotation (docs/spinning.md)
  double relaxation_weight = 1e6;
  /// kTvcbf and kCircularCbf: what an infeasible tick solves (tvcbf/filter/cbf_qp.h).
  RelaxationMode relaxation = RelaxationMode::kHardBounds;
  bool cull_far_pairs = true;  ///< kTvcbf: SafetyFilterConfig::cull_far_pairs
  EscapeSettings escape;       ///< kTvcbf: SafetyFilterConfig::escape (controller.escape, escape_*)
  std::vector<CircleCover> circles;  ///< kCircularCbf: one per obstacle
  baselines::MpcSettings mpc;        ///< kMpc
};

/// Why a run rejects a padded-polygon primitive (robot, planar or arm, and
/// obstacles): the one reason of the loader's and Validate's messages.
inline constexpr const char* kPaddedPolygonReason =
    "every run checks contact with FCL, which has no padded polygon (use a polytope or a capsule)";

struct Scenario {
  std::string name;
  std::string description;
  double dt = 0.01;          ///< control period (s)
  int plant_substeps = 10;   ///< plant integration steps per control period
  double duration = 5.0;     ///< s
  std::uint64_t seed = 1;
  RobotType robot_type = RobotType::kPlanar;
  PlantType plant = PlantType::kKinematic;
  RobotSpec robot;  ///< planar robot
  ArmSpec arm;      ///< arm (robot_type kArm)
  ReferenceSpec reference;
  std::vector<ObstacleSpec> obstacles;
  SensorSpec sensor;
  EstimatorSpec estimator;
  ControllerSpec controller;
};

/// True when tvcbf was built with MuJoCo (TVCBF_WITH_MUJOCO); without it,
/// Validate rejects plant: mujoco.
bool HaveMujoco();

/// Fills what a scenario leaves to its defaults: an arm's empty per-joint
/// vectors (ArmSpec) once its model is set. Idempotent.
void CompleteDefaults(Scenario* scenario);
/// A copy with the defaults filled.
Scenario WithDefaults(Scenario scenario);

/// Throws std::invalid_argument naming the field and value.
void Validate(const Scenario& scenario);

std::string ControllerName(const ControllerSpec& controller);

/// The robot's collision primitives (planar robot or arm model).
const std::vector<Shape>& RobotShapes(const Scenario& scenario);  ///< "tvcbf", "static_cbf", "circular_cbf", "mpc", "none"

}  // namespace tvcbf::sim
