#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "rl/side_by_side.hpp"
#include "rl/trainer.hpp"

namespace safehands::rl {

UpdateWorkspace& UpdateWorkspace::begin(int n) {
  factor.assign(size_t(n), 1.0f);
  weight.resize(size_t(n)), ratio.resize(size_t(n));
  scratch.resize(2 * size_t(n));
  return *this;
}

size_t UpdateWorkspace::bytes() const {
  size_t floats = 0;
  for (const std::vector<float>* v : {&factor, &weight, &ratio, &log_ratio, &turn_log_ratio, &scratch, &adv_r, &adv_c})
    floats += v->size();
  floats += size_t(logp_old.size() + cpo.mean_old.size() + cpo.kl.size());
  return floats * sizeof(float);
}

const std::vector<int>& random_agent_order(UpdateContext& ctx) {
  std::vector<int>& order = ctx.work.order;
  order.resize(ctx.agents.size());
  std::iota(order.begin(), order.end(), 0);
  std::mt19937_64 rng(ctx.config.seed * 1000003 + ctx.iteration);
  std::shuffle(order.begin(), order.end(), rng);
  return order;
}

const std::vector<int>& advantage_agent_order(const RolloutBuffer& b, const Communicator& comm, UpdateWorkspace& work) {
  const int n = b.T * b.N;
  std::vector<double>& mean_adv = work.mean_advantage;
  mean_adv.assign(size_t(b.agents), 0.0);
  for (int a = 0; a < b.agents; ++a)
    for (int i = 0; i < n; ++i) mean_adv[a] += b.adv_r[size_t(a) * n + i];
  comm.sum(mean_adv.data(), mean_adv.size());
  for (int a = 0; a < b.agents; ++a) mean_adv[a] /= double(n) * comm.size();
  std::vector<int>& order = work.order;
  order.resize(size_t(b.agents));
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](int x, int y) { return mean_adv[x] != mean_adv[y] ? mean_adv[x] > mean_adv[y] : x > y; });
  return order;
}

void normalized_advantage(const RolloutBuffer& b, int agent, bool cost, float eps, float std_floor,
                          const Communicator& comm, std::vector<float>& out) {
  const size_t n = size_t(b.T) * b.N;
  const double total = double(n) * comm.size();  // the batch over every rank
  const float* adv = (cost ? b.adv_c : b.adv_r).data() + agent * n;
  double mean = 0, sq = 0;
  for (size_t i = 0; i < n; ++i) mean += adv[i];
  comm.sum(&mean, 1);
  mean /= total;
  for (size_t i = 0; i < n; ++i) sq += (adv[i] - mean) * (adv[i] - mean);
  comm.sum(&sq, 1);
  const double std = std::max<double>(std::sqrt(sq / std::max<double>(1, total - 1)), std_floor);  // unbiased, as torch.std
  out.resize(n);
  for (size_t i = 0; i < n; ++i) out[i] = float((adv[i] - mean) / (std + eps));
}

const std::vector<float>& normalized_reward_advantage(UpdateContext& ctx, int agent, float eps) {
  normalized_advantage(ctx.buffer, agent, false, eps, 0, ctx.comm, ctx.work.adv_r);
  return ctx.work.adv_r;
}

const std::vector<float>& normalized_cost_advantage(UpdateContext& ctx, int agent, float eps) {
  normalized_advantage(ctx.buffer, agent, true, eps, ctx.config.cost_advantage_std_floor, ctx.comm, ctx.work.adv_c);
  return ctx.work.adv_c;
}

const std::vector<float>& log_ratio(const Agent::ConstRef& logp_new, const Agent::ConstRef& logp_ref,
                                    std::vector<float>& r) {
  // summed in the order of the action dimensions: Eigen's reductions start their packets at the
  // first aligned element, and a rollout buffer's columns lie where its allocation put them
  r.resize(size_t(logp_new.cols()));
  for (Eigen::Index i = 0; i < logp_new.cols(); ++i) {
    float sum = 0;
    for (Eigen::Index d = 0; d < logp_new.rows(); ++d) sum += logp_new(d, i) - logp_ref(d, i);
    r[size_t(i)] = sum;
  }
  return r;
}

void critic_steps(Agent& agent, RolloutBuffer& b, int a, bool with_cost, AgentStats& stats) {
  const int n = b.T * b.N;
  const auto state = b.state_matrix(0, b.T);  // a view: the critics read the buffer in place
  auto reward_step = [&] {
    stats.value_loss = agent.critic_step(false, state, b.value_r_at(a, 0), b.ret_r.data() + size_t(a) * n, n);
  };
  auto cost_step = [&] {
    stats.cost_value_loss = agent.critic_step(true, state, b.value_c_at(a, 0), b.ret_c.data() + size_t(a) * n, n);
  };
  if (!with_cost) return reward_step();
  // With ranks the two steps run in order: their gradient reductions are collectives that one
  // thread at a time may enter (MPI's funneled mode), in the same order on every rank.
  side_by_side(reward_step, cost_step, agent.comm->size() == 1);
}

void record_policy_stats(UpdateContext& ctx, int a, const Agent::ConstRef& logp_updated,
                         const Agent::ConstRef& logp_rollout, float eps) {
  Agent& agent = ctx.agents[a];
  const std::vector<float>& lr = log_ratio(logp_updated, logp_rollout, ctx.work.turn_log_ratio);
  double kl = 0;
  long clipped = 0;
  for (float x : lr) {
    const double r = std::exp(double(x));
    kl += (r - 1) - double(x);  // unbiased and non-negative (Schulman's k3)
    clipped += (r < 1 - eps || r > 1 + eps) ? 1 : 0;
  }
  AgentStats& s = ctx.stats.agent[a];
  s.kl = kl / std::max<size_t>(1, lr.size());
  s.clip_fraction = double(clipped) / std::max<size_t>(1, lr.size());
  s.entropy = agent.dist.entropy();
}

void finish_agent_turn(UpdateContext& ctx, int a, const Agent::ConstRef& obs, const Agent::ConstRef& act,
                       const Agent::ConstRef& logp_rollout, const Agent::ConstRef& logp_old, float eps) {
  const Eigen::MatrixXf& logp_new = ctx.agents[a].log_prob(obs, act);  // once, for both uses
  record_policy_stats(ctx, a, logp_new, logp_rollout, eps);
  const std::vector<float>& change = log_ratio(logp_new, logp_old, ctx.work.turn_log_ratio);
  std::vector<float>& factor = ctx.work.factor;
  for (size_t i = 0; i < factor.size(); ++i) factor[i] *= std::exp(change[i]);
}

void lagrange_step(Agent& agent, const TrainConfig& c, double ep_cost, const std::vector<float>& ratio,
                   const std::vector<float>& adv_c) {
  // lambda <- max(0, lambda + lr ((J_c - d)(1 - gamma) + mean(rho A_C)))  (the reference's rule)
  if (c.lambda_rule != LambdaRule::kReference) return;
  double m = 0;
  for (size_t i = 0; i < ratio.size(); ++i) m += ratio[i] * adv_c[i];
  m /= std::max<size_t>(1, ratio.size());
  m = agent.comm->average(m);
  agent.lambda = std::max(0.0, agent.lambda + c.lambda_lr * ((ep_cost - c.cost_limit) * (1 - c.gamma) + m));
}

void lagrange_iteration_step(Agent& agent, const TrainConfig& c, double ep_cost) {
  if (c.lambda_rule == LambdaRule::kAdam)
    agent.lambda = adam_lambda_step(agent.lambda, agent.lambda_memory, c.lambda_lr, ep_cost, c.cost_limit);
  else if (c.lambda_rule == LambdaRule::kPid)
    agent.lambda = pid_lambda_step(agent.lambda_memory, c.lambda_pid, ep_cost, c.cost_limit);
}

}  // namespace safehands::rl
