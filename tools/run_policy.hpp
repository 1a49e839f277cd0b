// A trained run's policy: its config, the checkpoint's two actors, and their mean actions for
// a batch of observations, as `safehands eval` runs them. Shared by eval, export and the Python
// module's load_policy().
#pragma once

#include <string>
#include <vector>

#include "rl/agent.hpp"
#include "tools/run_config.hpp"

namespace safehands::tools {

struct RunPolicy {
  RunConfig config;          // the run's config.yaml
  std::string checkpoint;    // the file read
  long iteration = 0;        // the checkpoint's iteration
  int obs_dim = 0, state_dim = 0, act_dim = 0;
  std::vector<rl::Agent> agents;  // both, restored (actor, critics, normalisers)
};

// Reads DIR/config.yaml and DIR/checkpoints/<which>.ckpt (latest, best or an iteration); throws
// std::runtime_error naming the file when either is missing, corrupt or of another task.
RunPolicy load_run_policy(const std::string& run_dir, const std::string& which);

// Mean actions [n][2][act_dim] for observations [n][2][obs_dim] (row-major, the env's layout).
void mean_actions(RunPolicy& policy, const float* obs, int n, float* actions);

}  // namespace safehands::tools
