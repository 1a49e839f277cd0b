// MACPAO (the seed paper, Sec. IV-B; algorithms_reference 5). Agents are updated in the order of
// their mean raw reward advantage (largest first). `paper` mode, eqs. 5-6: the k-th agent's
// ratio is f = rho_i h with h = clip(M, 1 - eps/2, 1 + eps/2), M the product of the earlier
// agents' ratios (detached); it maximizes the clipped reward surrogate S_R and keeps the
// pessimistic (max-clipped) cost surrogate S_C small through its Lagrange multiplier:
// loss = -S_R + lambda S_C, with MAPPO-L's dual step on lambda using f. `code` mode reproduces
// the reference: MAPPO-L with M = 1 and the clip schedule eps_k = 0.18 + 0.02 k / n.
#include <algorithm>
#include <numeric>

#include "rl/surrogate.hpp"
#include "rl/trainer.hpp"

namespace safehands::rl {

void update_macpao(UpdateContext& ctx) {
  RolloutBuffer& b = ctx.buffer;
  const TrainConfig& c = ctx.config;
  const bool paper = c.macpao_mode == "paper";
  const int n = b.T * b.N, agents = static_cast<int>(ctx.agents.size());
  // order: mean raw reward advantage, descending; ties to the larger id
  std::vector<double> mean_adv(agents, 0.0);
  for (int a = 0; a < agents; ++a) {
    for (int i = 0; i < n; ++i) mean_adv[a] += b.adv_r[size_t(a) * n + i];
    mean_adv[a] /= n;
  }
  std::vector<int> order(agents);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](int x, int y) { return mean_adv[x] != mean_adv[y] ? mean_adv[x] > mean_adv[y] : x > y; });
  std::vector<float> M(n, 1.0f), h(n), w_r(n), w_c(n), w(n), f(n), hybrid(n), ones(n, 1.0f);
  for (int k = 0; k < agents; ++k) {
    const int a = order[k];
    Agent& agent = ctx.agents[a];
    AgentStats& stats = ctx.stats.agent[a];
    const float eps = paper ? c.clip : c.clip * 0.9f + c.clip * 0.1f * float(k + 1) / float(agents);
    const Eigen::MatrixXf obs = b.obs_matrix(a, 0, b.T), act = b.action_matrix(a), logp_buf = b.logp_matrix(a);
    Eigen::MatrixXf logp_old;  // before this agent's update: its first epoch's log-probs
    const std::vector<float> adv_r = normalized_advantage(b, a, false, 1e-8f);
    const std::vector<float> adv_c = normalized_advantage(b, a, true, 1e-8f);
    for (int i = 0; i < n; ++i) h[i] = paper ? std::clamp(M[i], 1 - eps / 2, 1 + eps / 2) : 1.0f;
    for (int epoch = 0; epoch < c.ppo_epochs; ++epoch) {
      const Eigen::MatrixXf logp = agent.log_prob(obs, act);
      if (epoch == 0) logp_old = logp;
      const std::vector<float> lr = log_ratio(logp, logp_buf);
      for (int i = 0; i < n; ++i) f[i] = std::exp(lr[i]) * h[i];
      if (paper) {
        // d(S_R - lambda S_C) / d log_ratio, paper eqs. 5 and 6
        const float s_r = clipped_surrogate(lr.data(), h.data(), adv_r.data(), n, eps, w_r.data());
        const float s_c = clipped_cost_surrogate(lr.data(), h.data(), adv_c.data(), n, eps, w_c.data());
        for (int i = 0; i < n; ++i) w[i] = w_r[i] - float(agent.lambda) * w_c[i];
        stats.policy_loss = -s_r + agent.lambda * s_c;
      } else {
        for (int i = 0; i < n; ++i) hybrid[i] = adv_r[i] - float(agent.lambda) * adv_c[i];
        stats.policy_loss = -clipped_surrogate(lr.data(), ones.data(), hybrid.data(), n, eps, w.data());
      }
      stats.grad_norm = agent.policy_step(act, w.data(), c.entropy_coef);
      lagrange_step(agent, c, ctx.last_ep_cost[a], f, adv_c);
      critic_steps(agent, b, a, true, stats);
    }
    finish_agent_turn(ctx, a, obs, act, logp_buf, logp_old, eps, M);
  }
}

}  // namespace safehands::rl
