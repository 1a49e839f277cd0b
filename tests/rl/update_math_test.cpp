// The learners' math on hand-checkable batches: each algorithm's policy objective and its
// gradient (HAPPO's and MAPPO-L's factor outside the min, MACPAO's clipped factor inside and its
// pessimistic cost surrogate), MACPAO's clip schedule and agent orders, the normalised
// advantages with their floor, the Lagrange step, and GAE's bootstrap of a truncated episode.
// Every expected number below is worked out by hand in the comment beside it.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "rl/trainer.hpp"

namespace safehands::rl {
namespace {

constexpr float kTol = 1e-6f;

struct Batch {
  Batch(std::vector<float> lr, std::vector<float> m, std::vector<float> ar, std::vector<float> ac)
      : log_ratio(std::move(lr)), factor(std::move(m)), adv_r(std::move(ar)), adv_c(std::move(ac)) {}
  std::vector<float> log_ratio, factor, adv_r, adv_c, scratch, grad;
  PolicyBatch view(double lambda = 0, float eps = 0.2f) {
    const int n = int(log_ratio.size());
    scratch.assign(2 * n, 0), grad.assign(n, 0);
    return {n, log_ratio.data(), factor.data(), adv_r.data(), adv_c.data(), lambda, eps, scratch.data()};
  }
};

std::vector<float> logs(std::initializer_list<float> rho) {
  std::vector<float> out;
  for (float r : rho) out.push_back(std::log(r));
  return out;
}

// HAPPO, eps 0.2, n = 3, objective mean M min(rho A, clip(rho) A):
//   rho 1.0, M 1.3, A +1: min(1.0, 1.0) = 1.0, x M = 1.3; gradient M rho A / n = 1.3 / 3
//   rho 1.5, M 0.8, A +1: min(1.5, 1.2) = 1.2 (clipped, outside): 0.96; gradient 0
//   rho 1.1, M 2.0, A -1: min(-1.1, -1.1) = -1.1 (inside): -2.2; gradient 2 x 1.1 x -1 / 3
// objective (1.3 + 0.96 - 2.2) / 3 = 0.02. With M inside the clip (f = rho M, as MACPAO) the
// first sample would have f = 1.3 > 1.2 and no gradient at all.
TEST(PolicyObjective, HappoKeepsTheFactorOutsideTheMin) {
  Batch b{logs({1.0f, 1.5f, 1.1f}), {1.3f, 0.8f, 2.0f}, {1, 1, -1}, {0, 0, 0}};
  const PolicyBatch p = b.view();
  EXPECT_NEAR(happo_objective(p, b.grad.data()), (1.3 + 0.96 - 2.2) / 3, kTol);
  EXPECT_NEAR(b.grad[0], 1.3 / 3, kTol) << "M = 1.3, A = +1 at rho = 1: the gradient is M, not 0";
  EXPECT_EQ(b.grad[1], 0.0f) << "clipped at 1 + eps whatever M";
  EXPECT_NEAR(b.grad[2], -2.2 / 3, kTol);
}

// MAPPO-L: the same on the hybrid A_R - lambda A_C, lambda 0.5:
//   rho 1.0, M 1.3, A_R 1, A_C 2: hybrid 0: 0, gradient 0
//   rho 0.7, M 1.0, A_R 1, A_C -1: hybrid 1.5, min(1.05, 1.2) = 1.05 (unclipped): 1.05; gradient 1.05 / 2
// objective 1.05 / 2
TEST(PolicyObjective, MappoLagrangianOnTheHybridAdvantage) {
  Batch b{logs({1.0f, 0.7f}), {1.3f, 1.0f}, {1, 1}, {2, -1}};
  const PolicyBatch p = b.view(0.5);
  EXPECT_NEAR(mappo_l_objective(p, b.grad.data()), 1.05 / 2, kTol);
  EXPECT_NEAR(b.grad[0], 0.0, kTol);
  EXPECT_NEAR(b.grad[1], 1.05 / 2, kTol);
}

// MACPAO paper mode, eps 0.2, so h = clip(M, 0.9, 1.1), f = rho h, lambda 0.5:
//   rho 1.0, M 1.3: h 1.1, f 1.1; A_R 1: min(1.1, 1.1) = 1.1, gradient 1.1 / 2;
//                                    A_C 1: max(1.1, 1.1) = 1.1, gradient 1.1 / 2
//   rho 1.3, M 1.0: h 1.0, f 1.3; A_R 1: min(1.3, 1.2) = 1.2 clipped, gradient 0;
//                                    A_C 1: max(1.3, 1.2) = 1.3 (pessimistic, unclipped), gradient 1.3 / 2
// S_R = (1.1 + 1.2) / 2 = 1.15, S_C = (1.1 + 1.3) / 2 = 1.2, objective 1.15 - 0.5 x 1.2 = 0.55;
// gradient w_R - lambda w_C: (1.1 - 0.55) / 2 = 0.275 and (0 - 0.65) / 2 = -0.325.
TEST(PolicyObjective, MacpaoPaperClipsTheFactorAndIsPessimisticOnCost) {
  Batch b{logs({1.0f, 1.3f}), {1.3f, 1.0f}, {1, 1}, {1, 1}};
  const PolicyBatch p = b.view(0.5);
  EXPECT_NEAR(macpao_objective(MacpaoMode::kPaper, p, b.grad.data()), 0.55, kTol);
  EXPECT_NEAR(b.grad[0], 0.275, kTol);
  EXPECT_NEAR(b.grad[1], -0.325, kTol);
  // A_C = -1 on the second sample: max(-1.3, -1.2) = -1.2 is clipped outside the range: no
  // gradient from the cost there; S_C = (1.1 - 1.2) / 2 = -0.05
  b.adv_c = {1, -1};
  const PolicyBatch q = b.view(0.5);
  EXPECT_NEAR(macpao_objective(MacpaoMode::kPaper, q, b.grad.data()), 1.15 + 0.5 * 0.05, kTol);
  EXPECT_NEAR(b.grad[1], 0.0, kTol);
}

// MACPAO code mode ignores M and clips rho alone on the hybrid advantage (the reference's
// MAPPO-L variant): rho 1.0, M 1.3, hybrid 1 - 0.5 x 2 = 0 -> 0; rho 1.1, A_R 1, A_C 0 -> 1.1.
TEST(PolicyObjective, MacpaoCodeModeIgnoresTheFactor) {
  Batch b{logs({1.0f, 1.1f}), {1.3f, 3.0f}, {1, 1}, {2, 0}};
  const PolicyBatch p = b.view(0.5);
  EXPECT_NEAR(macpao_objective(MacpaoMode::kCode, p, b.grad.data()), 1.1 / 2, kTol);
  EXPECT_NEAR(b.grad[1], 1.1 / 2, kTol) << "M = 3 would clip f = 3.3; code mode has no M";
}

// The clip range: eps in paper mode; the reference's eps (0.9 + 0.1 (k + 1) / n) in code mode,
// 0.19 then 0.20 for two agents.
TEST(PolicyObjective, MacpaoClipSchedule) {
  TrainConfig c;
  c.clip = 0.2f;
  c.macpao_mode = MacpaoMode::kPaper;
  EXPECT_FLOAT_EQ(macpao_clip(c, 0, 2), 0.2f);
  EXPECT_FLOAT_EQ(macpao_clip(c, 1, 2), 0.2f);
  c.macpao_mode = MacpaoMode::kCode;
  EXPECT_FLOAT_EQ(macpao_clip(c, 0, 2), 0.19f);
  EXPECT_FLOAT_EQ(macpao_clip(c, 1, 2), 0.2f);
}

RolloutBuffer buffer_with_advantages(const std::vector<float>& adv0, const std::vector<float>& adv1) {
  RolloutBuffer b(1, int(adv0.size()), 2, 1, 1, 1);
  std::copy(adv0.begin(), adv0.end(), b.adv_r.begin());
  std::copy(adv1.begin(), adv1.end(), b.adv_r.begin() + adv0.size());
  return b;
}

std::vector<int> advantage_order(const RolloutBuffer& b) {
  UpdateWorkspace work;
  return advantage_agent_order(b, single_process(), work);
}

TEST(AgentOrder, ByMeanRewardAdvantageTiesToTheLargerId) {
  EXPECT_EQ(advantage_order(buffer_with_advantages({0.1f, 0.1f}, {0.3f, 0.3f})), (std::vector<int>{1, 0}));
  EXPECT_EQ(advantage_order(buffer_with_advantages({0.5f, 0.3f}, {0.3f, 0.3f})), (std::vector<int>{0, 1}));
  EXPECT_EQ(advantage_order(buffer_with_advantages({0.2f, 0.2f}, {0.2f, 0.2f})), (std::vector<int>{1, 0}));
}

TEST(AgentOrder, RandomIsAPermutationSeededByTheIteration) {
  TrainConfig c;
  RolloutBuffer b(1, 1, 2, 1, 1, 1);
  NetworkConfig net;
  net.hidden = 4;
  net.blocks = 1;
  std::vector<Agent> agents;
  for (int a = 0; a < 2; ++a) agents.emplace_back(1, 1, 1, net, a);
  IterationStats stats;
  const double cost[2] = {0, 0};
  std::set<std::vector<int>> seen;
  UpdateWorkspace work;
  for (long it = 0; it < 20; ++it) {
    UpdateContext ctx{c, agents, b, cost, it, stats, single_process(), work};
    const std::vector<int> order = random_agent_order(ctx);
    EXPECT_EQ(std::set<int>(order.begin(), order.end()), (std::set<int>{0, 1}));
    EXPECT_EQ(order, random_agent_order(ctx)) << "the same iteration, the same order";
    seen.insert(order);
  }
  EXPECT_EQ(seen.size(), 2u) << "both orders occur over 20 iterations";
}

// (A - mean) / (std + eps), std unbiased: A = 1, 2, 3, 4: mean 2.5, std sqrt(5/3) = 1.2910;
// with a floor of 2 the std is 2.
TEST(NormalizedAdvantage, BatchMeanUnbiasedStdAndFloor) {
  RolloutBuffer b(1, 4, 2, 1, 1, 1);
  const float a[4] = {1, 2, 3, 4};
  std::copy(a, a + 4, b.adv_c.begin());
  const double sd = std::sqrt(5.0 / 3.0);
  const auto normalized = [&](float eps, float floor) {
    std::vector<float> out;
    normalized_advantage(b, 0, true, eps, floor, single_process(), out);
    return out;
  };
  const std::vector<float> plain = normalized(0.0f, 0), floored = normalized(0.0f, 2.0f);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(plain[i], (a[i] - 2.5) / sd, 1e-6);
    EXPECT_NEAR(floored[i], (a[i] - 2.5) / 2.0, 1e-6);
  }
  // a batch without cost: the critic's output noise (A of order 1e-3) stays of order 1e-3
  for (int i = 0; i < 4; ++i) b.adv_c[i] = 1e-3f * a[i];
  EXPECT_LT(std::abs(normalized(1e-8f, 1.0f)[0]), 2e-3f);
  EXPECT_GT(std::abs(normalized(1e-8f, 0)[0]), 1.0f) << "without the floor it is unit-scale";
}

// lambda <- max(0, lambda + lr ((J_c - d)(1 - gamma) + mean(rho A_C))): gamma 0.96, d 25, lr 0.1:
//   J_c 75, rho A_C mean 0: lambda + 0.1 x 50 x 0.04 = lambda + 0.2
//   J_c 0: lambda + 0.1 x (-25 x 0.04) = lambda - 0.1, projected at 0
//   J_c 25, rho (1, 1.2), A_C (1, -2): mean (1 - 2.4) / 2 = -0.7: lambda - 0.07
TrainConfig lambda_config(LambdaRule rule, float lr) {
  TrainConfig c;
  c.gamma = 0.96f;
  c.cost_limit = 25;
  c.lambda_rule = rule;
  c.lambda_lr = lr;
  return c;
}

Agent tiny_agent() {
  NetworkConfig net;
  net.hidden = 4;
  net.blocks = 1;
  return Agent(1, 1, 1, net, 0);
}

TEST(LagrangeStep, SignProjectionAndTheCostItReads) {
  const TrainConfig c = lambda_config(LambdaRule::kReference, 0.1f);
  Agent agent = tiny_agent();
  agent.lambda = 0.5;
  lagrange_step(agent, c, 75, {1, 1}, {0, 0});
  EXPECT_NEAR(agent.lambda, 0.7, 1e-6) << "over the limit: lambda rises";
  agent.lambda = 0.05;
  lagrange_step(agent, c, 0, {1, 1}, {0, 0});
  EXPECT_EQ(agent.lambda, 0.0) << "under the limit: lambda falls, never below 0";
  agent.lambda = 0.5;
  lagrange_step(agent, c, 25, {1.0f, 1.2f}, {1.0f, -2.0f});
  EXPECT_NEAR(agent.lambda, 0.43, 1e-6);
}

// The adam rule: Adam's first step is lr sign(gradient), so lambda moves by lr towards more
// penalty when J_c > d and less when J_c < d (lr 0.035 from 0.5: 0.535, then back down); the
// reference rule's per-step update does nothing under it.
TEST(LagrangeStep, AdamRuleStepsOnTheEpisodeCost) {
  const TrainConfig c = lambda_config(LambdaRule::kAdam, 0.035f);
  Agent agent = tiny_agent();
  agent.lambda = 0.5;
  lagrange_iteration_step(agent, c, 75);
  EXPECT_NEAR(agent.lambda, 0.535, 1e-7);
  lagrange_step(agent, c, 75, {1, 1}, {5, 5});
  EXPECT_NEAR(agent.lambda, 0.535, 1e-7) << "no per-step update under the adam rule";
  for (int i = 0; i < 100; ++i) lagrange_iteration_step(agent, c, 0);
  EXPECT_EQ(agent.lambda, 0.0) << "under the limit it decays to 0 and stays";
}

// The PID rule by hand (kp 0.1, ki 0.01, kd 0.5, alpha 0.5, delay 2, lambda_init 0.5, d = 25):
//   J_c = 35: e = 10, I = 0.6, P = 10 (the EMA starts at its first sample), D = 0: 1 + 0.6 = 1.6
//   J_c = 45: e = 20, I = 0.8, P = 15, cost EMA 40, D = 40 - 35 = 5: 1.5 + 0.8 + 2.5 = 4.8
//   J_c = 45: e = 20, I = 1.0, P = 17.5, EMA 42.5, D = 42.5 - 35 (two back) = 7.5: 1.75 + 1 + 3.75 = 6.5
//   J_c = 5:  e = -20, I = 0.8, P = -1.25, EMA 23.75, D = 0 (falling): -0.125 + 0.8 = 0.675
// and with the cost far under the limit lambda reaches 0 and stays there (I projected at 0).
TEST(LagrangeStep, PidRuleCombinesItsThreeTerms) {
  TrainConfig c = lambda_config(LambdaRule::kPid, 0.0f);
  c.lambda_pid = PidGains{0.1, 0.01, 0.5, 0.5, 2};
  Agent agent = tiny_agent();
  agent.lambda_memory.pid_integral = 0.5;
  const double costs[] = {35, 45, 45, 5}, expected[] = {1.6, 4.8, 6.5, 0.675};
  for (int k = 0; k < 4; ++k) {
    lagrange_iteration_step(agent, c, costs[k]);
    EXPECT_NEAR(agent.lambda, expected[k], 1e-12) << "update " << k;
  }
  EXPECT_NEAR(agent.lambda_memory.pid_integral, 0.8, 1e-12);
  for (int i = 0; i < 200; ++i) lagrange_iteration_step(agent, c, 0);
  EXPECT_EQ(agent.lambda, 0.0);
  EXPECT_EQ(agent.lambda_memory.pid_integral, 0.0) << "the integral is projected at 0, it does not wind down";
  lagrange_iteration_step(agent, c, 26);
  EXPECT_GT(agent.lambda, 0.0) << "one iteration over the limit raises lambda at once";
}

// A step response: the cost jumps from the limit to 10 over it and stays. Dual ascent (ki alone)
// rises linearly; the proportional and derivative terms lift lambda at once, and their share
// decays as the error's average settles and the cost stops rising, leaving the integral.
TEST(LagrangeStep, PidRuleAnswersAStepAtOnceAndThenIntegrates) {
  TrainConfig c = lambda_config(LambdaRule::kPid, 0.0f);
  c.lambda_pid = PidGains{0.1, 0.01, 0.1, 0.9, 5};
  Agent pid = tiny_agent(), integral_only = tiny_agent();
  TrainConfig ci = c;
  ci.lambda_pid.kp = ci.lambda_pid.kd = 0;
  lagrange_iteration_step(pid, c, 25);
  lagrange_iteration_step(integral_only, ci, 25);
  lagrange_iteration_step(pid, c, 35);
  lagrange_iteration_step(integral_only, ci, 35);
  EXPECT_NEAR(integral_only.lambda, 0.1, 1e-12);
  EXPECT_NEAR(pid.lambda, 0.1 + 0.1 * 1.0 + 0.1 * 1.0, 1e-12) << "P: EMA of (0, 10) = 1; D: EMA rose by 1";
  for (int k = 0; k < 200; ++k) {
    lagrange_iteration_step(pid, c, 35);
    lagrange_iteration_step(integral_only, ci, 35);
  }
  EXPECT_NEAR(integral_only.lambda, 0.1 * 201, 1e-9);
  EXPECT_NEAR(pid.lambda, integral_only.lambda + 0.1 * 10, 1e-6) << "settled: P = kp e, D = 0";
}

// GAE over one env and T = 3 with gamma 0.9, lambda 0.8, values V = (1, 2, 3, 4) (normalisers at
// identity), rewards (1, 1, 1): the episode is cut by its time limit after step 1 with final-state
// value 10, so step 1's delta is 1 + 0.9 x 10 - 2 = 8 and the chain stops there; a terminated
// episode (no bootstrap) has delta 1 - 2 = -1.
TEST(Gae, TruncatedEpisodeBootstrapsFromItsFinalStateAndATerminatedOneDoesNot) {
  for (bool truncated : {true, false}) {
    RolloutBuffer b(3, 1, 1, 1, 1, 1);
    for (int t = 0; t < 4; ++t) b.value_r[t] = float(t + 1);
    for (int t = 0; t < 3; ++t) b.reward[t] = 1;
    b.mask = {1, 1, 0, 1};  // the episode ended in step 1 (mask of slot 2)
    const float final_state[1] = {0};
    if (truncated) {
      b.add_truncated(1, 0, final_state);
      b.truncated_value_r[0] = 10;
    }
    ValueNormalizer identity;
    identity.m1 = 0, identity.m2 = 1, identity.debias = 1;  // mean 0, var 1
    b.compute_returns(0, identity, identity, 0.9f, 0.8f);
    const double delta2 = 1 + 0.9 * 4 - 3, delta1 = truncated ? 1 + 0.9 * 10 - 2 : 1 - 2.0;
    const double delta0 = 1 + 0.9 * 2 - 1;
    EXPECT_NEAR(b.adv_r[2], delta2, 1e-5);
    EXPECT_NEAR(b.adv_r[1], delta1, 1e-5) << (truncated ? "bootstrapped" : "terminal");
    EXPECT_NEAR(b.adv_r[0], delta0 + 0.9 * 0.8 * delta1, 1e-5);
    EXPECT_NEAR(b.ret_r[1], delta1 + 2, 1e-5);
  }
}

}  // namespace
}  // namespace safehands::rl
