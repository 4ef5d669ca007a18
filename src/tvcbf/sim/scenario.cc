#include "tvcbf/sim/scenario.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <stdexcept>

#include "tvcbf/common/check.h"
#include "tvcbf/common/format.h"

namespace tvcbf::sim {
namespace {

// Requires every entry of `v` to be finite.
void Finite(const Eigen::VectorXd& v, const std::string& field) {
  if (!v.allFinite()) ThrowInputError(field, "must be finite, got " + FormatVector(v));
}

void Positive(double v, const std::string& field) {
  if (!std::isfinite(v) || !(v > 0)) ThrowInputError(field, "must be finite and > 0, got " + FormatNumber(v));
}

void NonNegative(double v, const std::string& field) {
  if (!std::isfinite(v) || v < 0) ThrowInputError(field, "must be finite and >= 0, got " + FormatNumber(v));
}


void ValidateArm(const Scenario& s);

void Sized(const Eigen::VectorXd& v, int n, const std::string& field) {
  if (v.size() != n) ThrowInputError(field, "must have " + std::to_string(n) + " entries (one per joint), got " + std::to_string(v.size()));
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) ThrowInputError(field + "[" + std::to_string(i) + "]", "must be finite, got " + FormatNumber(v[i]));
  }
}

void ValidateArm(const Scenario& s) {
  if (s.plant == PlantType::kMujoco && !HaveMujoco()) {
    ThrowInputError("plant", "mujoco needs a tvcbf built with MuJoCo (TVCBF_WITH_MUJOCO=ON, libmujoco-dev); "
                             "this one was built without it: use plant: kinematic");
  }
  const ArmSpec& a = s.arm;
  if (!a.model) ThrowInputError("robot.model", "is required for an arm (a robot file, e.g. models/fr3/collision.yaml)");
  const int n = a.model->chain.nq();
  if (a.model->num_primitives() < 1) ThrowInputError("robot.model", "has no collision primitives");
  Sized(a.qbar, n, "robot.qbar");
  Sized(a.q0, n, "robot.q0");
  Sized(a.kp, n, "robot.kp");
  Sized(a.kd, n, "robot.kd");
  Sized(a.qdot_max, n, "robot.qdot_max");
  Sized(a.qddot_max, n, "robot.qddot_max");
  const Eigen::VectorXd lo = a.model->chain.PositionLowerLimits(), hi = a.model->chain.PositionUpperLimits();
  for (int i = 0; i < n; ++i) {
    const std::string idx = "[" + std::to_string(i) + "]";
    if (a.kp[i] < 0) ThrowInputError("robot.kp" + idx, "must be >= 0, got " + FormatNumber(a.kp[i]));
    if (a.kd[i] < 0) ThrowInputError("robot.kd" + idx, "must be >= 0, got " + FormatNumber(a.kd[i]));
    if (!(a.qdot_max[i] > 0)) ThrowInputError("robot.qdot_max" + idx, "must be > 0, got " + FormatNumber(a.qdot_max[i]));
    if (!(a.qddot_max[i] > 0)) ThrowInputError("robot.qddot_max" + idx, "must be > 0, got " + FormatNumber(a.qddot_max[i]));
    if (a.q0[i] < lo[i] || a.q0[i] > hi[i]) {
      ThrowInputError("robot.q0" + idx, "must be within the joint limits [" + FormatNumber(lo[i]) + ", " + FormatNumber(hi[i]) + "], got " + FormatNumber(a.q0[i]));
    }
    if (a.qbar[i] < lo[i] || a.qbar[i] > hi[i]) {
      ThrowInputError("robot.qbar" + idx, "must be within the joint limits [" + FormatNumber(lo[i]) + ", " + FormatNumber(hi[i]) + "], got " + FormatNumber(a.qbar[i]));
    }
  }
  Positive(a.lag, "robot.lag");
  if (!std::isfinite(a.self_collision_margin) || a.self_collision_margin < 0) {
    ThrowInputError("robot.self_collision_margin", "must be finite and >= 0, got " + FormatNumber(a.self_collision_margin));
  }
  for (size_t k = 0; k < a.self_collision_disabled.size(); ++k) {
    // Links off the chain (a gripper's fingers, say) carry no primitive: their pairs are moot.
    if (a.self_collision_disabled[k].first.empty() || a.self_collision_disabled[k].second.empty()) {
      ThrowInputError("robot.srdf", "pair " + std::to_string(k) + " must name two links");
    }
  }
  if (s.plant == PlantType::kMujoco) {
    Sized(a.servo_kp, n, "robot.servo_kp");
    Sized(a.servo_kd, n, "robot.servo_kd");
  }
  if (s.estimator.type == EstimatorType::kKalman) {
    ThrowInputError("estimator.type", "must be pose_ekf or truth for an arm (kalman estimates positions only), got kalman");
  }
  if (s.controller.type != ControllerType::kTvcbf && s.controller.type != ControllerType::kNone) {
    ThrowInputError("controller.type", "must be tvcbf or none for an arm, got " + ControllerName(s.controller));
  }
  for (size_t i = 0; i < a.model->shapes.size(); ++i) {
    if (a.model->shapes[i].type() == ShapeType::kPaddedPolygon) {
      ThrowInputError("robot.model", "primitives." + std::to_string(i) +
                                         " must not be a padded polygon for a robot primitive: " + kPaddedPolygonReason);
    }
  }
}

}  // namespace

std::string ControllerName(const ControllerSpec& c) {
  switch (c.type) {
    case ControllerType::kTvcbf: return c.dhdt == DhDtMode::kStatic ? "static_cbf" : "tvcbf";
    case ControllerType::kCircularCbf: return "circular_cbf";
    case ControllerType::kMpc: return "mpc";
    case ControllerType::kNone: return "none";
  }
  return "unknown";
}

void ValidatePlanar(const Scenario& s);

const std::vector<Shape>& RobotShapes(const Scenario& s) {
  static const std::vector<Shape> kNone;
  if (s.robot_type == RobotType::kArm) return s.arm.model ? s.arm.model->shapes : kNone;
  return s.robot.shapes;
}

void CompleteDefaults(Scenario* s) {
  ArmSpec& a = s->arm;
  if (s->robot_type != RobotType::kArm || !a.model) return;
  const Eigen::Index n = a.model->chain.nq();
  auto fill = [n](Eigen::VectorXd& v, double value) {
    if (v.size() == 0) v = Eigen::VectorXd::Constant(n, value);
  };
  if (a.q0.size() == 0) a.q0 = a.qbar;
  fill(a.kp, ArmSpec::kDefaultKp);
  fill(a.kd, ArmSpec::kDefaultKd);
  if (a.qdot_max.size() == 0) a.qdot_max = a.model->chain.VelocityLimits();
  if (a.qddot_max.size() > 0 && a.servo_kp.size() > 0 && a.servo_kd.size() > 0) return;
  // Derived from the model's inertials and effort limits (ArmSpec's comment),
  // joint by joint; the constants where the model has neither.
  Eigen::VectorXd inertia = Eigen::VectorXd::Zero(n);
  if (a.qbar.size() == n && a.qbar.allFinite()) {
    ChainData data(a.model->chain);
    ForwardKinematics(a.model->chain, data, a.qbar);
    JointInertiaDiagonal(a.model->chain, data, inertia);
  }
  const Eigen::VectorXd effort = a.model->chain.EffortLimits();
  const bool fill_acc = a.qddot_max.size() == 0, fill_kp = a.servo_kp.size() == 0, fill_kd = a.servo_kd.size() == 0;
  if (fill_acc) a.qddot_max = Eigen::VectorXd::Constant(n, ArmSpec::kDefaultQddotMax);
  if (fill_kp) a.servo_kp = Eigen::VectorXd::Constant(n, ArmSpec::kDefaultServoKp);
  if (fill_kd) a.servo_kd = Eigen::VectorXd::Constant(n, ArmSpec::kDefaultServoKd);
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!(inertia[i] > 0)) continue;  // no inertials: the constants
    const double I = inertia[i] + ArmSpec::kServoArmature;
    const double w = ArmSpec::kServoOmega;
    if (fill_kp) a.servo_kp[i] = I * w * w;
    if (fill_kd) a.servo_kd[i] = 2 * ArmSpec::kServoZeta * w * I;
    if (fill_acc && std::isfinite(effort[i])) {
      a.qddot_max[i] = std::clamp(ArmSpec::kEffortShare * effort[i] / I, ArmSpec::kMinQddotMax, ArmSpec::kMaxQddotMax);
    }
  }
}

Scenario WithDefaults(Scenario s) {
  CompleteDefaults(&s);
  return s;
}

void Validate(const Scenario& s) {
  Positive(s.dt, "dt");
  Positive(s.duration, "duration");
  if (s.plant_substeps < 1 || s.plant_substeps > 10000) {
    ThrowInputError("plant_substeps", "must be in [1, 10000], got " + std::to_string(s.plant_substeps));
  }
  if (s.duration / s.dt > 1e7) ThrowInputError("duration", "gives more than 1e7 ticks (duration / dt = " + FormatNumber(s.duration / s.dt) + ")");
  if (s.robot_type == RobotType::kArm) {
    ValidateArm(s);
  } else {
    ValidatePlanar(s);
  }
  // Obstacles.
  for (size_t j = 0; j < s.obstacles.size(); ++j) {
    const std::string w = "obstacles." + std::to_string(j);
    const ObstacleSpec& o = s.obstacles[j];
    if (o.shapes.empty()) ThrowInputError(w + ".primitives", "must list at least one primitive");
    if (!o.X_OP.empty() && o.X_OP.size() != o.shapes.size()) ThrowInputError(w + ".primitives", "poses must be given for every primitive or none");
    for (size_t i = 0; i < o.shapes.size(); ++i) {
      if (o.shapes[i].type() == ShapeType::kPaddedPolygon) {
        ThrowInputError(w + ".primitives." + std::to_string(i),
                        std::string("must not be a padded polygon: ") + kPaddedPolygonReason);
      }
    }
    Validate(o.motion, w + ".motion");
  }
  // Sensor and estimator.
  NonNegative(s.sensor.noise_std, "sensor.noise_std");
  NonNegative(s.sensor.rotation_noise_std, "sensor.rotation_noise_std");
  NonNegative(s.sensor.rate, "sensor.rate");
  for (size_t i = 0; i < s.sensor.dropouts.size(); ++i) {
    const auto [a, b] = s.sensor.dropouts[i];
    if (!std::isfinite(a) || !std::isfinite(b) || a < 0 || !(a < b)) {
      ThrowInputError("sensor.dropouts." + std::to_string(i), "must be [start, end) with 0 <= start < end, both finite, got [" +
                                                       FormatNumber(a) + ", " + FormatNumber(b) + "]");
    }
  }
  if (!(s.sensor.outlier_probability >= 0 && s.sensor.outlier_probability <= 1)) {
    ThrowInputError("sensor.outlier_probability", "must be in [0, 1], got " + FormatNumber(s.sensor.outlier_probability));
  }
  NonNegative(s.sensor.outlier_sigma, "sensor.outlier_sigma");
  if (s.sensor.delay_ticks < 0 || s.sensor.delay_ticks > 100) {
    ThrowInputError("sensor.delay_ticks", "must be in [0, 100], got " + std::to_string(s.sensor.delay_ticks));
  }
  if (s.estimator.type == EstimatorType::kTruth &&
      (!s.sensor.dropouts.empty() || s.sensor.outlier_probability > 0 || s.sensor.delay_ticks > 0)) {
    ThrowInputError("sensor", "faults (dropouts, outlier_probability, delay_ticks) need an estimator; estimator.type is truth, "
                   "which uses no measurements");
  }
  Positive(s.estimator.process_noise, "estimator.process_noise");
  Positive(s.estimator.angular_process_noise, "estimator.angular_process_noise");
  Positive(s.estimator.initial_velocity_std, "estimator.initial_velocity_std");
  Positive(s.estimator.initial_angular_velocity_std, "estimator.initial_angular_velocity_std");
  NonNegative(s.estimator.gate_chi2, "estimator.gate_chi2");
  if (s.estimator.predict_steps < 0 || s.estimator.predict_steps > 100) {
    ThrowInputError("estimator.predict_steps", "must be in [0, 100], got " + std::to_string(s.estimator.predict_steps));
  }
  Validate(s.controller.params, "controller");
  Positive(s.controller.relaxation_weight, "controller.relaxation_weight");
  Validate(s.controller.escape, "controller");
}

void ValidatePlanar(const Scenario& s) {
  if (s.plant != PlantType::kKinematic) ThrowInputError("plant", "must be kinematic for a planar robot (mujoco needs an arm)");
  // Robot.
  if (s.robot.shapes.empty()) ThrowInputError("robot.primitives", "must list at least one primitive");
  if (!s.robot.offsets.empty() && s.robot.offsets.size() != s.robot.shapes.size()) {
    ThrowInputError("robot.primitives", "offsets must be given for every primitive or none");
  }
  for (size_t i = 0; i < s.robot.offsets.size(); ++i) {
    Finite(s.robot.offsets[i], "robot.primitives." + std::to_string(i) + ".offset");
  }
  Finite(s.robot.start, "robot.start");
  for (int a = 0; a < 2; ++a) {
    const std::string idx = "[" + std::to_string(a) + "]";
    const double lo = s.robot.u_min[a], hi = s.robot.u_max[a];
    if (std::isnan(lo) || std::isnan(hi) || lo > hi || lo == std::numeric_limits<double>::infinity() ||
        hi == -std::numeric_limits<double>::infinity()) {
      ThrowInputError("robot.u_min" + idx, "must satisfy u_min <= u_max (finite or outward infinite), got u_min = " + FormatNumber(lo) +
                                    ", u_max = " + FormatNumber(hi));
    }
  }
  if (s.controller.type == ControllerType::kTvcbf && s.controller.escape.mode != EscapeMode::kNone &&
      !std::isfinite(s.controller.escape.speed)) {
    for (int a = 0; a < 2; ++a) {
      if (!std::isfinite(s.robot.u_min[a]) || !std::isfinite(s.robot.u_max[a])) {
        ThrowInputError("controller.escape_speed", "must be finite when robot.u_min / u_max are unbounded (input " +
                                                       std::to_string(a) + "), got inf");
      }
    }
  }
  // Reference.
  if (s.reference.type == ReferenceType::kConstant) {
    Finite(s.reference.u, "reference.u");
  } else {
    Finite(s.reference.goal, "reference.goal");
    Positive(s.reference.kp, "reference.kp");
    Positive(s.reference.goal_tolerance, "reference.goal_tolerance");
  }
  for (size_t i = 0; i < s.robot.shapes.size(); ++i) {
    if (s.robot.shapes[i].type() == ShapeType::kPaddedPolygon) {
      ThrowInputError("robot.primitives." + std::to_string(i),
                      std::string("must not be a padded polygon for a robot primitive: ") + kPaddedPolygonReason);
    }
  }
  if (s.controller.type == ControllerType::kCircularCbf) {
    if (s.controller.circles.size() != s.obstacles.size()) {
      ThrowInputError("controller.circles", "must give one circle cover per obstacle (" + std::to_string(s.obstacles.size()) +
                                     "), got " + std::to_string(s.controller.circles.size()));
    }
    for (size_t j = 0; j < s.controller.circles.size(); ++j) {
      Positive(s.controller.circles[j].radius, "controller.circles." + std::to_string(j) + ".radius");
      if (s.controller.circles[j].centres.empty()) {
        ThrowInputError("controller.circles." + std::to_string(j) + ".centres", "must list at least one centre");
      }
    }
    if (s.robot.shapes.size() != 1 || s.robot.shapes[0].type() != ShapeType::kSphere) {
      ThrowInputError("controller.type", "circular_cbf needs a robot made of one sphere");
    }
  }
  if (s.controller.type == ControllerType::kMpc) {
    baselines::Validate(s.controller.mpc, "controller.mpc");
    if (s.reference.type != ReferenceType::kGoal) ThrowInputError("controller.type", "mpc needs a reference with a goal");
    if (s.robot.shapes.size() != 1 || s.robot.shapes[0].type() != ShapeType::kSphere) {
      ThrowInputError("controller.type", "mpc needs a robot made of one sphere");
    }
  }
}

}  // namespace tvcbf::sim
