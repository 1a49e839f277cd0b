// The learners learn: on the two point masses (point_masses.hpp, constrained optimum known),
// every algorithm raises the return; MAPPO-L, MACPO and MACPAO (paper and code modes) end with
// agent 1's episode cost (mean over three seeds) within 10% of the limit or below, while unsafe
// HAPPO violates it. Also: same seed, same run; unknown names are errors.
#include <gtest/gtest.h>

#include <chrono>

#include "point_masses.hpp"
#include "rl/trainer.hpp"

namespace safehands::rl {
namespace {

TrainConfig small_config(const std::string& algorithm, const std::string& mode = "paper") {
  TrainConfig c;
  c.algorithm = algorithm_from_name(algorithm);
  c.macpao_mode = macpao_mode_from_name(mode);
  c.rollout = 20;  // one episode per rollout
  c.network.hidden = 32;
  c.network.blocks = 2;
  c.network.actor_lr = 3e-3f;
  c.cost_limit = 3;       // cost-steps per episode for agent 1
  c.lambda_lr = 0.05f;    // the reference's 1e-5 is tuned for 1e8-step runs
  c.lambda_init = 0;
  return c;
}

struct Outcome {
  double first_return, final_return, final_cost;
};

Outcome train(const TrainConfig& c, int iterations) {
  testing::PointMasses env(64);
  Trainer trainer(env, c);
  Outcome o{0, 0, 0};
  int window = 0;
  for (int i = 0; i < iterations; ++i) {
    const IterationStats s = trainer.iterate();
    if (i == 0) o.first_return = s.ep_ret;
    if (i >= iterations - 40) {  // the Lagrangian oscillates: judge the mean of the last 40
      o.final_return += s.ep_ret;
      o.final_cost += s.ep_cost[1];
      ++window;
    }
  }
  o.final_return /= window;
  o.final_cost /= window;
  return o;
}

TEST(Learning, SafeLearnersMeetTheLimitAndHappoDoesNot) {
#ifndef __OPTIMIZE__
  GTEST_SKIP() << "optimized builds only: about 40 s of training with -O3, far longer at -O0";
#endif
  struct Case {
    std::string algorithm, mode;
    bool safe;
  };
  for (const Case& k : {Case{"happo", "paper", false}, Case{"mappo_l", "paper", true}, Case{"macpao", "paper", true},
                        Case{"macpao", "code", true}, Case{"macpo", "paper", true}}) {
    const auto t0 = std::chrono::steady_clock::now();
    TrainConfig c = small_config(k.algorithm, k.mode);
    // one seed sits anywhere in the Lagrangian's oscillation: judge the mean over three
    Outcome o{0, 0, 0};
    for (std::uint64_t seed : {1, 2, 3}) {
      c.seed = seed;
      const Outcome r = train(c, 200);
      o.first_return += r.first_return / 3, o.final_return += r.final_return / 3, o.final_cost += r.final_cost / 3;
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / 3;
    const std::string name = k.algorithm + "/" + k.mode;
    EXPECT_GT(o.final_return, o.first_return + 5) << name << ": the return rises";
    if (k.safe) EXPECT_LE(o.final_cost, 1.1 * c.cost_limit) << name << ": at or under the limit";
    else EXPECT_GT(o.final_cost, 1.5 * c.cost_limit) << name << ": the unsafe baseline violates it";
    EXPECT_LT(seconds, 60.0) << name << ": one run";
    std::printf("%s: return %.2f -> %.2f, agent-1 cost %.2f (limit %.1f), %.1f s per run (3 seeds)\n", name.c_str(), o.first_return,
                o.final_return, o.final_cost, c.cost_limit, seconds);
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
