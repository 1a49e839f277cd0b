// Counter-based random numbers per env: every draw is a hash of (seed, env, episode, index), so
// an env's trajectory does not depend on the thread count, the batch size or the other envs.
#pragma once

#include <cstdint>

namespace safehands {

class EnvRng {
 public:
  EnvRng(std::uint64_t seed, std::uint64_t env, std::uint64_t episode)
      : key_(mix(mix(seed ^ 0x9E3779B97F4A7C15ULL) ^ mix(env + 0x632BE59BD9B4E019ULL) ^ mix(episode * 0xD1B54A32D192ED03ULL))) {}
  // Uniform in [0, 1), 53 random bits.
  double uniform() { return static_cast<double>(mix(key_ + counter_++) >> 11) * 0x1.0p-53; }
  // Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

 private:
  // SplitMix64's finalizer (Steele, Lea, Flood 2014): a bijective 64-bit mixer.
  static std::uint64_t mix(std::uint64_t z) {
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  std::uint64_t key_;
  std::uint64_t counter_ = 0;
};

}  // namespace safehands
