#include "tvcbf/sim/motion.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <stdexcept>

#include "tvcbf/common/check.h"
#include "tvcbf/common/format.h"

namespace tvcbf::sim {
namespace {

// Entry i of a list, as the parser names it: "times.2".
std::string Entry(const std::string& list, size_t i) { return list + "." + std::to_string(i); }

}  // namespace

void Validate(const Motion& m, const std::string& where) {
  if (!m.p0.allFinite()) ThrowInputError(where + ".position", "must be finite, got " + FormatVector(m.p0));
  // The norm of the quaternion scaled by its largest |entry| (as
  // Pose::FromPositionQuaternion normalises it), so huge entries do not overflow.
  const double q_scale = m.q0.cwiseAbs().maxCoeff();
  const double q_norm = q_scale > 0 ? q_scale * (m.q0 / q_scale).norm() : 0.0;
  if (!m.q0.allFinite() || !(q_norm > 1e-12)) ThrowInputError(where + ".quaternion", "must be finite and non-zero, got " + FormatVector(m.q0));
  if (!m.velocity.allFinite()) ThrowInputError(where + ".velocity", "must be finite, got " + FormatVector(m.velocity));
  if (!m.angular_velocity.allFinite()) ThrowInputError(where + ".angular_velocity", "must be finite, got " + FormatVector(m.angular_velocity));
  if (m.type == MotionType::kWaypoints) {
    if (m.times.size() < 2) ThrowInputError(where + ".times", "needs at least 2 waypoints, got " + std::to_string(m.times.size()));
    if (m.points.size() != m.times.size()) {
      ThrowInputError(where + ".points", "must have one point per time (" + std::to_string(m.times.size()) + "), got " +
                                std::to_string(m.points.size()));
    }
    if (m.times[0] != 0) ThrowInputError(where + "." + Entry("times", 0), "must be 0, got " + FormatNumber(m.times[0]));
    for (size_t i = 0; i < m.times.size(); ++i) {
      if (!std::isfinite(m.times[i])) ThrowInputError(where + "." + Entry("times", i), "must be finite, got " + FormatNumber(m.times[i]));
      if (i > 0 && !(m.times[i] > m.times[i - 1])) {
        ThrowInputError(where + "." + Entry("times", i),
             "must be greater than the previous time " + FormatNumber(m.times[i - 1]) + ", got " + FormatNumber(m.times[i]));
      }
      if (!m.points[i].allFinite()) ThrowInputError(where + "." + Entry("points", i), "must be finite, got " + FormatVector(m.points[i]));
    }
  }
  if (m.type == MotionType::kSinusoid) {
    if (!m.amplitude.allFinite()) ThrowInputError(where + ".amplitude", "must be finite, got " + FormatVector(m.amplitude));
    if (!std::isfinite(m.frequency) || m.frequency < 0) ThrowInputError(where + ".frequency", "must be finite and >= 0, got " + FormatNumber(m.frequency));
    if (!std::isfinite(m.phase)) ThrowInputError(where + ".phase", "must be finite, got " + FormatNumber(m.phase));
  }
}

bool IsStatic(const Motion& m) {
  if (!m.angular_velocity.isZero(0)) return false;
  switch (m.type) {
    case MotionType::kConstantVelocity:
      return m.velocity.isZero(0);
    case MotionType::kWaypoints:
      for (const Eigen::Vector3d& p : m.points) {
        if (p != m.points.front()) return false;
      }
      return true;
    case MotionType::kSinusoid:
      return m.velocity.isZero(0) && (m.amplitude.isZero(0) || m.frequency == 0);
  }
  return false;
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
