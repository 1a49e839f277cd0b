// HAPPO (Kuba et al. 2022): agents updated one after the other in a random order; each
// maximizes M min(rho A, clip(rho) A), its own clipped surrogate weighted by the (unclipped)
// product M of the ratios of the agents updated before it. No cost anywhere.
#include <cmath>

#include "rl/surrogate.hpp"
#include "rl/trainer.hpp"

namespace safehands::rl {

float happo_objective(const PolicyBatch& p, float* grad) {
  return factored_clipped_surrogate(p.log_ratio, p.factor, p.adv_r, p.n, p.eps, grad);
}

void update_happo(UpdateContext& ctx) {
  RolloutBuffer& b = ctx.buffer;
  const int n = b.T * b.N;
  UpdateWorkspace& ws = ctx.work.begin(n);
  for (int a : random_agent_order(ctx)) {
    Agent& agent = ctx.agents[a];
    AgentStats& stats = ctx.stats.agent[a];
    const auto obs = b.obs_matrix(a, 0, b.T), act = b.action_matrix(a), logp_buf = b.logp_matrix(a);
    const std::vector<float>& adv = normalized_reward_advantage(ctx, a, 1e-5f);
    for (int epoch = 0; epoch < ctx.config.ppo_epochs; ++epoch) {
      const Eigen::MatrixXf& logp = agent.log_prob(obs, act);
      if (epoch == 0) ws.logp_old = logp;  // before this agent's update: its first epoch's log-probs
      const std::vector<float>& lr = log_ratio(logp, logp_buf, ws.log_ratio);
      const PolicyBatch batch{n, lr.data(), ws.factor.data(), adv.data(), nullptr, 0, ctx.config.clip, ws.scratch.data()};
      stats.policy_loss = -happo_objective(batch, ws.weight.data());
      stats.grad_norm = agent.policy_step(obs, act, ws.weight.data(), ctx.config.entropy_coef);
      critic_steps(agent, b, a, false, stats);
    }
    // M <- M * this agent's ratio, full batch, unclipped
    finish_agent_turn(ctx, a, obs, act, logp_buf, ws.logp_old, ctx.config.clip);
  }
}

}  // namespace safehands::rl
