// Proves that a safety-filter tick (estimator update and prediction, psi_D,
// s_a, every pair's alpha* and gradients, the QP) allocates no heap memory.
#include <atomic>
#include <cstdlib>
#include <new>

#include <gtest/gtest.h>

#include "filter_cases.h"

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

TEST(SafetyFilterAllocation, CountingWorks) {
  g_allocations = 0;
  g_counting = true;
  auto* v = new std::vector<double>(10);
  g_counting = false;
  delete v;
  EXPECT_GE(g_allocations.load(), 1);
}

TEST(SafetyFilterAllocation, RectangleTick) { ExpectNoAllocation(testing::RectangleCase(), 150); }

TEST(SafetyFilterAllocation, ArmSizedTick) { ExpectNoAllocation(testing::ArmSizedCase(), 100); }

}  // namespace
}  // namespace tvcbf
