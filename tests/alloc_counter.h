#pragma once
// Heap-allocation counting for the allocation tests (tests/alloc_hooks.h)
// plus the counter's self-check, which every test binary that includes this
// header runs (so a zero count elsewhere cannot come from a broken counter).

#include <vector>

#include <gtest/gtest.h>

#include "alloc_hooks.h"

TEST(AllocationCounter, CountsHeapAllocations) {
  g_allocations = 0;
  g_counting = true;
  auto* v = new std::vector<double>(100);
  g_counting = false;
  delete v;
  EXPECT_GE(g_allocations.load(), 1);
}
