// Evaluation: both agents act with their mean actions (no noise) on a fresh env until K
// episodes have finished, as evenly over the envs as K allows (env n contributes its first
// K / N episodes, the first K mod N envs one more), so that short, early-terminated episodes
// are not over-represented. Reports the mean and standard deviation over those K episodes of
// the return (team reward summed over the episode) and of each agent's episode cost, and the
// share of episodes that met the task's goal with its standard error.
#pragma once

#include <vector>

#include "rl/agent.hpp"
#include "rl/multi_agent_env.hpp"

namespace safehands::rl {

struct EvalResult {
  int episodes = 0;
  double return_mean = 0, return_std = 0;
  double cost_mean[2] = {0, 0}, cost_std[2] = {0, 0};
  double length_mean = 0;  // control steps per episode
  double success_rate = 0, success_stderr = 0;  // share of episodes that met the goal, sqrt(p (1 - p) / K)
};

// Resets the env first. Throws std::invalid_argument if episodes < 1 or the agents' networks do
// not fit the env's sizes.
EvalResult evaluate(MultiAgentEnv& env, std::vector<Agent>& agents, int episodes);

}  // namespace safehands::rl
