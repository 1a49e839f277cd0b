// Times one stage of the block pipeline from inside it. A step runs every stage of a block back
// to back (later stages read work arrays the earlier ones leave in the thread's scratch), so a
// stage cannot be timed by running it alone over all blocks; instead the benchmark runs the
// whole pipeline and ends a lap after each stage, and only the laps of the chosen stage count.
// Two clock reads per stage and block: ~50 ns against microseconds of work per block.
#pragma once

#include <chrono>

namespace safehands::bench {

class StageTimer {
 public:
  explicit StageTimer(int timed_stage) : timed_stage_(timed_stage) {}

  // Starts the first lap (call before a block's first stage).
  void start() { lap_start_ = Clock::now(); }
  // Ends the current lap, which ran `stage`, and starts the next.
  void lap(int stage) {
    const Clock::time_point now = Clock::now();
    if (stage == timed_stage_) timed_ += now - lap_start_;
    lap_start_ = now;
  }
  // Seconds in the timed stage since the last call; for State::SetIterationTime.
  double take_seconds() {
    const double s = std::chrono::duration<double>(timed_).count();
    timed_ = Clock::duration::zero();
    return s;
  }

 private:
  using Clock = std::chrono::steady_clock;
  int timed_stage_;
  Clock::time_point lap_start_{};
  Clock::duration timed_{};
};

}  // namespace safehands::bench
