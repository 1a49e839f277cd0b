#include "rl/evaluate.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace safehands::rl {

namespace {
void mean_std(const std::vector<double>& x, double& mean, double& std) {
  mean = 0;
  for (double v : x) mean += v;
  mean /= double(x.size());
  double sq = 0;
  for (double v : x) sq += (v - mean) * (v - mean);
  std = std::sqrt(sq / double(x.size()));  // over the K episodes themselves, not an estimate
}
}  // namespace

EvalResult evaluate(MultiAgentEnv& env, std::vector<Agent>& agents, int episodes) {
  if (episodes < 1) throw std::invalid_argument("evaluate: episodes must be >= 1, got " + std::to_string(episodes));
  const int N = env.num_envs(), od = env.obs_dim(), ad = env.act_dim();
  for (const Agent& a : agents)
    if (a.actor.in_dim() != od || a.actor.out_dim() != ad)
      throw std::invalid_argument("evaluate: the policy takes " + std::to_string(a.actor.in_dim()) +
                                  " observations and gives " + std::to_string(a.actor.out_dim()) +
                                  " actions; the env has " + std::to_string(od) + " and " + std::to_string(ad));
  std::vector<int> quota(N), done(N, 0), length(N, 0);
  for (int n = 0; n < N; ++n) quota[n] = episodes / N + (n < episodes % N ? 1 : 0);
  std::vector<double> ret_acc(N, 0), cost_acc(size_t(N) * 2, 0);
  std::vector<double> returns, costs[2], lengths;
  int successes = 0;
  std::vector<float> actions(size_t(N) * 2 * ad);
  env.reset();
  Eigen::MatrixXf obs(od, N);
  while (int(returns.size()) < episodes) {
    for (int a = 0; a < 2; ++a) {
      for (int n = 0; n < N; ++n)
        for (int d = 0; d < od; ++d) obs(d, n) = env.obs()[(size_t(n) * 2 + a) * od + d];
      const Eigen::MatrixXf& mean = agents[a].mean(obs);
      for (int n = 0; n < N; ++n)
        for (int d = 0; d < ad; ++d) actions[(size_t(n) * 2 + a) * ad + d] = mean(d, n);
    }
    env.step(actions);
    for (int n = 0; n < N; ++n) {
      if (done[n] >= quota[n]) continue;
      ret_acc[n] += env.reward()[n];
      for (int a = 0; a < 2; ++a) cost_acc[n * 2 + a] += env.cost()[n * 2 + a];
      ++length[n];
      if (env.done(n)) {
        returns.push_back(ret_acc[n]);
        for (int a = 0; a < 2; ++a) costs[a].push_back(cost_acc[n * 2 + a]), cost_acc[n * 2 + a] = 0;
        lengths.push_back(length[n]);
        successes += env.success(n) ? 1 : 0;
        ret_acc[n] = 0, length[n] = 0, ++done[n];
      }
    }
  }
  EvalResult r;
  r.episodes = episodes;
  mean_std(returns, r.return_mean, r.return_std);
  for (int a = 0; a < 2; ++a) mean_std(costs[a], r.cost_mean[a], r.cost_std[a]);
  double unused;
  mean_std(lengths, r.length_mean, unused);
  r.success_rate = double(successes) / episodes;
  r.success_stderr = std::sqrt(r.success_rate * (1 - r.success_rate) / episodes);
  return r;
}

}  // namespace safehands::rl
