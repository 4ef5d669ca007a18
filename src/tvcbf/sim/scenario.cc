#include "tvcbf/sim/scenario.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace tvcbf::sim {
namespace {

std::string Str(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

[[noreturn]] void Fail(const std::string& field, const std::string& what) {
  throw std::invalid_argument(field + " " + what);
}

void Positive(double v, const std::string& field) {
  if (!std::isfinite(v) || !(v > 0)) Fail(field, "must be finite and > 0, got " + Str(v));
}

void NonNegative(double v, const std::string& field) {
  if (!std::isfinite(v) || v < 0) Fail(field, "must be finite and >= 0, got " + Str(v));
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

void Validate(const Scenario& s) {
  Positive(s.dt, "dt");
  Positive(s.duration, "duration");
  if (s.plant_substeps < 1 || s.plant_substeps > 10000) {
    Fail("plant_substeps", "must be in [1, 10000], got " + std::to_string(s.plant_substeps));
  }
  if (s.duration / s.dt > 1e7) Fail("duration", "gives more than 1e7 ticks (duration / dt = " + Str(s.duration / s.dt) + ")");
  // Robot.
  if (s.robot.shapes.empty()) Fail("robot.primitives", "must list at least one primitive");
  if (!s.robot.offsets.empty() && s.robot.offsets.size() != s.robot.shapes.size()) {
    Fail("robot.primitives", "offsets must be given for every primitive or none");
  }
  for (size_t i = 0; i < s.robot.offsets.size(); ++i) {
    if (!s.robot.offsets[i].allFinite()) Fail("robot.primitives." + std::to_string(i) + ".offset", "must be finite");
  }
  if (!s.robot.start.allFinite()) Fail("robot.start", "must be finite");
  for (int a = 0; a < 2; ++a) {
    const std::string idx = "[" + std::to_string(a) + "]";
    const double lo = s.robot.u_min[a], hi = s.robot.u_max[a];
    if (std::isnan(lo) || std::isnan(hi) || lo > hi || lo == std::numeric_limits<double>::infinity() ||
        hi == -std::numeric_limits<double>::infinity()) {
      Fail("robot.u_min" + idx, "must satisfy u_min <= u_max (finite or outward infinite), got u_min = " + Str(lo) +
                                    ", u_max = " + Str(hi));
    }
  }
  // Reference.
  if (s.reference.type == ReferenceType::kConstant) {
    if (!s.reference.u.allFinite()) Fail("reference.u", "must be finite");
  } else {
    if (!s.reference.goal.allFinite()) Fail("reference.goal", "must be finite");
    Positive(s.reference.kp, "reference.kp");
    Positive(s.reference.goal_tolerance, "reference.goal_tolerance");
  }
  // Obstacles.
  for (size_t j = 0; j < s.obstacles.size(); ++j) {
    const std::string w = "obstacles." + std::to_string(j);
    const ObstacleSpec& o = s.obstacles[j];
    if (o.shapes.empty()) Fail(w + ".primitives", "must list at least one primitive");
    if (!o.X_OP.empty() && o.X_OP.size() != o.shapes.size()) Fail(w + ".primitives", "poses must be given for every primitive or none");
    for (const Shape& sh : o.shapes) {
      if (sh.type() == ShapeType::kPaddedPolygon) {
        Fail(w + ".primitives", "padded polygons have no FCL form for the ground truth; use a polytope");
      }
    }
    Validate(o.motion, w + ".motion");
  }
  for (const Shape& sh : s.robot.shapes) {
    if (sh.type() == ShapeType::kPaddedPolygon) {
      Fail("robot.primitives", "padded polygons have no FCL form for the ground truth; use a polytope");
    }
  }
  // Sensor and estimator.
  NonNegative(s.sensor.noise_std, "sensor.noise_std");
  Positive(s.estimator.process_noise, "estimator.process_noise");
  Positive(s.estimator.initial_velocity_std, "estimator.initial_velocity_std");
  NonNegative(s.estimator.gate_chi2, "estimator.gate_chi2");
  if (s.estimator.predict_steps < 0 || s.estimator.predict_steps > 100) {
    Fail("estimator.predict_steps", "must be in [0, 100], got " + std::to_string(s.estimator.predict_steps));
  }
  // Controller.
  Validate(s.controller.params, "controller");
  Positive(s.controller.relaxation_weight, "controller.relaxation_weight");
  if (s.controller.type == ControllerType::kCircularCbf) {
    if (s.controller.circles.size() != s.obstacles.size()) {
      Fail("controller.circles", "must give one circle cover per obstacle (" + std::to_string(s.obstacles.size()) +
                                     "), got " + std::to_string(s.controller.circles.size()));
    }
    for (size_t j = 0; j < s.controller.circles.size(); ++j) {
      Positive(s.controller.circles[j].radius, "controller.circles." + std::to_string(j) + ".radius");
      if (s.controller.circles[j].centres.empty()) {
        Fail("controller.circles." + std::to_string(j) + ".centres", "must list at least one centre");
      }
    }
    if (s.robot.shapes.size() != 1 || s.robot.shapes[0].type() != ShapeType::kSphere) {
      Fail("controller.type", "circular_cbf needs a robot made of one sphere");
    }
  }
  if (s.controller.type == ControllerType::kMpc) {
    baselines::Validate(s.controller.mpc, "controller.mpc");
    if (s.reference.type != ReferenceType::kGoal) Fail("controller.type", "mpc needs a reference with a goal");
    if (s.robot.shapes.size() != 1 || s.robot.shapes[0].type() != ShapeType::kSphere) {
      Fail("controller.type", "mpc needs a robot made of one sphere");
    }
  }
}

}  // namespace tvcbf::sim
