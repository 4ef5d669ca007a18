// Proves that a safety-filter tick (estimator update and prediction, psi_D,
// s_a, every pair's alpha* and gradients, the self-collision rows, the QP)
// allocates no heap memory.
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

// The same with self-collision rows (non-adjacent primitive pairs, both orders).
TEST(SafetyFilterAllocation, ArmSizedTickWithSelfPairs) {
  testing::FilterCase fc = testing::ArmSizedCase({{0, 3}, {0, 5}, {6, 1}, {2, 6}, {1, 4}});
  ASSERT_EQ(fc.filter.num_self_pairs(), 5);
  ASSERT_EQ(fc.filter.num_rows(), 14 + 5);
  const FilterOutput& first = fc.Tick();  // the self rows are real solves, not the failure path
  ASSERT_EQ(first.self.size(), 5u);
  for (const SelfPairBarrier& sb : first.self) EXPECT_EQ(sb.status, PairStatus::kOk);
  ExpectNoAllocation(std::move(fc), 100);
}

}  // namespace
}  // namespace tvcbf
