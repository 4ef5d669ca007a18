// Proves that the per-tick calls of PoseEkf (Initialize, Predict, Update on
// every status path, PredictAt and the queries) allocate no heap memory after
// construction, by counting calls to the global allocation functions
// (replaced in alloc_counter.h for this test binary only).
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>
#include <vector>

#include "alloc_counter.h"
#include "tvcbf/estimation/pose_ekf.h"

namespace tvcbf {
namespace {

Eigen::Vector4d Wxyz(const Eigen::Quaterniond& q) { return Eigen::Vector4d(q.w(), q.x(), q.y(), q.z()); }

TEST(PoseEkfAllocation, NoHeapAllocationPerTick) {
  PoseEkfSettings settings;
  settings.position_measurement_covariance << 1e-6, 2e-7, 0, 2e-7, 1e-6, 0, 0, 0, 2e-6;
  settings.rotation_measurement_covariance = Eigen::Vector3d(1e-5, 2e-5, 1e-5).asDiagonal();
  settings.acceleration_noise_density = Eigen::Vector3d(0.5, 1.0, 0.2).asDiagonal();
  settings.angular_acceleration_noise_density = Eigen::Vector3d(0.3, 0.3, 1.0).asDiagonal();
  settings.gate_chi2 = 22.46;
  PoseEkf filter(settings);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Eigen::Vector3d w(0.6, -1.0, 1.6);
  ExpectNoHeapAllocationOverTracks(filter, [&](int track, double& sum) {
    if (track == 1) {
      filter.Initialize(0.0, Eigen::Vector3d(0, 0, 1), Eigen::Vector4d(1, 0, 0, 0), Eigen::Vector3d(0.2, 0, 0), w);
    } else {
      filter.Update(0.0, Eigen::Vector3d(0, 0, 1), Eigen::Vector4d(1, 0, 0, 0));
    }
    for (int k = 1; k <= 500; ++k) {
      const double t = 0.01 * k;
      const Eigen::Vector3d z(0.3 * t + 0.001 * std::sin(17.0 * k), -0.1 * t + 0.001 * std::cos(13.0 * k), 1.0);
      const Eigen::Vector3d jitter(0.002 * std::sin(7.0 * k), 0.002 * std::cos(11.0 * k), 0.001 * std::sin(5.0 * k));
      const Eigen::Vector4d zq = Wxyz(internal::QuaternionExp(jitter) * internal::QuaternionExp(t * w));
      if (k % 5 == 0) {
        filter.Predict(t);  // coast
      } else {
        sum += static_cast<int>(filter.Update(t, z, (k % 2) ? zq : Eigen::Vector4d(-zq)));
      }
      if (k % 50 == 0) {
        sum += static_cast<int>(filter.Update(t, z + Eigen::Vector3d(5, 0, 0), zq));  // outlier
        sum += static_cast<int>(filter.Update(t - 1.0, z, zq));                       // out of order
        sum += static_cast<int>(filter.Update(t, Eigen::Vector3d(nan, 0, 0), zq));    // invalid
        sum += static_cast<int>(filter.Update(t, z, Eigen::Vector4d::Zero()));        // invalid
        sum += filter.Predict(t - 1.0);
      }
      if (const auto ahead = filter.PredictAt(t + 0.005)) {
        sum += ahead->position.sum() + ahead->position_covariance().trace() + ahead->covariance.trace() +
               ahead->pose().rotation().trace() + ahead->pose_covariance().trace() + ahead->body_angular_velocity().sum();
      }
      sum += filter.position().sum() + filter.velocity().sum() + filter.quaternion().sum() +
             filter.angular_velocity().sum() + filter.position_covariance().trace() + filter.covariance().trace() +
             filter.pose().translation().sum() + filter.time() + filter.estimate().rotation_covariance().trace();
    }
  });
}

}  // namespace
}  // namespace tvcbf
