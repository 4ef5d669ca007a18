#pragma once
// Heap-allocation counting for the allocation tests. Include in exactly one
// translation unit of a test binary (each *_alloc_test is a single file): it
// replaces the global allocation functions with malloc/free-based ones that
// count calls to operator new while g_counting is set on the calling thread.
// GCC mistakes the replaced pair for a new/free mismatch when inlining, hence
// -Wno-mismatched-new-delete on these targets.

#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

#include <gtest/gtest.h>

namespace {
std::atomic<long> g_allocations{0};
thread_local bool g_counting = false;
}  // namespace

void* operator new(std::size_t n) {
  if (g_counting) ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  if (g_counting) ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

// The counter itself works (every test binary that includes this header runs
// it, so a zero count elsewhere cannot come from a broken counter).
TEST(AllocationCounter, CountsHeapAllocations) {
  g_allocations = 0;
  g_counting = true;
  auto* v = new std::vector<double>(100);
  g_counting = false;
  delete v;
  EXPECT_GE(g_allocations.load(), 1);
}
