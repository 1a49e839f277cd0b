// Passes of at most network.max_batch samples: an update over a batch larger than that runs the
// networks a pass at a time and sums the gradients, which must give the update of one pass over
// the whole batch, up to float rounding (the same sums in another order), for every learner:
// the critics' losses weighted by each pass's share, the actor's log-prob gradient through the
// batch passed again, MACPO's Fisher products summed over the passes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "point_masses.hpp"
#include "support/training_fingerprint.hpp"
#include "rl/trainer.hpp"

namespace safehands::rl {
namespace {

TEST(BatchPasses, PassesOfAtMostMaxBatchGiveTheOnePassUpdate) {
  for (const char* algorithm : {"happo", "mappo_l", "macpao", "macpo"}) {
    TrainConfig c;
    c.algorithm = algorithm_from_name(algorithm);
    c.rollout = 7;  // 6 envs x 7 steps = 42 samples per update
    c.network.hidden = 16;
    c.network.blocks = 2;
    c.cost_limit = 3;
    c.seed = 11;
    auto run = [&](int max_batch) {
      c.network.max_batch = max_batch;
      testing::PointMasses env(6);
      Trainer t(env, c);
      std::vector<IterationStats> stats;
      for (int i = 0; i < 3; ++i) stats.push_back(t.iterate());
      return testing::fingerprint(t, stats);
    };
    // one pass over the 42 samples; passes of 10, 10, 10, 10 and 2 (the rollout's 6 envs, one)
    const std::vector<double> one = run(42), several = run(10);
    ASSERT_EQ(one.size(), several.size());
    double worst = 0, scale = 0;
    for (size_t i = 0; i < one.size(); ++i) {
      worst = std::max(worst, std::abs(one[i] - several[i]));
      scale = std::max(scale, std::abs(one[i]));
    }
    EXPECT_GT(scale, 0.1) << algorithm;
    EXPECT_LT(worst, 1e-4 * scale) << algorithm << ": the passes' update differs from the one pass's by " << worst;
    EXPECT_NE(one, several) << algorithm << ": the passes ran (their sums round differently)";
    EXPECT_EQ(run(10), several) << algorithm << ": same seed, same passes, same bits";
  }
}

}  // namespace
}  // namespace safehands::rl
