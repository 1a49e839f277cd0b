// The learners' losses, per sample over a batch, with gradients (tests check them by finite
// differences). The policy ratio of a sample is f = rho h with rho = exp(sum over action dims of
// (logp_new - logp_old)) and h a detached factor (HAPPO's product of the earlier agents' ratios,
// MACPAO's clipped one, or 1). Gradients are with respect to the per-sample log ratio
// sum_d (logp_new - logp_old), which is the same for every action dimension of the sample.
#pragma once

#include <algorithm>
#include <cmath>

namespace safehands::rl {

namespace detail {
// mean over samples of pick(f A, clip(f, 1 - eps, 1 + eps) A), pick = min (pessimistic = false)
// or max (pessimistic = true), with d/d log_ratio (f A where the unclipped term, or the clipped
// term inside the clip range, is picked; 0 where the clipped term is picked outside it).
template <class S>
S clipped_objective(const S* log_ratio, const S* h, const S* adv, int n, S eps, bool take_max, S* grad) {
  S sum = 0;
  for (int i = 0; i < n; ++i) {
    const S f = std::exp(log_ratio[i]) * h[i];
    const S unclipped = f * adv[i], clipped = std::clamp(f, S(1) - eps, S(1) + eps) * adv[i];
    const bool use_clipped = take_max ? clipped > unclipped : clipped < unclipped;
    sum += use_clipped ? clipped : unclipped;
    const bool flat = use_clipped && (f < S(1) - eps || f > S(1) + eps);
    grad[i] = (flat ? S(0) : f * adv[i]) / S(n);
  }
  return sum / S(n);
}
}  // namespace detail

// Reward surrogate (to maximize; PPO, paper eq. 5): mean( min(f A, clip(f, 1 - eps, 1 + eps) A) ),
// f = rho h with h inside the clip (MACPAO's form; PPO with h = 1).
template <class S>
S clipped_surrogate(const S* log_ratio, const S* h, const S* adv, int n, S eps, S* grad) {
  return detail::clipped_objective(log_ratio, h, adv, n, eps, false, grad);
}

// HAPPO's and MAPPO-L's surrogate (Kuba et al. 2022, eq. 11; the factor outside the min):
// mean( M min(rho A, clip(rho, 1 - eps, 1 + eps) A) ), M > 0 the detached product of the agents
// updated before this one. Its gradient is M rho A where the unclipped term is picked, 0 where
// the clipped term is picked outside the range: the trust region stays at 1 +- eps whatever M.
template <class S>
S factored_clipped_surrogate(const S* log_ratio, const S* M, const S* adv, int n, S eps, S* grad) {
  S sum = 0;
  for (int i = 0; i < n; ++i) {
    const S rho = std::exp(log_ratio[i]);
    const S unclipped = rho * adv[i], clipped = std::clamp(rho, S(1) - eps, S(1) + eps) * adv[i];
    const bool use_clipped = clipped < unclipped;
    sum += M[i] * (use_clipped ? clipped : unclipped);
    const bool flat = use_clipped && (rho < S(1) - eps || rho > S(1) + eps);
    grad[i] = (flat ? S(0) : M[i] * rho * adv[i]) / S(n);
  }
  return sum / S(n);
}

// Cost surrogate (pessimistic, paper eq. 6): mean( max(f A_C, clip(f, 1 - eps, 1 + eps) A_C) ).
template <class S>
S clipped_cost_surrogate(const S* log_ratio, const S* h, const S* adv, int n, S eps, S* grad) {
  return detail::clipped_objective(log_ratio, h, adv, n, eps, true, grad);
}

// Huber loss of an error e with threshold delta and its derivative. The reference's version
// (MAPPO's on-policy code) returns 0 for e < -delta; `reference_bug` reproduces it.
template <class S>
S huber(S e, S delta, bool reference_bug, S& derivative) {
  if (std::abs(e) <= delta) {
    derivative = e;
    return S(0.5) * e * e;
  }
  if (e < -delta && reference_bug) {
    derivative = 0;
    return 0;
  }
  derivative = e > 0 ? delta : -delta;
  return delta * (std::abs(e) - S(0.5) * delta);
}

// Clipped value loss (MAPPO's value clipping): mean( max(huber(y - v), huber(y - v_clip)) ),
// v_clip = v_old + clamp(v - v_old, -eps, eps). Gradient with respect to v.
template <class S>
S clipped_value_loss(const S* v, const S* v_old, const S* y, int n, S eps, S delta, bool reference_bug, S* grad) {
  S sum = 0;
  for (int i = 0; i < n; ++i) {
    const S dv = v[i] - v_old[i];
    const S v_clip = v_old[i] + std::clamp(dv, -eps, eps);
    S d1, d2;
    const S l1 = huber(y[i] - v[i], delta, reference_bug, d1);
    const S l2 = huber(y[i] - v_clip, delta, reference_bug, d2);
    const bool clip_active = dv < -eps || dv > eps;
    if (l2 > l1) {
      sum += l2;
      grad[i] = clip_active ? S(0) : -d2 / S(n);
    } else {
      sum += l1;
      grad[i] = -d1 / S(n);
    }
  }
  return sum / S(n);
}

}  // namespace safehands::rl
