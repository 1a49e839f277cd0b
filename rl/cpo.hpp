// The CPO step (Achiam et al. 2017, the textbook form of docs/design.md §6.5): maximize the
// reward surrogate's linearization g'x subject to the cost surrogate's c + b'x <= 0 and the trust
// region x'Fx / 2 <= delta. With v_g = F^-1 g, v_b = F^-1 b, q = g'v_g, r = g'v_b, s = b'v_b:
//   case 4: no cost gradient and feasible        -> x = v_g / lambda, lambda = sqrt(q / 2 delta)
//   case 3: c < 0 and the whole region feasible   -> the same trust-region step
//   case 2, 1: the constraint can be active       -> the dual (lambda, nu), x = (v_g - nu v_b) / lambda
//   case 0: infeasible                            -> recovery x = -sqrt(2 delta / s) v_b
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

namespace safehands::rl {

struct CpoDual {
  int which_case;
  double lambda, nu;  // x = (v_g - nu v_b) / lambda in cases 1-4; x = -nu v_b in case 0
};

inline CpoDual cpo_dual(double q, double r, double s, double c, double delta, bool cost_gradient) {
  const double inf = std::numeric_limits<double>::infinity();
  if (!cost_gradient && c < 0) return {4, std::sqrt(q / (2 * delta)), 0};
  s = std::max(s, 1e-12);
  const double A = q - r * r / s, B = 2 * delta - c * c / s;
  if (c < 0 && B < 0) return {3, std::sqrt(q / (2 * delta)), 0};
  if (c >= 0 && B < 0) return {0, 0, std::sqrt(2 * delta / s)};
  // The dual (our derivation with r = g'F^-1 b; the reference's r has the opposite sign):
  //   min over lambda, nu >= 0 of D = (q - 2 nu r + nu^2 s) / (2 lambda) + lambda delta - nu c,
  // nu = (r + lambda c) / s where positive. Where nu > 0, D = A / (2 lambda) + lambda B / 2 - r c / s
  // (minimum at sqrt(A / B)); where nu = 0, D = q / (2 lambda) + lambda delta (minimum at
  // sqrt(q / 2 delta)). The regimes meet at lambda = -r / c.
  const double edge = c != 0 ? -r / c : inf;
  double a_lo, a_hi, b_lo, b_hi;  // nu > 0 on [a_lo, a_hi], nu = 0 on [b_lo, b_hi]
  if (c < 0) a_lo = 0, a_hi = std::max(edge, 0.0), b_lo = std::max(edge, 0.0), b_hi = inf;
  else if (c > 0) a_lo = std::max(edge, 0.0), a_hi = inf, b_lo = 0, b_hi = std::max(edge, 0.0);
  else a_lo = 0, a_hi = r > 0 ? inf : 0, b_lo = 0, b_hi = inf;
  auto clamp = [](double x, double lo, double hi) { return std::min(std::max(x, lo), hi); };
  const double la = std::max(clamp(std::sqrt(std::max(A, 0.0) / std::max(B, 1e-12)), a_lo, a_hi), 1e-12);
  const double lb = std::max(clamp(std::sqrt(q / (2 * delta)), b_lo, b_hi), 1e-12);
  auto da = [&](double l) { return A / (2 * l) + l * B / 2 - r * c / s; };
  auto db = [&](double l) { return q / (2 * l) + l * delta; };
  const double lambda = da(la) <= db(lb) ? la : lb;
  return {c < 0 ? 2 : 1, lambda, std::max(0.0, (r + lambda * c) / s)};
}

}  // namespace safehands::rl
