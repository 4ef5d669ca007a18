#include "tvcbf/sim/sensor_faults.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

namespace tvcbf::sim::internal {

void MeasurementCounts::Count(MeasurementStatus status) {
  ++delivered;
  switch (status) {
    case MeasurementStatus::kAccepted: ++accepted; break;
    case MeasurementStatus::kRejectedOutlier: ++rejected_outlier; break;
    default: ++rejected_invalid; break;
  }
}

std::map<std::string, int> MeasurementCounts::ToMap() const {
  return {{"taken", taken},       {"dropped", dropped},   {"outliers", outliers},
          {"delivered", delivered}, {"accepted", accepted}, {"rejected_outlier", rejected_outlier},
          {"rejected_invalid", rejected_invalid}};
}

SensorFaults::SensorFaults(const SensorSpec& spec, double dt, std::uint64_t seed)
    : spec_(spec), delay_(spec.delay_ticks * dt), rng_(seed ^ 0x5eb50f4a17c0ffeeULL) {}

bool SensorFaults::Dropped(double t) const {
  for (const auto& [a, b] : spec_.dropouts) {
    if (t >= a - 1e-12 && t < b - 1e-12) return true;
  }
  return false;
}

bool SensorFaults::Admit(double t, const Eigen::Vector3d& outlier, MeasurementCounts* counts) const {
  ++counts->taken;
  if (Dropped(t)) {
    ++counts->dropped;
    return false;
  }
  if (any_outliers() && outlier.squaredNorm() > 0) ++counts->outliers;
  return true;
}

Eigen::Vector3d SensorFaults::Outlier(bool planar) {
  if (spec_.outlier_probability <= 0) return Eigen::Vector3d::Zero();
  const double u = uniform_(rng_);
  Eigen::Vector3d d(normal_(rng_), normal_(rng_), planar ? 0.0 : normal_(rng_));
  if (u >= spec_.outlier_probability) return Eigen::Vector3d::Zero();
  const double n = d.norm();
  d = n > 0 ? Eigen::Vector3d(d / n) : Eigen::Vector3d::UnitX();
  return spec_.outlier_sigma * spec_.noise_std * d;
}

void EstimateQuality::Add(const Eigen::Vector3d& p_est, const Eigen::Matrix3d& Sigma, const Eigen::Vector3d& p_true) {
  const Eigen::Vector3d e = p_est - p_true;
  max_error_ = std::max(max_error_, e.norm());
  const double d2 = MahalanobisSq(e, Sigma);
  if (d2 >= 0) {
    ++n_;
    inside_ += d2 <= k2_;
  }
}

double LargestStd(const Eigen::Matrix3d& Sigma) {
  if (!Sigma.allFinite()) return std::nan("");
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(Sigma, Eigen::EigenvaluesOnly);
  return std::sqrt(std::max(0.0, es.eigenvalues()[2]));
}

double MahalanobisSq(const Eigen::Vector3d& e, const Eigen::Matrix3d& Sigma) {
  const Eigen::LLT<Eigen::Matrix3d> llt(Sigma);
  if (llt.info() != Eigen::Success || !Sigma.allFinite()) return -1;
  return e.dot(llt.solve(e));
}

}  // namespace tvcbf::sim::internal
