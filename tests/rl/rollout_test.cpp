// The shared rollout buffer: layouts, returns per agent from denormalised values, the bootstrap
// slot carried over; and the counter-based action noise.
#include <gtest/gtest.h>

#include <cmath>

#include "rl/rollout_buffer.hpp"
#include "rl/sampling.hpp"

namespace safehands::rl {
namespace {

TEST(RolloutBuffer, LayoutsAndPerAgentReturns) {
  RolloutBuffer buf(3, 2, 2, 4, 5, 3);
  // agent 1, time 2, env 1, feature 3 is column 2 * 2 + 1 of agent 1's matrix
  buf.obs_matrix(1, 0, 4)(3, 2 * 2 + 1) = 7.0f;
  EXPECT_EQ(buf.obs[((1 * 4 + 2) * 2 + 1) * 4 + 3], 7.0f);
  EXPECT_EQ(buf.obs_matrix(1, 0, 3).cols(), 6);
  for (int i = 0; i < 6; ++i) buf.reward[i] = float(i);
  for (int a = 0; a < 2; ++a)
    for (int i = 0; i < 6; ++i) buf.cost[a * 6 + i] = float(a);
  buf.mask[2 * 2 + 0] = 0;  // env 0's episode ended after step 1
  for (int a = 0; a < 2; ++a)
    for (int i = 0; i < 8; ++i) buf.value_r_at(a, 0)[i] = 0.5f * (a + 1), buf.value_c_at(a, 0)[i] = 0;
  std::vector<ValueNormalizer> rn(2), cn(2);  // at init: denormalise = x 0.1
  for (int a = 0; a < 2; ++a) buf.compute_returns(a, rn[a], cn[a], 0.9f, 0.8f);
  // the same GAE by hand on agent 1's denormalised values (0.1 x 1.0)
  std::vector<float> v(8, 0.1f), adv(6), ret(6);
  gae(3, 2, buf.reward.data(), v.data(), buf.mask.data(), 0.9f, 0.8f, adv.data(), ret.data());
  for (int i = 0; i < 6; ++i) {
    EXPECT_FLOAT_EQ(buf.adv_r[6 + i], adv[i]);
    EXPECT_FLOAT_EQ(buf.ret_r[6 + i], ret[i]);
  }
  EXPECT_FLOAT_EQ(buf.ret_c[0], 0.0f) << "agent 0 has zero cost";
  EXPECT_GT(buf.ret_c[6], 0.0f) << "agent 1 pays a cost of 1 per step";
  // the bootstrap slot becomes slot 0
  buf.obs_matrix(0, 3, 1)(0, 1) = 3.0f;
  buf.mask[3 * 2 + 1] = 0;
  buf.after_update();
  EXPECT_EQ(buf.obs_matrix(0, 0, 1)(0, 1), 3.0f);
  EXPECT_EQ(buf.mask[1], 0.0f);
}

TEST(Sampling, CounterNormalIsStandardAndReproducible) {
  double sum = 0, sq = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double z = counter_normal(7, 1, 2, i, 0, 3);
    sum += z;
    sq += z * z;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(sq / n, 1.0, 0.01);
  EXPECT_EQ(counter_normal(7, 1, 2, 3, 1, 0), counter_normal(7, 1, 2, 3, 1, 0));
  EXPECT_NE(counter_normal(7, 1, 2, 3, 1, 0), counter_normal(7, 1, 2, 3, 0, 0));
  EXPECT_NE(counter_normal(7, 1, 2, 3, 1, 0), counter_normal(8, 1, 2, 3, 1, 0));
}

}  // namespace
}  // namespace safehands::rl
