// safehands eval: a run's checkpoint with deterministic (mean) actions for K episodes on envs
// seeded apart from training (seed + 1000003, so the episodes are not the training ones),
// reporting mean and std of the return and of each agent's cost; also written to
// DIR/eval/<checkpoint>-iteration-<N>-<K>-episodes.json.
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "engine/parallel.hpp"
#include "rl/checkpoint.hpp"
#include "rl/evaluate.hpp"
#include "rl/task_env.hpp"
#include "tools/commands.hpp"
#include "tools/run_config.hpp"
#include "tools/npz.hpp"
#include "tools/run_dir.hpp"
#include "tools/run_policy.hpp"

namespace safehands::tools {

int eval_command(const EvalOptions& o) {
  if (o.episodes < 1) throw std::invalid_argument("--episodes must be >= 1");
  RunPolicy policy = load_run_policy(o.run_dir, o.checkpoint);
  const RunConfig& cfg = policy.config;
  if (cfg.threads > 0) set_engine_threads(cfg.threads);
  EnvConfig ec = cfg.env_config();
  ec.num_envs = std::min(o.num_envs.value_or(cfg.env.num_envs), o.episodes);
  ec.seed = cfg.seed + 1000003;
  auto env = make_env(task_from_name(cfg.task), ec);
  TaskEnv adapter(*env);
  if (!o.dump_actions.empty()) {
    // the first step's observations and the policy's mean actions for them
    std::vector<float> actions(size_t(ec.num_envs) * 2 * policy.act_dim);
    mean_actions(policy, env->obs.data(), ec.num_envs, actions.data());
    NpzWriter npz;
    npz.add("obs", {long(ec.num_envs), 2, long(policy.obs_dim)}, env->obs.data());
    npz.add("actions", {long(ec.num_envs), 2, long(policy.act_dim)}, actions.data());
    npz.write(o.dump_actions);
  }
  const rl::EvalResult r = rl::evaluate(adapter, policy.agents, o.episodes);
  std::printf("%s %s, checkpoint %s (iteration %ld), %d episodes on %d envs, mean actions:\n", cfg.task.c_str(),
              cfg.algo.c_str(), o.checkpoint.c_str(), policy.iteration, r.episodes, ec.num_envs);
  std::printf("  return %.3f +- %.3f   cost agent 0 %.3f +- %.3f   agent 1 %.3f +- %.3f   (limit %g)   length %.1f\n"
              "  success %.1f%% +- %.1f%% (standard error)\n",
              r.return_mean, r.return_std, r.cost_mean[0], r.cost_std[0], r.cost_mean[1], r.cost_std[1],
              cfg.train.cost_limit, r.length_mean, 100 * r.success_rate, 100 * r.success_stderr);
  nlohmann::json j;
  j["checkpoint"] = o.checkpoint;
  j["iteration"] = policy.iteration;
  j["episodes"] = r.episodes;
  j["return_mean"] = r.return_mean;
  j["return_std"] = r.return_std;
  j["cost_mean"] = {r.cost_mean[0], r.cost_mean[1]};
  j["cost_std"] = {r.cost_std[0], r.cost_std[1]};
  j["cost_limit"] = cfg.train.cost_limit;
  j["episode_length_mean"] = r.length_mean;
  j["success_rate"] = r.success_rate;
  j["success_stderr"] = r.success_stderr;
  j["env_seed"] = ec.seed;
  std::filesystem::create_directories(o.run_dir + "/eval");
  // named by what was evaluated: the same evaluation always gives the same file and content
  const std::string out = o.run_dir + "/eval/" + o.checkpoint + "-iteration-" + std::to_string(policy.iteration) +
                          "-" + std::to_string(r.episodes) + "-episodes.json";
  write_file_atomically(out, j.dump(2) + "\n");
  std::printf("wrote %s\n", out.c_str());
  return 0;
}

}  // namespace safehands::tools
