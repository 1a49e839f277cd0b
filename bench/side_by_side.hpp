// Ratios against a reference measured side by side: the reference (MuJoCo) is timed right before
// and right after each of our timed loops, and the ratio uses the mean of the two, so both sides
// see the same machine. On these shared machines one process's MuJoCo rate was seen to drift from
// 46 K to 66 K steps/s, which made a rate measured once per process a poor denominator.
#pragma once

#include <mujoco/mujoco.h>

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

// A MuJoCo model with its data, for a reference loop that keeps stepping one state.
struct MujocoScene {
  mjModel* model = nullptr;
  mjData* data = nullptr;
  explicit operator bool() const { return model != nullptr; }
};

// The scene of `model` (null if it could not be made) with fresh data passed through
// prepare(model, data); meant to initialize a function-local static, once per process.
template <class Prepare>
MujocoScene make_mujoco_scene(mjModel* model, Prepare&& prepare) {
  MujocoScene s;
  if (!model) return s;
  s.model = model;
  s.data = mj_makeData(model);
  prepare(s.model, s.data);
  return s;
}

}  // namespace safehands::bench
