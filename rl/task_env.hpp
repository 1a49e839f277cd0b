// A task's VecEnv seen through the learners' interface (rl/multi_agent_env.hpp): the learners
// know only MultiAgentEnv; this adapter is the one place that joins them to the tasks.
#pragma once

#include "rl/multi_agent_env.hpp"
#include "tasks/vec_env.hpp"

namespace safehands {

class TaskEnv : public rl::MultiAgentEnv {
 public:
  explicit TaskEnv(VecEnv& env) : env_(env) {}
  int num_envs() const override { return env_.num_envs(); }
  int obs_dim() const override { return env_.obs_dim(); }
  int state_dim() const override { return env_.state_dim(); }
  int act_dim() const override { return env_.act_dim(); }
  void reset() override { env_.reset_all(); }
  void step(std::span<const float> actions) override { env_.step(actions); }
  const float* obs() const override { return env_.obs.data(); }
  const float* state() const override { return env_.state.data(); }
  const float* reward() const override { return env_.reward.data(); }
  const float* cost() const override { return env_.cost.data(); }
  bool done(int env) const override { return env_.terminated[env] || env_.truncated[env]; }
  bool truncated(int env) const override { return env_.truncated[env] && !env_.terminated[env]; }
  const float* final_state() const override { return env_.final_state.data(); }
  bool success(int env) const override { return env_.final_success[env] != 0; }
  std::int64_t nan_actions() const override { return env_.nan_actions; }
  std::int64_t physics_faults() const override { return env_.physics_faults; }
  std::vector<std::uint8_t> snapshot() const override {
    ArchiveWriter out;
    env_.save(out);
    return std::move(out.bytes);
  }
  void restore(std::span<const std::uint8_t> bytes) override {
    ArchiveReader in(bytes, "env snapshot");
    env_.load(in);
    if (in.remaining() != 0) in.fail("env snapshot has trailing bytes");
  }

 private:
  VecEnv& env_;
};

}  // namespace safehands
