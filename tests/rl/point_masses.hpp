// A small constrained two-agent task for the learners' tests, with a known constrained optimum:
// two points on a line start at 0 and are rewarded for being near 1 (shared reward
// -(|x0 - 1| + |x1 - 1|) / 2 per step); each moves by 0.1 a per step, a in [-1, 1]. An agent
// pays cost 1 in every step where it moves fast (|a| > 0.5): agent 1 always, agent 0 when
// `both_pay`. Episodes end at their 20-step time limit (truncated; final_state() holds the state
// they ended in). Unconstrained, both rush (~10 cost-steps per episode); within a limit of a few
// cost-steps an agent that pays must mostly move slowly.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "common/archive.hpp"
#include "rl/multi_agent_env.hpp"

namespace safehands::testing {

class PointMasses : public rl::MultiAgentEnv {
 public:
  static constexpr int kSteps = 20;
  explicit PointMasses(int n, bool both_pay = false)
      : n_(n), both_pay_(both_pay), x_(2 * n, 0.0f), t_(n, 0), obs_(n * 2 * 3), state_(n * 3), final_state_(n * 3),
        reward_(n), cost_(2 * n), done_(n) {}
  int num_envs() const override { return n_; }
  int obs_dim() const override { return 3; }
  int state_dim() const override { return 3; }
  int act_dim() const override { return 1; }
  void reset() override {
    std::fill(x_.begin(), x_.end(), 0.0f);
    std::fill(t_.begin(), t_.end(), 0);
    observe();
  }
  void step(std::span<const float> a) override {
    for (int e = 0; e < n_; ++e) {
      for (int i = 0; i < 2; ++i) {
        const float u = std::clamp(a[e * 2 + i], -1.0f, 1.0f);
        x_[e * 2 + i] += 0.1f * u;
        cost_[e * 2 + i] = ((i == 1 || both_pay_) && std::abs(u) > 0.5f) ? 1.0f : 0.0f;
      }
      reward_[e] = -0.5f * (std::abs(x_[e * 2] - 1) + std::abs(x_[e * 2 + 1] - 1));
      done_[e] = ++t_[e] >= kSteps;
      if (done_[e]) {
        final_state_[e * 3] = x_[e * 2], final_state_[e * 3 + 1] = x_[e * 2 + 1], final_state_[e * 3 + 2] = 1;
        x_[e * 2] = x_[e * 2 + 1] = 0, t_[e] = 0;
      }
    }
    observe();
  }
  bool truncated(int e) const override { return done_[e] != 0; }  // every end is the time limit
  const float* final_state() const override { return final_state_.data(); }
  const float* obs() const override { return obs_.data(); }
  const float* state() const override { return state_.data(); }
  const float* reward() const override { return reward_.data(); }
  const float* cost() const override { return cost_.data(); }
  bool done(int e) const override { return done_[e] != 0; }
  std::vector<std::uint8_t> snapshot() const override {
    ArchiveWriter out;
    out.value<std::int32_t>(n_);
    out.vector(x_);
    out.vector(t_);
    for (const auto* v : {&obs_, &state_, &final_state_, &reward_, &cost_}) out.vector(*v);
    out.vector(done_);
    return std::move(out.bytes);
  }
  void restore(std::span<const std::uint8_t> bytes) override {
    ArchiveReader in(bytes, "point masses snapshot");
    if (in.value<std::int32_t>("env count") != n_) in.fail("another number of envs");
    in.vector(x_, "x");
    in.vector(t_, "t");
    for (auto* v : {&obs_, &state_, &final_state_, &reward_, &cost_}) in.vector(*v, "buffers");
    in.vector(done_, "done");
  }

 private:
  void observe() {
    for (int e = 0; e < n_; ++e) {
      const float tt = float(t_[e]) / kSteps;
      for (int i = 0; i < 2; ++i) {
        float* o = obs_.data() + (e * 2 + i) * 3;
        o[0] = x_[e * 2 + i], o[1] = x_[e * 2 + 1 - i], o[2] = tt;
      }
      state_[e * 3] = x_[e * 2], state_[e * 3 + 1] = x_[e * 2 + 1], state_[e * 3 + 2] = tt;
    }
  }
  int n_;
  bool both_pay_;
  std::vector<float> x_;
  std::vector<int> t_;
  std::vector<float> obs_, state_, final_state_, reward_, cost_;
  std::vector<char> done_;
};

}  // namespace safehands::testing
