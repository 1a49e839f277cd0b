// The friction step of a contact: its friction impulse pair t minimizing the dual cost over the
// disc |t| <= limit, the other rows held fixed,
//   min 1/2 t' A t + r0' t  over |t| <= limit,  A = [a11 a12; a12 a22] (the pair's block of
//   A + R, symmetric positive definite), r0 the residual of the pair at t = 0.
// Inside the disc (sticking) the answer is -A^-1 r0. Outside (sliding) it is the 2D
// trust-region problem (A + nu I) t = -r0, nu >= 0, |t| = limit, solved in A's eigenbasis by
// Newton on 1/limit - 1/|t(nu)| (More and Sorensen 1983), which converges monotonically from
// nu = 0.
#pragma once

#include <cmath>

namespace safehands {

struct FrictionPair {
  double t1 = 0, t2 = 0;
};

// |(x, y)| without libm's overflow-safe hypot (impulses are far from overflow; hypot is slow).
inline double norm2(double x, double y) { return std::sqrt(x * x + y * y); }

inline FrictionPair minimize_on_disc(double a11, double a12, double a22, double r01, double r02, double limit) {
  if (!(limit > 0)) return {};
  const double det = a11 * a22 - a12 * a12;
  double x1 = -(a22 * r01 - a12 * r02) / det;
  double x2 = -(a11 * r02 - a12 * r01) / det;
  if (!(x1 * x1 + x2 * x2 > limit * limit)) return {x1, x2};
  // eigenbasis of A, e1 >= e2 > 0, unit eigenvector (c, sn) of e1
  const double half_gap = std::sqrt(0.25 * (a11 - a22) * (a11 - a22) + a12 * a12);
  const double e1 = 0.5 * (a11 + a22) + half_gap, e2 = det / e1;
  double c = 1, sn = 0;
  if (half_gap > 1e-12 * (a11 + a22)) {  // else isotropic: any basis will do
    const double u = a11 - a22 >= 0 ? e1 - a22 : a12, v = a11 - a22 >= 0 ? a12 : e1 - a11;
    const double len_uv = norm2(u, v);
    c = u / len_uv;
    sn = v / len_uv;
  }
  const double g1 = c * r01 + sn * r02, g2 = -sn * r01 + c * r02;
  double nu = 0, y1 = -g1 / e1, y2 = -g2 / e2;
  double len = norm2(y1, y2);
  for (int it = 0; it < 20 && len > limit * (1 + 1e-12); ++it) {
    const double d1 = e1 + nu, d2 = e2 + nu;
    const double slope = g1 * g1 / (d1 * d1 * d1) + g2 * g2 / (d2 * d2 * d2);
    nu += (len / limit - 1) * len * len / slope;
    y1 = -g1 / (e1 + nu);
    y2 = -g2 / (e2 + nu);
    len = norm2(y1, y2);
  }
  if (len > limit) y1 *= limit / len, y2 *= limit / len;
  x1 = c * y1 - sn * y2;
  x2 = sn * y1 + c * y2;
  return {x1, x2};
}

}  // namespace safehands
