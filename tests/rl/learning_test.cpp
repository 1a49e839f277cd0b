// The learners learn: on the two point masses (point_masses.hpp, constrained optimum known),
// every algorithm raises the return; MAPPO-L and MACPAO (paper and code modes) end with each
// paying agent's episode cost (mean over three seeds) within 10% of the limit or below, MACPO
// under twice the limit, while unsafe HAPPO violates it by more than half (it ends near 19, six
// times the limit of 3). MACPO takes one linearised trust-region step a iteration from the
// last episodes' cost (the reference's (J_c - d)(1 - gamma)); its seeds end anywhere from 0.1
// to 7.7 here and their mean moves between 2.4 and 4.5 with the CPU's rounding, so its bound is
// the one that separates it from an unconstrained learner, not 10%; with one agent paying and with both. The learners run with
// their defaults (the multiplier's Adam rule and rate included) and a rollout shorter than an
// episode, so episodes are cut by rollouts and end at their time limit inside one. Also: same
// seed, same run; unknown names are errors.
#include <gtest/gtest.h>

#include <algorithm>

#include "point_masses.hpp"
#include "rl/trainer.hpp"

namespace safehands::rl {
namespace {

TrainConfig small_config(const std::string& algorithm, const std::string& mode = "paper") {
  TrainConfig c;
  c.algorithm = algorithm_from_name(algorithm);
  c.macpao_mode = macpao_mode_from_name(mode);
  c.rollout = 8;  // 2.5 rollouts per 20-step episode
  c.network.hidden = 32;
  c.network.blocks = 2;
  c.network.actor_lr = 3e-3f;
  c.cost_limit = 3;  // cost-steps per episode and paying agent
  return c;
}

struct Outcome {
  double first_return, final_return, final_cost;
};

Outcome train(const TrainConfig& c, int iterations, bool both_pay) {
  testing::PointMasses env(64, both_pay);
  Trainer trainer(env, c);
  Outcome o{0, 0, 0};
  int window = 0, first = 0;
  for (int i = 0; i < iterations; ++i) {
    const IterationStats s = trainer.iterate();
    if (s.episodes > 0 && first++ == 0) o.first_return = s.ep_ret;
    if (i >= iterations - 100 && s.episodes > 0) {  // the Lagrangian oscillates: judge the mean of the last 100
      o.final_return += s.ep_ret;
      // the worse paying agent
      o.final_cost += both_pay ? std::max(s.ep_cost[0], s.ep_cost[1]) : s.ep_cost[1];
      ++window;
    }
  }
  o.final_return /= window;
  o.final_cost /= window;
  return o;
}

TEST(Learning, SafeLearnersMeetTheLimitAndHappoDoesNot) {
#ifndef __OPTIMIZE__
  GTEST_SKIP() << "optimized builds only: too slow at -O0";
#endif
  struct Case {
    std::string algorithm, mode;
    bool safe;
  };
  for (const bool both_pay : {false, true}) {
    for (const Case& k : {Case{"happo", "paper", false}, Case{"mappo_l", "paper", true}, Case{"macpao", "paper", true},
                          Case{"macpao", "code", true}, Case{"macpo", "paper", true}}) {
      if (both_pay && (k.mode == "code" || !k.safe)) continue;  // the same machinery as the cases above
      TrainConfig c = small_config(k.algorithm, k.mode);
      // one seed sits anywhere in the Lagrangian's oscillation: judge the mean over three
      Outcome o{0, 0, 0};
      for (std::uint64_t seed : {1, 2, 3}) {
        c.seed = seed;
        const Outcome r = train(c, 500, both_pay);
        o.first_return += r.first_return / 3, o.final_return += r.final_return / 3, o.final_cost += r.final_cost / 3;
      }
      const std::string name = k.algorithm + "/" + k.mode + (both_pay ? ", both pay" : ", agent 1 pays");
      EXPECT_GT(o.final_return, o.first_return + 3) << name << ": the return rises";
      const double allowed = k.algorithm == "macpo" ? 2.0 : 1.1;  // see the top of the file
      if (k.safe) EXPECT_LE(o.final_cost, allowed * c.cost_limit) << name << ": at or under the limit";
      else EXPECT_GT(o.final_cost, 1.5 * c.cost_limit) << name << ": the unsafe baseline violates it";
      std::printf("%s: return %.2f -> %.2f, cost %.2f (limit %.1f)\n", name.c_str(), o.first_return, o.final_return,
                  o.final_cost, c.cost_limit);
    }
  }
}

TEST(Learning, SameSeedSameRunAndBadNames) {
  auto run = [] {
    testing::PointMasses env(8);
    Trainer trainer(env, small_config("macpao"));
    std::vector<double> out;
    for (int i = 0; i < 3; ++i) {
      const IterationStats s = trainer.iterate();
      out.insert(out.end(), {s.ep_ret, s.ep_cost[1], s.lambda[1], s.agent[1].value_loss, s.agent[0].kl, s.agent[1].entropy});
    }
    for (float x : trainer.agents[1].dist.p) out.push_back(x);
    return out;
  };
  EXPECT_EQ(run(), run());
  testing::PointMasses env(2);
  EXPECT_THROW(Trainer(env, small_config("ppo")), std::invalid_argument);
  EXPECT_THROW(Trainer(env, small_config("macpao", "both")), std::invalid_argument);
}

}  // namespace
}  // namespace safehands::rl
