#include "tvcbf/sim/motion.h"

#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace tvcbf::sim {
namespace {

[[noreturn]] void Fail(const std::string& where, const std::string& field, const std::string& what) {
  throw std::invalid_argument(where + "." + field + " " + what);
}

std::string Str(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

}  // namespace

void Validate(const Motion& m, const std::string& where) {
  if (!m.p0.allFinite()) Fail(where, "position", "must be finite");
  if (!m.q0.allFinite() || !(m.q0.norm() > 1e-12)) Fail(where, "quaternion", "must be finite and non-zero");
  if (!m.velocity.allFinite()) Fail(where, "velocity", "must be finite");
  if (!m.angular_velocity.allFinite()) Fail(where, "angular_velocity", "must be finite");
  if (m.type == MotionType::kWaypoints) {
    if (m.times.size() < 2) Fail(where, "times", "needs at least 2 waypoints, got " + std::to_string(m.times.size()));
    if (m.points.size() != m.times.size()) {
      Fail(where, "points", "must have one point per time (" + std::to_string(m.times.size()) + "), got " +
                                std::to_string(m.points.size()));
    }
    if (m.times[0] != 0) Fail(where, "times[0]", "must be 0, got " + Str(m.times[0]));
    for (size_t i = 0; i < m.times.size(); ++i) {
      if (!std::isfinite(m.times[i])) Fail(where, "times[" + std::to_string(i) + "]", "must be finite");
      if (i > 0 && !(m.times[i] > m.times[i - 1])) {
        Fail(where, "times[" + std::to_string(i) + "]",
             "must be greater than the previous time " + Str(m.times[i - 1]) + ", got " + Str(m.times[i]));
      }
      if (!m.points[i].allFinite()) Fail(where, "points[" + std::to_string(i) + "]", "must be finite");
    }
  }
  if (m.type == MotionType::kSinusoid) {
    if (!m.amplitude.allFinite()) Fail(where, "amplitude", "must be finite");
    if (!std::isfinite(m.frequency) || m.frequency < 0) Fail(where, "frequency", "must be finite and >= 0, got " + Str(m.frequency));
    if (!std::isfinite(m.phase)) Fail(where, "phase", "must be finite, got " + Str(m.phase));
  }
}

MotionState Evaluate(const Motion& m, double t) {
  MotionState s;
  Eigen::Vector3d p = m.p0;
  switch (m.type) {
    case MotionType::kConstantVelocity:
      p = m.p0 + t * m.velocity;
      s.v_WO = m.velocity;
      break;
    case MotionType::kWaypoints: {
      const size_t n = m.times.size();
      if (t < m.times[0]) {
        p = m.points[0];
      } else if (t >= m.times[n - 1]) {
        p = m.points[n - 1];
      } else {
        size_t i = 1;
        while (m.times[i] < t) ++i;
        const double dt = m.times[i] - m.times[i - 1];
        const double a = (t - m.times[i - 1]) / dt;
        p = (1 - a) * m.points[i - 1] + a * m.points[i];
        s.v_WO = (m.points[i] - m.points[i - 1]) / dt;
      }
      break;
    }
    case MotionType::kSinusoid: {
      const double w = 2 * std::numbers::pi * m.frequency;
      p = m.p0 + t * m.velocity + m.amplitude * std::sin(w * t + m.phase);
      s.v_WO = m.velocity + m.amplitude * (w * std::cos(w * t + m.phase));
      break;
    }
  }
  const Pose X0 = Pose::FromPositionQuaternion(Eigen::Vector3d::Zero(), m.q0);
  s.X_WO = Pose(p, ExpSO3(t * m.angular_velocity) * X0.R_WB);
  s.w_WO = m.angular_velocity;
  return s;
}

}  // namespace tvcbf::sim
