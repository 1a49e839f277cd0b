// MACPO (Gu et al. 2023, in the textbook form of docs/design.md §6.5): HAPPO's
// sequential order and factor, and per agent one CPO step (cpo.hpp) in its policy's parameter
// space: natural-gradient directions F^-1 g and F^-1 b by conjugate gradient on the exact
// Fisher-vector product (damping 0.1), the dual step, then a backtracking line search that keeps
// the true KL under delta, improves the reward surrogate (when feasible) and does not raise the
// cost surrogate by more than the slack. Critics take one step each before the actor.
#include <algorithm>
#include <cmath>

#include "rl/cpo.hpp"
#include "rl/trainer.hpp"

namespace safehands::rl {

namespace {
// The mean over the ranks of a vector of the policy's parameter space (a Fisher product).
void average(const Communicator& comm, PolicyVector<float>& v) {
  if (comm.size() == 1) return;
  std::vector<Eigen::Map<Eigen::VectorXf>> views;
  for (auto& t : v.net) views.emplace_back(t.data(), t.size());
  views.emplace_back(v.p.data(), v.p.size());
  comm.average(views);
}
}  // namespace

void update_macpo(UpdateContext& ctx) {
  RolloutBuffer& b = ctx.buffer;
  const TrainConfig& cfg = ctx.config;
  const int n = b.T * b.N;
  UpdateWorkspace& ws = ctx.work.begin(n);
  UpdateWorkspace::Cpo& cpo = ws.cpo;
  std::vector<float>&wg = ws.weight, &wb = ws.ratio;  // the two surrogates' weights
  for (int a : random_agent_order(ctx)) {
    Agent& agent = ctx.agents[a];
    AgentStats& stats = ctx.stats.agent[a];
    critic_steps(agent, b, a, true, stats);
    const auto obs = b.obs_matrix(a, 0, b.T), act = b.action_matrix(a), logp_buf = b.logp_matrix(a);
    ws.logp_old = agent.log_prob(obs, act);
    const std::vector<float>& adv_r = normalized_reward_advantage(ctx, a, 1e-5f);
    const std::vector<float>& adv_c = normalized_cost_advantage(ctx, a, 1e-5f);
    // surrogates S = mean(rho factor A) at the policy of `logp` and their gradients (weights
    // d S / d log_ratio)
    auto surrogates = [&](const Eigen::MatrixXf& logp, double& s_r, double& s_c) {
      const std::vector<float>& lr = log_ratio(logp, logp_buf, ws.log_ratio);
      s_r = s_c = 0;
      for (int i = 0; i < n; ++i) {
        const double f = std::exp(lr[i]) * ws.factor[i];
        wg[i] = float(f * adv_r[i] / n);
        wb[i] = float(f * adv_c[i] / n);
        s_r += f * adv_r[i] / n;
        s_c += f * adv_c[i] / n;
      }
      double s[2] = {s_r, s_c};
      ctx.comm.average(s, 2);
      s_r = s[0], s_c = s[1];
    };
    double s_r0, s_c0;
    surrogates(ws.logp_old, s_r0, s_c0);  // the gradients below run through logp_old's pass
    agent.policy_gradient(obs, act, wg.data(), cpo.g);
    agent.policy_gradient(obs, act, wb.data(), cpo.b);
    // natural directions: the Fisher product reads the actor's passes over `obs` (on a batch of
    // one pass, the one mean() leaves)
    cpo.mean_old = agent.mean(obs);
    cpo.std_old = agent.dist.std();
    auto fvp = [&](const PolicyVector<float>& v, PolicyVector<float>& fv) {
      cpo.fisher(agent.actor, agent.dist, v, 0.1f, fv, n, [&](auto&& f) { agent.for_each_actor_pass(obs, f); });
      average(ctx.comm, fv);
    };
    cpo.cg.solve(fvp, cpo.g, cfg.cg_iterations, cpo.vg);
    cpo.cg.solve(fvp, cpo.b, cfg.cg_iterations, cpo.vb);
    const PolicyVector<float>&g = cpo.g, &bvec = cpo.b, &vg = cpo.vg, &vb = cpo.vb;
    const double q = g.dot(vg), r = g.dot(vb), s = bvec.dot(vb);
    const double c = (ctx.last_ep_cost[a] - cfg.cost_limit) * (1 - cfg.gamma);
    const CpoDual dual = cpo_dual(q, r, s, c, cfg.kl_threshold, bvec.dot(bvec) > 1e-8);
    PolicyVector<float>& x = cpo.x;
    if (dual.which_case > 0) {
      x = vg;
      x.axpy(float(-dual.nu), vb);
      x.scale(float(1 / dual.lambda));
    } else {
      x = vb;
      x.scale(float(-dual.nu));
    }
    const float norm = std::sqrt(x.dot(x));
    if (norm > 0.5f) x.scale(0.5f / norm);
    stats.grad_norm = norm;
    stats.policy_loss = -s_r0;
    // backtracking line search on theta0 + fraction 0.5^i x
    agent.policy_parameters(cpo.theta0);
    bool accepted = false;
    for (int i = 0; i < cfg.line_search_steps && !accepted; ++i) {
      cpo.theta = cpo.theta0;
      cpo.theta.axpy(cfg.cpo_fraction * std::pow(0.5f, float(i)), x);
      agent.set_policy_parameters(cpo.theta);
      double s_r, s_c;
      surrogates(agent.log_prob(obs, act), s_r, s_c);
      cpo.kl.resize(cpo.mean_old.rows(), cpo.mean_old.cols());
      diag_gaussian_kl<float>(cpo.mean_old, cpo.std_old, agent.mean(obs), agent.dist.std(), cpo.kl);
      const double kl = ctx.comm.average(double(cpo.kl.colwise().sum().mean()));
      accepted = kl < cfg.kl_threshold && (dual.which_case <= 1 || s_r > s_r0) && s_c - s_c0 <= std::max(-c, 0.0);
    }
    if (!accepted) agent.set_policy_parameters(cpo.theta0);
    finish_agent_turn(ctx, a, obs, act, logp_buf, ws.logp_old, cfg.clip);
  }
}

}  // namespace safehands::rl
