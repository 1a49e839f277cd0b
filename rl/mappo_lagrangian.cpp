// MAPPO-Lagrangian (Gu et al. 2023; algorithms_reference 4): HAPPO's sequential update with the
// hybrid advantage A_R - lambda A_C, a cost critic, and a dual-ascent step on each agent's
// lambda after every actor step.
#include <cmath>

#include "rl/surrogate.hpp"
#include "rl/trainer.hpp"

namespace safehands::rl {

void update_mappo_lagrangian(UpdateContext& ctx) {
  RolloutBuffer& b = ctx.buffer;
  const int n = b.T * b.N;
  const std::vector<int> order = random_agent_order(ctx);
  std::vector<float> factor(n, 1.0f), w(n), hybrid(n), ratio(n);
  for (int a : order) {
    Agent& agent = ctx.agents[a];
    AgentStats& stats = ctx.stats.agent[a];
    const Eigen::MatrixXf obs = b.obs_matrix(a, 0, b.T), act = b.action_matrix(a), logp_buf = b.logp_matrix(a);
    Eigen::MatrixXf logp_old;  // before this agent's update: its first epoch's log-probs
    const std::vector<float> adv_r = normalized_advantage(b, a, false, 1e-8f);
    const std::vector<float> adv_c = normalized_advantage(b, a, true, 1e-8f);
    for (int epoch = 0; epoch < ctx.config.ppo_epochs; ++epoch) {
      for (int i = 0; i < n; ++i) hybrid[i] = adv_r[i] - float(agent.lambda) * adv_c[i];
      const Eigen::MatrixXf logp = agent.log_prob(obs, act);
      if (epoch == 0) logp_old = logp;
      const std::vector<float> lr = log_ratio(logp, logp_buf);
      for (int i = 0; i < n; ++i) ratio[i] = std::exp(lr[i]);
      stats.policy_loss = -clipped_surrogate(lr.data(), factor.data(), hybrid.data(), n, ctx.config.clip, w.data());
      stats.grad_norm = agent.policy_step(act, w.data(), ctx.config.entropy_coef);
      lagrange_step(agent, ctx.config, ctx.last_ep_cost[a], ratio, adv_c);
      critic_steps(agent, b, a, true, stats);
    }
    finish_agent_turn(ctx, a, obs, act, logp_buf, logp_old, ctx.config.clip, factor);
  }
}

}  // namespace safehands::rl
