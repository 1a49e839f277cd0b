// MAPPO-Lagrangian (Gu et al. 2023): HAPPO's sequential update, M min(rho A_h, clip(rho) A_h),
// with the hybrid advantage A_h = A_R - lambda A_C, a cost critic, and a dual-ascent step on
// each agent's lambda after every actor step.
#include <cmath>

#include "rl/surrogate.hpp"
#include "rl/trainer.hpp"

namespace safehands::rl {

float mappo_l_objective(const PolicyBatch& p, float* grad) {
  float* hybrid = p.scratch;
  for (int i = 0; i < p.n; ++i) hybrid[i] = p.adv_r[i] - float(p.lambda) * p.adv_c[i];
  return factored_clipped_surrogate(p.log_ratio, p.factor, hybrid, p.n, p.eps, grad);
}

void update_mappo_lagrangian(UpdateContext& ctx) {
  RolloutBuffer& b = ctx.buffer;
  const int n = b.T * b.N;
  UpdateWorkspace& ws = ctx.work.begin(n);
  for (int a : random_agent_order(ctx)) {
    Agent& agent = ctx.agents[a];
    AgentStats& stats = ctx.stats.agent[a];
    const auto obs = b.obs_matrix(a, 0, b.T), act = b.action_matrix(a), logp_buf = b.logp_matrix(a);
    const std::vector<float>& adv_r = normalized_reward_advantage(ctx, a, 1e-8f);
    const std::vector<float>& adv_c = normalized_cost_advantage(ctx, a, 1e-8f);
    for (int epoch = 0; epoch < ctx.config.ppo_epochs; ++epoch) {
      const Eigen::MatrixXf& logp = agent.log_prob(obs, act);
      if (epoch == 0) ws.logp_old = logp;  // before this agent's update: its first epoch's log-probs
      const std::vector<float>& lr = log_ratio(logp, logp_buf, ws.log_ratio);
      for (int i = 0; i < n; ++i) ws.ratio[i] = std::exp(lr[i]);
      const PolicyBatch batch{n, lr.data(), ws.factor.data(), adv_r.data(), adv_c.data(), agent.lambda, ctx.config.clip,
                              ws.scratch.data()};
      stats.policy_loss = -mappo_l_objective(batch, ws.weight.data());
      stats.grad_norm = agent.policy_step(obs, act, ws.weight.data(), ctx.config.entropy_coef);
      lagrange_step(agent, ctx.config, ctx.last_ep_cost[a], ws.ratio, adv_c);
      critic_steps(agent, b, a, true, stats);
    }
    finish_agent_turn(ctx, a, obs, act, logp_buf, ws.logp_old, ctx.config.clip);
  }
}

}  // namespace safehands::rl
