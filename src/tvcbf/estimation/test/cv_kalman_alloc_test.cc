// Proves that the per-tick calls of CvKalmanFilter (Initialize, Predict,
// Update on every status path, PredictAt and the queries) allocate no heap
// memory after construction, by counting calls to the global allocation
// functions (replaced in alloc_counter.h for this test binary only).
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>
#include <vector>

#include <gtest/gtest.h>

#include "tvcbf/estimation/cv_kalman.h"
#include "alloc_counter.h"


namespace tvcbf {
namespace {

TEST(CvKalmanAllocation, NoHeapAllocationPerTick) {
  CvKalmanSettings settings;
  settings.measurement_covariance << 0.0025, 0.0005, 0, 0.0005, 0.0025, 0, 0, 0, 0.004;
  settings.process_noise_density = Eigen::Vector3d(0.5, 1.0, 0.2).asDiagonal();
  settings.gate_chi2 = 16.27;
  CvKalmanFilter filter(settings);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  ExpectNoHeapAllocationOverTracks(filter, [&](int track, double& sum) {
    // First tick initialises through Update (or Initialize with a velocity).
    if (track == 1) {
      filter.Initialize(0.0, Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0.2, 0, 0));
    } else {
      filter.Update(0.0, Eigen::Vector3d(0, 0, 1));
    }
    for (int k = 1; k <= 500; ++k) {
      const double t = 0.02 * k;
      const Eigen::Vector3d z(0.3 * t + 0.01 * std::sin(17.0 * k), -0.1 * t + 0.01 * std::cos(13.0 * k), 1.0);
      if (k % 5 == 0) {
        filter.Predict(t);  // coast
      } else {
        sum += static_cast<int>(filter.Update(t, z));
      }
      if (k % 50 == 0) {
        sum += static_cast<int>(filter.Update(t, z + Eigen::Vector3d(5, 0, 0)));  // outlier
        sum += static_cast<int>(filter.Update(t - 1.0, z));                       // out of order
        sum += static_cast<int>(filter.Update(t, Eigen::Vector3d(nan, 0, 0)));    // invalid
        sum += filter.Predict(t - 1.0);
      }
      if (const auto ahead = filter.PredictAt(t + 0.01)) {
        sum += ahead->position().sum() + ahead->position_covariance().trace() + ahead->covariance.trace();
      }
      sum += filter.position().sum() + filter.velocity().sum() + filter.position_covariance().trace() +
             filter.covariance().trace() + filter.mean().sum() + filter.time();
    }
  });
}

}  // namespace
}  // namespace tvcbf
