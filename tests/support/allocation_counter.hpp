// Counts heap allocations while a scope is active. A test binary that links
// support/allocation_counter.cpp interposes glibc's malloc family, so every allocation counts,
// whether through operator new, std::vector, Eigen's dynamic matrices or a library (FCL). One
// shared counter: allocations on the OpenMP threads of a parallel stage count too.
#pragma once

#include <atomic>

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
