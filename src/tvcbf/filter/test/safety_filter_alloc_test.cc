// Proves that a safety-filter tick (estimator update and prediction, psi_D,
// s_a, every pair's alpha* and gradients, the QP) allocates no heap memory.
#include <atomic>
#include <cstdlib>
#include <new>

#include <gtest/gtest.h>

#include "filter_cases.h"
#include "alloc_counter.h"


namespace tvcbf {
namespace {

void ExpectNoAllocation(testing::FilterCase fc, int ticks) {
  g_allocations = 0;
  g_counting = true;
  int ok = 0;
  for (int i = 0; i < ticks; ++i) {
    const FilterOutput& out = fc.Tick();
    ok += out.status == FilterStatus::kOk || out.status == FilterStatus::kRelaxed;
  }
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_EQ(ok, ticks);  // every tick solved (exact or relaxed), none fell back
}

TEST(SafetyFilterAllocation, RectangleTick) { ExpectNoAllocation(testing::RectangleCase(), 150); }

TEST(SafetyFilterAllocation, ArmSizedTick) { ExpectNoAllocation(testing::ArmSizedCase(), 100); }

}  // namespace
}  // namespace tvcbf
