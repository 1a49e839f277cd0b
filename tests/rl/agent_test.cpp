// The agent's shared steps: a critic step lowers its value loss on a fixed batch; a policy step
// with positive surrogate weights makes those actions more likely and with negative weights less;
// gradient clipping bounds the step; critics start at zero.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "rl/agent.hpp"
#include "rl/surrogate.hpp"

namespace safehands::rl {
namespace {

Eigen::MatrixXf batch(int rows, int cols, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> n(0, 1);
  Eigen::MatrixXf x(rows, cols);
  for (int i = 0; i < x.size(); ++i) x.data()[i] = n(rng);
  return x;
}

TEST(Agent, CriticStepsFitReturns) {
  NetworkConfig cfg;
  cfg.hidden = 32;
  Agent agent(6, 8, 3, cfg, 1);
  const Eigen::MatrixXf state = batch(8, 64, 2);
  EXPECT_EQ(agent.value_r(state).norm(), 0.0f) << "gain-0 heads start at 0";
  std::vector<float> ret(64);
  for (int i = 0; i < 64; ++i) ret[i] = 2.0f * state(0, i) + 1.0f;  // a learnable function of the state
  float first = 0, last = 0;
  for (int it = 0; it < 200; ++it) {
    const Eigen::MatrixXf v_old = agent.value_r(state);  // no clipping pressure: v_old = v
    const float loss = agent.critic_step(false, state, v_old.data(), ret.data(), 64);
    if (it == 0) first = loss;
    last = loss;
  }
  EXPECT_LT(last, 0.05f * first);
}

TEST(Agent, PolicyStepFollowsTheSurrogateWeights) {
  NetworkConfig cfg;
  cfg.hidden = 32;
  for (float sign : {1.0f, -1.0f}) {
    Agent agent(6, 8, 3, cfg, 3);
    const Eigen::MatrixXf obs = batch(6, 32, 4);
    const Eigen::MatrixXf actions = agent.mean(obs) + 0.3f * batch(3, 32, 5);
    const Eigen::MatrixXf logp0 = agent.log_prob(obs, actions);
    // the PPO surrogate at ratio 1 with advantages of one sign
    std::vector<float> zero(32, 0.0f), ones(32, 1.0f), adv(32, sign), w(32);
    clipped_surrogate(zero.data(), ones.data(), adv.data(), 32, 0.2f, w.data());
    for (int it = 0; it < 5; ++it) {
      agent.log_prob(obs, actions);
      agent.policy_step(obs, actions, w.data(), 0.0f);
    }
    const float change = (agent.log_prob(obs, actions) - logp0).sum();
    EXPECT_GT(sign * change, 0.0f) << "advantage sign " << sign;
  }
}

TEST(Agent, GradientClippingBoundsTheReportedNorm) {
  NetworkConfig cfg;
  cfg.hidden = 16;
  cfg.max_grad_norm = 1e-3f;
  Agent agent(4, 4, 2, cfg, 6);
  const Eigen::MatrixXf obs = batch(4, 16, 7);
  const Eigen::MatrixXf actions = batch(2, 16, 8);
  std::vector<float> w(16, 100.0f);
  agent.log_prob(obs, actions);
  const float norm = agent.policy_step(obs, actions, w.data(), 0.0f);
  EXPECT_GT(norm, 1e-2f) << "the raw gradient is large";
  // what Adam saw: the clipped gradients, left in the buffers
  double sq = agent.dist.gp.squaredNorm();
  for (const auto& g : agent.actor.gradients()) sq += g.squaredNorm();
  EXPECT_LE(std::sqrt(sq), 1e-3 * (1 + 1e-3));
}

// A policy step back-propagates through the forward pass of the last log_prob(): the gradient
// it uses must be the gradient at that batch, and a step whose pass is gone (another forward,
// or changed parameters) is refused instead of silently using the wrong activations.
TEST(Agent, PolicyStepsUseTheLogProbPassOfTheirBatchOrRefuse) {
  NetworkConfig cfg;
  cfg.hidden = 16;
  Agent agent(5, 5, 2, cfg, 9);
  const Eigen::MatrixXf obs = batch(5, 12, 10), other = batch(5, 12, 11), actions = batch(2, 12, 12);
  std::vector<float> w(12);
  for (int i = 0; i < 12; ++i) w[i] = 0.1f * float(i) - 0.5f;
  // the gradient after unrelated passes in between equals the one right after log_prob
  PolicyVector<float> g1, g2, g3;
  agent.log_prob(obs, actions);
  agent.policy_gradient(obs, actions, w.data(), g1);
  agent.mean(other);
  agent.log_prob(obs, actions);
  agent.policy_gradient(obs, actions, w.data(), g2);
  agent.policy_gradient(obs, actions, w.data(), g3);  // the pass survives a gradient
  EXPECT_GT(g1.dot(g1), 0.0f);
  for (const PolicyVector<float>* g : {&g2, &g3}) {
    EXPECT_EQ(g->p, g1.p);
    for (size_t k = 0; k < g1.net.size(); ++k) EXPECT_EQ(g->net[k], g1.net[k]) << "tensor " << k;
  }
  agent.mean(other);
  EXPECT_THROW(agent.policy_step(obs, actions, w.data(), 0.0f), std::logic_error) << "another pass since log_prob";
  agent.log_prob(obs, actions);
  agent.policy_step(obs, actions, w.data(), 0.0f);
  EXPECT_THROW(agent.policy_step(obs, actions, w.data(), 0.0f), std::logic_error) << "the step changed the actor";
  agent.log_prob(obs, actions);
  agent.policy_parameters(g1);
  agent.set_policy_parameters(g1);
  EXPECT_THROW(agent.policy_gradient(obs, actions, w.data(), g2), std::logic_error) << "parameters were set";
  agent.log_prob(obs, actions);
  EXPECT_THROW(agent.policy_gradient(batch(5, 7, 14), batch(2, 7, 13), w.data(), g2), std::logic_error)
      << "another batch size";
}

// The multiplier and everything its rules remember come back from an archive: a PID memory
// after rising and falling costs (its integral, both averages, a full history of smoothed
// costs) and Adam's moments; the next updates of the copy equal the original's.
TEST(Agent, MultiplierMemoryRoundTripsThroughTheArchive) {
  NetworkConfig net;
  net.hidden = 4;
  net.blocks = 1;
  Agent original(2, 3, 1, net, 0), copy(2, 3, 1, net, 1);
  const PidGains gains{0.1, 0.01, 0.5, 0.8, 3};
  original.lambda_memory.pid_integral = 0.7;
  for (double cost : {30.0, 40.0, 55.0, 20.0, 45.0}) {
    original.lambda = pid_lambda_step(original.lambda_memory, gains, cost, 25);
    adam_lambda_step(original.lambda, original.lambda_memory, 0.035, cost, 25);
  }
  ArchiveWriter out;
  save_agent(out, original);
  ArchiveReader in(out.bytes, "test archive");
  load_agent(in, copy);
  EXPECT_EQ(copy.lambda, original.lambda);
  EXPECT_EQ(copy.lambda_memory.pid_cost_history, original.lambda_memory.pid_cost_history);
  ASSERT_EQ(copy.lambda_memory.pid_cost_history.size(), 3u);
  for (double cost : {60.0, 10.0, 70.0}) {
    EXPECT_EQ(pid_lambda_step(copy.lambda_memory, gains, cost, 25),
              pid_lambda_step(original.lambda_memory, gains, cost, 25));
    EXPECT_EQ(adam_lambda_step(0.5, copy.lambda_memory, 0.035, cost, 25),
              adam_lambda_step(0.5, original.lambda_memory, 0.035, cost, 25));
  }
}

}  // namespace
}  // namespace safehands::rl
