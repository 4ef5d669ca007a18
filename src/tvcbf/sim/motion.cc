#include "tvcbf/sim/motion.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <stdexcept>

namespace tvcbf::sim {
namespace {

[[noreturn]] void Fail(const std::string& where, const std::string& field, const std::string& what) {
  throw std::invalid_argument(where + "." + field + " " + what);
}

// The shortest of %.15g, %.16g, %.17g that reads back as v (so 0.1 prints
// as 0.1, not 0.10000000000000001); nan and +-inf as nan, inf, -inf.
std::string Str(double v) {
  if (std::isnan(v)) return "nan";
  char buf[32];
  for (int precision = 15; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, v);
    if (precision == 17 || std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

// [a,b,c], as the parser shows a vector it was given.
std::string Str(const Eigen::Vector3d& v) { return "[" + Str(v[0]) + "," + Str(v[1]) + "," + Str(v[2]) + "]"; }
std::string Str(const Eigen::Vector4d& v) {
  return "[" + Str(v[0]) + "," + Str(v[1]) + "," + Str(v[2]) + "," + Str(v[3]) + "]";
}

// Entry i of a list, as the parser names it: "times.2".
std::string Entry(const std::string& list, size_t i) { return list + "." + std::to_string(i); }

}  // namespace

void Validate(const Motion& m, const std::string& where) {
  if (!m.p0.allFinite()) Fail(where, "position", "must be finite, got " + Str(m.p0));
  // The norm of the quaternion scaled by its largest |entry| (as
  // Pose::FromPositionQuaternion normalises it), so huge entries do not overflow.
  const double q_scale = m.q0.cwiseAbs().maxCoeff();
  const double q_norm = q_scale > 0 ? q_scale * (m.q0 / q_scale).norm() : 0.0;
  if (!m.q0.allFinite() || !(q_norm > 1e-12)) Fail(where, "quaternion", "must be finite and non-zero, got " + Str(m.q0));
  if (!m.velocity.allFinite()) Fail(where, "velocity", "must be finite, got " + Str(m.velocity));
  if (!m.angular_velocity.allFinite()) Fail(where, "angular_velocity", "must be finite, got " + Str(m.angular_velocity));
  if (m.type == MotionType::kWaypoints) {
    if (m.times.size() < 2) Fail(where, "times", "needs at least 2 waypoints, got " + std::to_string(m.times.size()));
    if (m.points.size() != m.times.size()) {
      Fail(where, "points", "must have one point per time (" + std::to_string(m.times.size()) + "), got " +
                                std::to_string(m.points.size()));
    }
    if (m.times[0] != 0) Fail(where, Entry("times", 0), "must be 0, got " + Str(m.times[0]));
    for (size_t i = 0; i < m.times.size(); ++i) {
      if (!std::isfinite(m.times[i])) Fail(where, Entry("times", i), "must be finite, got " + Str(m.times[i]));
      if (i > 0 && !(m.times[i] > m.times[i - 1])) {
        Fail(where, Entry("times", i),
             "must be greater than the previous time " + Str(m.times[i - 1]) + ", got " + Str(m.times[i]));
      }
      if (!m.points[i].allFinite()) Fail(where, Entry("points", i), "must be finite, got " + Str(m.points[i]));
    }
  }
  if (m.type == MotionType::kSinusoid) {
    if (!m.amplitude.allFinite()) Fail(where, "amplitude", "must be finite, got " + Str(m.amplitude));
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
  s.X_WO = Pose(p, ExpSO3(t * m.angular_velocity) * X0.rotation());
  s.w_WO = m.angular_velocity;
  return s;
}

}  // namespace tvcbf::sim
