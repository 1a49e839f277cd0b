// Ratios against a reference measured side by side: the reference (MuJoCo) is timed right before
// and right after each of our timed loops, and the ratio uses the mean of the two, so both sides
// see the same machine. On these shared machines one process's MuJoCo rate was seen to drift from
// 47 K to 65 K steps/s, which made a rate measured once per process a poor denominator.
#pragma once

#include <chrono>

namespace safehands::bench {

// Calls per second of fn(), called repeatedly for about `seconds`.
template <class Fn>
double calls_per_second(Fn&& fn, double seconds = 0.25) {
  long n = 0;
  const auto t0 = std::chrono::steady_clock::now();
  double elapsed = 0;
  while (elapsed < seconds) {
    for (int i = 0; i < 10; ++i) fn();
    n += 10;
    elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  return n / elapsed;
}

// The mean of a reference rate taken before and after a benchmark's own loop.
struct SideBySide {
  double before = 0, after = 0;
  double rate() const { return 0.5 * (before + after); }
};

}  // namespace safehands::bench
