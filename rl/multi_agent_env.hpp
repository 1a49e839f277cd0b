// What a learner needs from an environment: two agents, N envs, Isaac-Gym-style buffers (the
// tasks' VecEnv provides the same fields). Layouts: obs [N][2][obs_dim], state [N][state_dim],
// reward [N] (shared), cost [N][2], done [N] (terminated or truncated; envs reset themselves).
// snapshot()/restore() carry the env's complete state, so a checkpoint resumes it bit-exactly.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace safehands::rl {

class MultiAgentEnv {
 public:
  virtual ~MultiAgentEnv() = default;
  virtual int num_envs() const = 0;
  virtual int obs_dim() const = 0;
  virtual int state_dim() const = 0;
  virtual int act_dim() const = 0;
  virtual void reset() = 0;
  virtual void step(std::span<const float> actions) = 0;  // [N][2][act_dim]
  virtual const float* obs() const = 0;
  virtual const float* state() const = 0;
  virtual const float* reward() const = 0;
  virtual const float* cost() const = 0;
  virtual bool done(int env) const = 0;
  // Whether env's episode ended in the last step at its time limit (not by a terminal state),
  // and the state it ended in ([N][state_dim], valid for such envs; state() already holds the
  // next episode's). An env that has no time limits returns false and may return nullptr.
  virtual bool truncated(int /*env*/) const { return false; }
  virtual const float* final_state() const { return nullptr; }
  // Whether the episode that env finished in the last step met the task's goal (when done(env)).
  virtual bool success(int /*env*/) const { return false; }
  // Counts since the env was made: NaN action entries replaced by 0, and envs whose physics
  // faulted (their episodes ended early).
  virtual std::int64_t nan_actions() const { return 0; }
  virtual std::int64_t physics_faults() const { return 0; }
  // Everything the env's future depends on, as bytes; restore throws std::runtime_error on a
  // snapshot of another env (task, size, seed).
  virtual std::vector<std::uint8_t> snapshot() const = 0;
  virtual void restore(std::span<const std::uint8_t> bytes) = 0;
};

}  // namespace safehands::rl
