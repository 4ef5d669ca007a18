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
void* operator new(std::size_t n, std::align_val_t a) {
  if (g_counting) ++g_allocations;
  const std::size_t al = static_cast<std::size_t>(a);
  if (void* p = std::aligned_alloc(al, (n + al - 1) / al * al)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) { return operator new(n, a); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

// Eigen's dynamic-size matrices allocate with std::malloc, not operator new,
// so malloc and its relatives are counted too: the binary's definitions
// take precedence over glibc's for every caller (symbol interposition) and
// forward to glibc's internal entry points. Not under the sanitizers, whose
// runtimes define these functions themselves (there operator new is counted,
// and the release build's allocation tests count both).
#if defined(__clang__) && defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define TVCBF_ALLOC_HOOKS_SANITIZED 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define TVCBF_ALLOC_HOOKS_SANITIZED 1
#endif
#if defined(__GLIBC__) && !defined(TVCBF_ALLOC_HOOKS_SANITIZED)
#define TVCBF_ALLOC_HOOKS_COUNT_MALLOC 1
extern "C" {
void* __libc_malloc(std::size_t) noexcept;
void* __libc_calloc(std::size_t, std::size_t) noexcept;
void* __libc_realloc(void*, std::size_t) noexcept;
void* __libc_memalign(std::size_t, std::size_t) noexcept;
void __libc_free(void*) noexcept;
void* malloc(std::size_t n) noexcept {
  if (g_counting) ++g_allocations;
  return __libc_malloc(n);
}
void* calloc(std::size_t a, std::size_t b) noexcept {
  if (g_counting) ++g_allocations;
  return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n) noexcept {
  if (g_counting) ++g_allocations;
  return __libc_realloc(p, n);
}
void free(void* p) noexcept { __libc_free(p); }
void* memalign(std::size_t a, std::size_t n) noexcept {
  if (g_counting) ++g_allocations;
  return __libc_memalign(a, n);
}
void* aligned_alloc(std::size_t a, std::size_t n) noexcept {
  if (g_counting) ++g_allocations;
  return __libc_memalign(a, n);
}
int posix_memalign(void** out, std::size_t a, std::size_t n) noexcept {
  if (g_counting) ++g_allocations;
  void* p = __libc_memalign(a, n);
  if (!p) return 12;  // ENOMEM
  *out = p;
  return 0;
}
}
#endif
