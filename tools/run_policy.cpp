#include "tools/run_policy.hpp"

#include <stdexcept>

#include "rl/checkpoint.hpp"
#include "tasks/vec_env.hpp"
#include "tools/run_dir.hpp"

namespace safehands::tools {

RunPolicy load_run_policy(const std::string& run_dir, const std::string& which) {
  check_run_dir(run_dir);
  RunPolicy p;
  apply_yaml_file(p.config, run_dir + "/config.yaml");
  p.checkpoint = checkpoint_path(run_dir, which);
  const rl::Checkpoint ckpt = rl::read_checkpoint(p.checkpoint);
  if (ckpt.info.task != p.config.task)
    throw std::runtime_error(p.checkpoint + " is a '" + ckpt.info.task + "' checkpoint, the run's task is '" +
                             p.config.task + "'");
  if (ckpt.info.algorithm != p.config.algo)
    throw std::runtime_error(p.checkpoint + " is a '" + ckpt.info.algorithm + "' checkpoint, the run's algorithm is '" +
                             p.config.algo + "'");
  p.iteration = ckpt.info.iteration;
  // the task's sizes from a one-env instance
  EnvConfig ec = p.config.env_config();
  ec.num_envs = 1;
  const auto env = make_env(task_from_name(p.config.task), ec);
  p.obs_dim = env->obs_dim(), p.state_dim = env->state_dim(), p.act_dim = env->act_dim();
  for (int a = 0; a < 2; ++a) p.agents.emplace_back(p.obs_dim, p.state_dim, p.act_dim, p.config.train.network, a);
  rl::restore_agents(ckpt, p.checkpoint, p.agents);
  return p;
}

void mean_actions(RunPolicy& p, const float* obs, int n, float* actions) {
  Eigen::MatrixXf o(p.obs_dim, n);
  for (int a = 0; a < 2; ++a) {
    for (int i = 0; i < n; ++i)
      for (int d = 0; d < p.obs_dim; ++d) o(d, i) = obs[(size_t(i) * 2 + a) * p.obs_dim + d];
    const Eigen::MatrixXf& mean = p.agents[a].mean(o);
    for (int i = 0; i < n; ++i)
      for (int d = 0; d < p.act_dim; ++d) actions[(size_t(i) * 2 + a) * p.act_dim + d] = mean(d, i);
  }
}

}  // namespace safehands::tools
