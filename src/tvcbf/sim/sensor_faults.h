#pragma once
// Sensor faults shared by the planar and the arm harnesses (docs/safety.md):
// dropouts (no measurement in given time intervals), outliers (a measurement
// displaced by outlier_sigma * noise_std in a random direction, with a given
// probability) and delay (a measurement reaches the estimator delay_ticks
// control periods after it was taken, stamped with the time it was taken).
//
// The fault draws use their own generator, seeded from the run's seed, so a
// scenario with and without faults sees the same measurement noise on the
// measurements that are delivered unchanged.

#include <cstdint>
#include <deque>
#include <map>
#include <random>
#include <string>

#include <Eigen/Core>

#include "tvcbf/estimation/cv_kalman.h"
#include "tvcbf/sim/scenario.h"

namespace tvcbf::sim::internal {

/// Per-run measurement bookkeeping (RunSummary::measurement_counts).
struct MeasurementCounts {
  int taken = 0;             ///< measurements the sensor took
  int dropped = 0;           ///< taken inside a dropout interval: never delivered
  int outliers = 0;          ///< delivered with an injected outlier
  int delivered = 0;         ///< reached the estimator
  int accepted = 0;          ///< used by the estimator
  int rejected_outlier = 0;  ///< rejected by the estimator's Mahalanobis gate
  int rejected_invalid = 0;  ///< rejected as invalid or out of order
  void Count(MeasurementStatus status);
  std::map<std::string, int> ToMap() const;
};

class SensorFaults {
 public:
  SensorFaults(const SensorSpec& spec, double dt, std::uint64_t seed);

  /// True if a measurement taken at t is lost.
  bool Dropped(double t) const;
  /// The outlier displacement for the next measurement (zero for a normal
  /// one); planar: in the x-y plane. Always consumes the same number of draws.
  Eigen::Vector3d Outlier(bool planar);
  /// Books a measurement taken at t with the outlier displacement drawn for
  /// it (Outlier) in `counts` (taken, dropped, outliers); false if it is lost.
  bool Admit(double t, const Eigen::Vector3d& outlier, MeasurementCounts* counts) const;
  /// Delivery time of a measurement taken at t.
  double DeliveryTime(double t) const { return t + delay_; }
  bool any_outliers() const { return spec_.outlier_probability > 0; }

 private:
  SensorSpec spec_;
  double delay_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  std::normal_distribution<double> normal_{0.0, 1.0};
};

/// Measurements in flight: pushed when taken, popped when due (FIFO: every
/// measurement has the same delay).
template <typename M>
class DelayLine {
 public:
  void Push(double due, const M& m) { q_.push_back({due, m}); }
  /// Calls f(m) for every measurement due at or before t, in order.
  template <typename F>
  void PopDue(double t, F&& f) {
    while (!q_.empty() && q_.front().first <= t + 1e-9) {
      f(q_.front().second);
      q_.pop_front();
    }
  }

 private:
  std::deque<std::pair<double, M>> q_;
};

/// How good the estimates handed to the controller are
/// (RunSummary::max_position_error, mahalanobis_coverage).
class EstimateQuality {
 public:
  explicit EstimateQuality(double k) : k2_(k * k) {}
  /// One estimate (mean, covariance) of a position whose truth is p_true.
  void Add(const Eigen::Vector3d& p_est, const Eigen::Matrix3d& Sigma, const Eigen::Vector3d& p_true);
  double max_error() const { return max_error_; }
  /// Fraction of the estimates with the truth in S_k; -1 if none had a covariance.
  double coverage() const { return n_ > 0 ? static_cast<double>(inside_) / static_cast<double>(n_) : -1.0; }

 private:
  double k2_, max_error_ = 0;
  long n_ = 0, inside_ = 0;
};

/// sqrt of the largest eigenvalue of a position covariance (m): the log's
/// obs<j>_est_std.
double LargestStd(const Eigen::Matrix3d& Sigma);
/// Squared Mahalanobis distance of e under Sigma; -1 if Sigma is not
/// positive definite.
double MahalanobisSq(const Eigen::Vector3d& e, const Eigen::Matrix3d& Sigma);

}  // namespace tvcbf::sim::internal
