// Counter-based Gaussian noise for action sampling: every draw is a hash of (seed, iteration,
// step, env, agent, dimension), so a run is the same for any thread count or batch order.
#pragma once

#include <cmath>
#include <cstdint>

namespace safehands::rl {

inline std::uint64_t mix64(std::uint64_t z) {  // SplitMix64's finalizer
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// A standard normal draw (Box-Muller from two 53-bit uniforms of the hashed key).
inline double counter_normal(std::uint64_t seed, std::uint64_t iteration, std::uint64_t step, std::uint64_t env,
                             std::uint64_t agent, std::uint64_t dim) {
  std::uint64_t k = mix64(seed + 0x9E3779B97F4A7C15ULL);
  for (std::uint64_t x : {iteration, step, env, agent, dim}) k = mix64(k ^ (x + 0x632BE59BD9B4E019ULL));
  const double u1 = (static_cast<double>(mix64(k) >> 11) + 0.5) * 0x1.0p-53;
  const double u2 = static_cast<double>(mix64(k + 1) >> 11) * 0x1.0p-53;
  return std::sqrt(-2 * std::log(u1)) * std::cos(2 * M_PI * u2);
}

}  // namespace safehands::rl
