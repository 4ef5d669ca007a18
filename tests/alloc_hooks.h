#pragma once
// Heap-allocation counting without a test framework (the allocation tests
// include it through alloc_counter.h; the soak run, bench/soak.cc, directly).
// Include in exactly one translation unit of a binary: it replaces the
// global allocation functions with malloc/free-based ones that count calls
// to operator new while g_counting is set on the calling thread. GCC
// mistakes the replaced pair for a new/free mismatch when inlining, hence
// -Wno-mismatched-new-delete on these targets.

#include <atomic>
#include <cstdlib>
#include <new>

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
