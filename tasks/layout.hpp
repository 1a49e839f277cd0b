// What a task's arrays hold: named slices of the per-agent observation, of the centralized
// state and of each agent's action, and one line each on reward, cost, episode end and success
// (the task headers hold the formulas). `safehands info --task` prints it; tests check the
// slices against the physics.
#pragma once

#include <string>
#include <vector>

#include "tasks/scenes.hpp"

namespace safehands {

struct Slice {
  std::string name;  // what the values are, with their scale
  int begin = 0, size = 0;
};

struct TaskLayout {
  std::vector<Slice> obs, state, action;  // contiguous, covering obs_dim, state_dim, act_dim
  std::string reward, cost, ends, success;
  int episode_steps = 0;       // control steps at 60 Hz (2 physics substeps)
  int reference_num_envs = 0;  // what the reference runs (MSH marl_cfg)
};

TaskLayout task_layout(Task task);
// The first slice whose name starts with `prefix`; throws std::out_of_range naming it if none.
const Slice& find_slice(const std::vector<Slice>& slices, const std::string& prefix);

}  // namespace safehands
