// The friction step of the constraint solver (constraint/friction_disc.hpp) against a brute-force
// optimum: for random 2x2 blocks (conditioning up to 1e6), residuals and disc radii, its answer
// is feasible, no point of the disc (a dense sweep of the rim refined by golden section, and the
// unconstrained minimum when it lies inside) has a lower cost, and it meets the KKT conditions:
// inside, a zero gradient; on the rim, a gradient A t + r0 = -nu t with nu >= 0.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "constraint/friction_disc.hpp"

namespace safehands {
namespace {

struct Block {
  double a11, a12, a22, r1, r2, limit;
  double cost(double t1, double t2) const {
    return 0.5 * (a11 * t1 * t1 + 2 * a12 * t1 * t2 + a22 * t2 * t2) + r1 * t1 + r2 * t2;
  }
};

// The minimum cost over the disc, by brute force.
double brute_force_minimum(const Block& b) {
  double best = 0;  // t = 0
  const double det = b.a11 * b.a22 - b.a12 * b.a12;
  const double u1 = -(b.a22 * b.r1 - b.a12 * b.r2) / det, u2 = -(b.a11 * b.r2 - b.a12 * b.r1) / det;
  if (u1 * u1 + u2 * u2 <= b.limit * b.limit) best = std::min(best, b.cost(u1, u2));
  auto rim = [&](double angle) { return b.cost(b.limit * std::cos(angle), b.limit * std::sin(angle)); };
  const int samples = 20000;
  const double step = 2 * std::numbers::pi / samples;
  int arg = 0;
  for (int k = 1; k < samples; ++k)
    if (rim(k * step) < rim(arg * step)) arg = k;
  double lo = (arg - 1) * step, hi = (arg + 1) * step;  // golden section around the best sample
  const double g = (std::sqrt(5.0) - 1) / 2;
  for (int it = 0; it < 100; ++it) {
    const double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
    (rim(x1) < rim(x2) ? hi : lo) = rim(x1) < rim(x2) ? x2 : x1;
  }
  return std::min(best, rim(0.5 * (lo + hi)));
}

TEST(FrictionDisc, MatchesTheBruteForceOptimumAndItsKktConditions) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(-1, 1), angle(0, std::numbers::pi);
  int inside = 0, rim = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    // A = R diag(e1, e2) R' with e1 / e2 up to 1e6
    const double e1 = std::pow(10.0, 3 * unit(rng)), e2 = e1 * std::pow(10.0, -3 * (1 + unit(rng)));
    const double th = angle(rng), c = std::cos(th), s = std::sin(th);
    Block b{e1 * c * c + e2 * s * s, (e1 - e2) * c * s, e1 * s * s + e2 * c * c, 0, 0, 0};
    b.r1 = 3 * unit(rng);
    b.r2 = 3 * unit(rng);
    b.limit = std::pow(10.0, 2 * unit(rng));
    const FrictionPair t = minimize_on_disc(b.a11, b.a12, b.a22, b.r1, b.r2, b.limit);
    const double len = norm2(t.t1, t.t2);
    ASSERT_LE(len, b.limit * (1 + 1e-12)) << "trial " << trial << ": inside the disc";
    const double cost = b.cost(t.t1, t.t2), best = brute_force_minimum(b);
    const double scale = std::abs(best) + 1e-12;
    EXPECT_LE(cost, best + 1e-9 * scale) << "trial " << trial << ": no point of the disc is better";
    const double g1 = b.a11 * t.t1 + b.a12 * t.t2 + b.r1, g2 = b.a12 * t.t1 + b.a22 * t.t2 + b.r2;
    const double gscale = std::abs(b.r1) + std::abs(b.r2) + (b.a11 + b.a22) * len;
    if (len < b.limit * (1 - 1e-9)) {
      ++inside;
      EXPECT_LE(norm2(g1, g2), 1e-9 * gscale) << "trial " << trial << ": sticking, a zero gradient";
    } else {
      ++rim;
      const double nu = -(g1 * t.t1 + g2 * t.t2) / (len * len);
      EXPECT_GE(nu, -1e-9 * gscale / len) << "trial " << trial << ": sliding, the gradient points out";
      EXPECT_LE(norm2(g1 + nu * t.t1, g2 + nu * t.t2), 1e-7 * gscale) << "trial " << trial << ": along -t";
    }
  }
  EXPECT_GT(inside, 100);
  EXPECT_GT(rim, 100);
  const FrictionPair none = minimize_on_disc(2, 0.5, 1, 1, -1, 0);
  EXPECT_EQ(none.t1, 0.0) << "no normal impulse, no friction";
  EXPECT_EQ(none.t2, 0.0);
}

}  // namespace
}  // namespace safehands
