#pragma once
// Small pieces shared by the planar and the arm harnesses (internal).

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include "tvcbf/filter/safety_filter.h"
#include "tvcbf/sim/planar_sim.h"

namespace tvcbf::sim::internal {

/// World pose of an obstacle primitive placed at X_OP in the obstacle frame.
inline Pose PrimitivePose(const Pose& X_WO, const Pose& X_OP) {
  return Pose(X_WO.ToWorld(X_OP.p_WB), X_WO.R_WB * X_OP.R_WB);
}

/// Linearly interpolated quantile q in [0, 1] (0 for an empty sample).
inline double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const size_t i = static_cast<size_t>(std::floor(pos));
  const size_t j = std::min(i + 1, v.size() - 1);
  return v[i] + (pos - i) * (v[j] - v[i]);
}

/// Median, p99 and max of the per-tick controller times.
inline StepTimes SummarizeStepTimes(const std::vector<double>& us) {
  StepTimes t;
  t.median = Quantile(us, 0.5);
  t.p99 = Quantile(us, 0.99);
  t.max = us.empty() ? 0 : *std::max_element(us.begin(), us.end());
  return t;
}

/// The scenario's obstacles as the safety filter's models (global parameters).
inline std::vector<ObstacleModel> ObstacleModels(const Scenario& s) {
  std::vector<ObstacleModel> m;
  for (const ObstacleSpec& o : s.obstacles) m.push_back(ObstacleModel{o.shapes, o.X_OP, std::nullopt});
  return m;
}

}  // namespace tvcbf::sim::internal
