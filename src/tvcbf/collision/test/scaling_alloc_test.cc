// Proves that ComputeScaling allocates no heap memory, for every ordered pair
// of primitive types and both methods, by counting calls to the global
// allocation functions (replaced in alloc_counter.h for this test binary only).
#include <atomic>
#include <cstdlib>
#include <new>

#include <gtest/gtest.h>

#include "test_shapes.h"
#include "tvcbf/collision/scaling.h"
#include "alloc_counter.h"


namespace tvcbf {
namespace {

TEST(ScalingAllocation, NoHeapAllocationPerQuery) {
  const auto shapes = testing::AllTestShapes();
  testing::PoseSampler rng(2);
  std::vector<Pose> poses;
  for (int i = 0; i < 16; ++i) poses.push_back(rng.Random(Eigen::Vector3d::Zero(), 1.0));
  for (ScalingMethod method : {ScalingMethod::kInteriorPoint, ScalingMethod::kSupportRaycast}) {
    ScalingSettings settings;
    settings.method = method;
    double sum = 0;
    g_allocations = 0;
    g_counting = true;
    for (const auto& A : shapes) {
      for (const auto& B : shapes) {
        for (int i = 0; i < 16; ++i) sum += ComputeScaling(A.shape, poses[i], B.shape, poses[(i + 5) % 16], settings).alpha;
      }
    }
    g_counting = false;
    EXPECT_EQ(g_allocations.load(), 0) << ScalingMethodName(method);
    EXPECT_TRUE(std::isfinite(sum));
  }
}

}  // namespace
}  // namespace tvcbf
