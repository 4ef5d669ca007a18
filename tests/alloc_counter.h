#pragma once
// Heap-allocation counting for the allocation tests (tests/alloc_hooks.h)
// plus the counter's self-check, which every test binary that includes this
// header runs (so a zero count elsewhere cannot come from a broken counter).

#include <cmath>
#include <cstdlib>
#include <vector>

#include <Eigen/Core>

#include <gtest/gtest.h>

#include "alloc_hooks.h"

TEST(AllocationCounter, CountsHeapAllocations) {
  g_allocations = 0;
  g_counting = true;
  auto* v = new std::vector<double>(100);
  g_counting = false;
  delete v;
  EXPECT_GE(g_allocations.load(), 1);
#ifdef TVCBF_ALLOC_HOOKS_COUNT_MALLOC
  // Eigen's heap storage (std::malloc) is counted as well.
  g_allocations = 0;
  g_counting = true;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(1000);
  g_counting = false;
  EXPECT_GE(g_allocations.load(), 1) << x.size();
  g_allocations = 0;
  g_counting = true;
  void* raw = std::malloc(64);
  g_counting = false;
  std::free(raw);
  EXPECT_EQ(g_allocations.load(), 1);
#endif
}

// The per-tick allocation check of a stateful object (an estimator): with
// counting on, track(i, sum) runs track i of three (adding its results to the
// checksum sum) and filter.Reset() follows each. Expects no heap allocation
// and a finite checksum (so the work is neither optimised away nor NaN).
template <class Filter, class Track>
void ExpectNoHeapAllocationOverTracks(Filter& filter, Track track) {
  double sum = 0;
  g_allocations = 0;
  g_counting = true;
  for (int i = 0; i < 3; ++i) {
    track(i, sum);
    filter.Reset();
  }
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_TRUE(std::isfinite(sum));
}
