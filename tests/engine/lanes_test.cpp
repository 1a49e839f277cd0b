// The lane arithmetic: our sincos against libm, and the SIMD lanes against the scalar path.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "engine/lanes.hpp"

namespace safehands {
namespace {

TEST(Lanes, SincosMatchesLibmInDouble) {
  double worst = 0;
  for (int i = -200000; i <= 200000; ++i) {
    const double x = i * 1e-3;  // [-200, 200] rad
    double s, c;
    lane_sincos(x, s, c);
    worst = std::max({worst, std::abs(s - std::sin(x)), std::abs(c - std::cos(x))});
  }
  EXPECT_LT(worst, 4e-16);
}

TEST(Lanes, SincosMatchesLibmInFloat) {
  float worst = 0;
  for (int i = -20000; i <= 20000; ++i) {
    const float x = i * 1e-3f;
    float s, c;
    lane_sincos(x, s, c);
    worst = std::max({worst, std::abs(s - std::sin(x)), std::abs(c - std::cos(x))});
  }
  EXPECT_LT(worst, 3e-7f);
}

template <class P>
void expect_lanes_match_scalar() {
  using S = lane_scalar_t<P>;
  constexpr int W = lane_width_v<P>;
  std::mt19937 rng(1);
  std::uniform_real_distribution<S> u(-50, 50);
  for (int trial = 0; trial < 1000; ++trial) {
    P x, y;
    for (int i = 0; i < W; ++i) {
      lane_set(x, i, u(rng));
      lane_set(y, i, u(rng));
    }
    P s, c;
    lane_sincos(x, s, c);
    const P r = lane_sqrt(lane_abs(x * y + y / x));
    const P sel = lane_select(x < y, x - y, lane_clamp(x, y, y + S(1)));
    for (int i = 0; i < W; ++i) {
      S si, ci;
      const S xi = lane_get(x, i), yi = lane_get(y, i);
      lane_sincos(xi, si, ci);
      EXPECT_EQ(lane_get(s, i), si);
      EXPECT_EQ(lane_get(c, i), ci);
      EXPECT_EQ(lane_get(r, i), lane_sqrt(lane_abs(xi * yi + yi / xi)));
      EXPECT_EQ(lane_get(sel, i), lane_select(xi < yi, xi - yi, lane_clamp(xi, yi, yi + S(1))));
    }
  }
}

TEST(Lanes, PackFloatEqualsScalar) { expect_lanes_match_scalar<PackF>(); }
TEST(Lanes, PackDoubleEqualsScalar) { expect_lanes_match_scalar<PackD>(); }

}  // namespace
}  // namespace safehands
