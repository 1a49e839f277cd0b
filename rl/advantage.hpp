// Generalized advantage estimation (Schulman et al. 2016, as the reference computes it,
// docs/design.md §6.2) and the reference's running value normaliser.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "rl/communicator.hpp"

namespace safehands::rl {

// x [T][N] rewards or costs, value [T+1][N] (denormalised), mask [T+1][N] (0 where the episode
// ended after the previous step). An episode cut by its time limit is bootstrapped by the
// caller, who adds gamma V(final state) to its last x (RolloutBuffer::compute_returns).
//   delta_t = x_t + gamma V_{t+1} mask_{t+1} - V_t,  A_t = delta_t + gamma lambda mask_{t+1} A_{t+1}
// Writes advantages [T][N] and returns G = A + V [T][N].
template <class S>
void gae(int T, int N, const S* x, const S* value, const S* mask, S gamma, S lambda, S* advantage, S* ret) {
  for (int n = 0; n < N; ++n) {
    S next = 0;
    for (int t = T - 1; t >= 0; --t) {
      const S m = mask[(t + 1) * N + n];
      const S delta = x[t * N + n] + gamma * value[(t + 1) * N + n] * m - value[t * N + n];
      next = delta + gamma * lambda * m * next;
      advantage[t * N + n] = next;
      ret[t * N + n] = next + value[t * N + n];
    }
  }
}

// Running mean and variance with a debiasing term (MAPPO's ValueNorm): m <- beta m + (1 - beta)
// batch mean, for E[x] and E[x^2], d <- beta d + (1 - beta); mean = m1 / max(d, 1e-5),
// var = max(m2 / max(d, 1e-5) - mean^2, 1e-2).
struct ValueNormalizer {
  double beta = 0.99999;
  double m1 = 0, m2 = 0, debias = 0;

  // The batch is x[0 .. n) on each of comm's ranks (the same n on every rank).
  template <class S>
  void update(const S* x, int n, const Communicator& comm = single_process()) {
    double s[2] = {0, 0};
    for (int i = 0; i < n; ++i) s[0] += x[i], s[1] += double(x[i]) * x[i];
    comm.sum(s, 2);
    const double count = double(n) * comm.size();
    m1 = beta * m1 + (1 - beta) * s[0] / count;
    m2 = beta * m2 + (1 - beta) * s[1] / count;
    debias = beta * debias + (1 - beta);
  }
  double mean() const { return m1 / std::max(debias, 1e-5); }
  double var() const { return std::max(m2 / std::max(debias, 1e-5) - mean() * mean(), 1e-2); }
  double normalize(double x) const { return (x - mean()) / std::sqrt(var()); }
  double denormalize(double y) const { return y * std::sqrt(var()) + mean(); }
};

}  // namespace safehands::rl
