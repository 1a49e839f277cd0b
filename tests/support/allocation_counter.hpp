// Counts heap allocations while a scope is active: a test binary that includes this header (in
// one translation unit) interposes glibc's malloc family, so every allocation counts, whether
// through operator new, std::vector, Eigen's dynamic matrices or a library (FCL). One shared
// counter: allocations on the OpenMP threads of a parallel stage count too.
#pragma once

#include <atomic>
#include <cstddef>

extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
}

namespace safehands::testing {

inline std::atomic<long> g_allocations{0};
inline std::atomic<bool> g_counting{false};

inline void count_allocation() {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
}

// Counts the allocations made while it lives.
class AllocationCounter {
 public:
  AllocationCounter() : start_(g_allocations.load()) { g_counting = true; }
  ~AllocationCounter() { g_counting = false; }
  long count() const { return g_allocations.load() - start_; }

 private:
  long start_;
};

}  // namespace safehands::testing

extern "C" {
void* malloc(std::size_t n) {
  safehands::testing::count_allocation();
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) {
  safehands::testing::count_allocation();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) {
  safehands::testing::count_allocation();
  return __libc_realloc(p, n);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t n) {
  safehands::testing::count_allocation();
  *out = __libc_memalign(alignment, n);
  return *out ? 0 : 12;  // ENOMEM
}
void* aligned_alloc(std::size_t alignment, std::size_t n) {
  safehands::testing::count_allocation();
  return __libc_memalign(alignment, n);
}
}
