// MACPAO (the seed paper, Sec. IV-B). Agents are updated in the order of their mean raw reward
// advantage (largest first; agent_order: random for a random permutation). `paper` mode,
// eqs. 5-6: the k-th agent's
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

float macpao_clip(const TrainConfig& c, int k, int agents) {
  return c.macpao_mode == MacpaoMode::kPaper ? c.clip : c.clip * 0.9f + c.clip * 0.1f * float(k + 1) / float(agents);
}

float macpao_objective(MacpaoMode mode, const PolicyBatch& p, float* grad) {
  float* h = p.scratch;
  float* w_c = p.scratch + p.n;
  if (mode == MacpaoMode::kCode) {
    for (int i = 0; i < p.n; ++i) h[i] = 1, w_c[i] = p.adv_r[i] - float(p.lambda) * p.adv_c[i];
    return clipped_surrogate(p.log_ratio, h, w_c, p.n, p.eps, grad);
  }
  // h = clip(M, 1 - eps/2, 1 + eps/2), f = rho h; d(S_R - lambda S_C) / d log_ratio, eqs. 5 and 6
  for (int i = 0; i < p.n; ++i) h[i] = std::clamp(p.factor[i], 1 - p.eps / 2, 1 + p.eps / 2);
  const float s_r = clipped_surrogate(p.log_ratio, h, p.adv_r, p.n, p.eps, grad);
  const float s_c = clipped_cost_surrogate(p.log_ratio, h, p.adv_c, p.n, p.eps, w_c);
  for (int i = 0; i < p.n; ++i) grad[i] -= float(p.lambda) * w_c[i];
  return s_r - float(p.lambda) * s_c;
}

void update_macpao(UpdateContext& ctx) {
  RolloutBuffer& b = ctx.buffer;
  const TrainConfig& c = ctx.config;
  const bool paper = c.macpao_mode == MacpaoMode::kPaper;
  const int n = b.T * b.N, agents = static_cast<int>(ctx.agents.size());
  UpdateWorkspace& ws = ctx.work.begin(n);
  const std::vector<int>& order =
      c.agent_order == AgentOrder::kRandom ? random_agent_order(ctx) : advantage_agent_order(b, ctx.comm, ws);
  const std::vector<float>& M = ws.factor;
  for (int k = 0; k < agents; ++k) {
    const int a = order[k];
    Agent& agent = ctx.agents[a];
    AgentStats& stats = ctx.stats.agent[a];
    const float eps = macpao_clip(c, k, agents);
    const auto obs = b.obs_matrix(a, 0, b.T), act = b.action_matrix(a), logp_buf = b.logp_matrix(a);
    const std::vector<float>& adv_r = normalized_reward_advantage(ctx, a, 1e-8f);
    const std::vector<float>& adv_c = normalized_cost_advantage(ctx, a, 1e-8f);
    for (int epoch = 0; epoch < c.ppo_epochs; ++epoch) {
      const Eigen::MatrixXf& logp = agent.log_prob(obs, act);
      if (epoch == 0) ws.logp_old = logp;  // before this agent's update: its first epoch's log-probs
      const std::vector<float>& lr = log_ratio(logp, logp_buf, ws.log_ratio);
      // the dual step reads the ratio the surrogate clips: f = rho h (paper), rho (code)
      std::vector<float>& f = ws.ratio;
      for (int i = 0; i < n; ++i) f[i] = std::exp(lr[i]) * (paper ? std::clamp(M[i], 1 - eps / 2, 1 + eps / 2) : 1.0f);
      const PolicyBatch batch{n, lr.data(), M.data(), adv_r.data(), adv_c.data(), agent.lambda, eps, ws.scratch.data()};
      stats.policy_loss = -macpao_objective(c.macpao_mode, batch, ws.weight.data());
      stats.grad_norm = agent.policy_step(obs, act, ws.weight.data(), c.entropy_coef);
      lagrange_step(agent, c, ctx.last_ep_cost[a], f, adv_c);
      critic_steps(agent, b, a, true, stats);
    }
    finish_agent_turn(ctx, a, obs, act, logp_buf, ws.logp_old, eps);
  }
}

}  // namespace safehands::rl
