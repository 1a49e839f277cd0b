// The rollout buffer all four learners share (the reference's per-agent SeparatedReplayBuffer,
// as one object): T steps of N envs for each agent, with slot T
// holding the bootstrap observation. Agent-major layouts, so one agent's whole rollout is one
// matrix (features x T*N, sample index t*N + n) for the networks' GEMMs:
//   obs       [agents][T+1][N][obs_dim]      state  [T+1][N][state_dim] (shared)
//   action    [agents][T][N][act_dim]        logp   [agents][T][N][act_dim] (per dimension)
//   value_r, value_c [agents][T+1][N] (normalised critic outputs)
//   reward    [T][N] (shared), cost [agents][T][N], mask [T+1][N] (0: the episode ended before t)
//   adv_r, ret_r, adv_c, ret_c [agents][T][N] after compute_returns()
//   truncated_sample [ntruncated] (t N + n), truncated_state [ntruncated][state_dim],
//   truncated_value_r, truncated_value_c [agents][T N]: the episodes that reached their time
//   limit in step t, their final states and the critics' (normalised) values there
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "rl/advantage.hpp"

namespace safehands::rl {

struct RolloutBuffer {
  RolloutBuffer(int T, int N, int agents, int obs_dim, int state_dim, int act_dim);

  int T, N, agents, obs_dim, state_dim, act_dim;
  std::vector<float> obs, state, action, logp, value_r, value_c, reward, cost, mask;
  std::vector<float> adv_r, ret_r, adv_c, ret_c;
  int ntruncated = 0;
  std::vector<int> truncated_sample;
  std::vector<float> truncated_state, truncated_value_r, truncated_value_c;
  void add_truncated(int t, int n, const float* final_state);  // during a rollout
  size_t bytes() const;  // of every array above and compute_returns' scratch
  // columns first .. first + count - 1 of the truncated states' storage (T N columns)
  Eigen::Map<Eigen::MatrixXf> truncated_state_matrix(int first, int count) {
    return {truncated_state.data() + size_t(first) * state_dim, state_dim, count};
  }

  // Views of one agent's data as matrices with one sample per column.
  Eigen::Map<Eigen::MatrixXf> obs_matrix(int agent, int t0, int steps);
  Eigen::Map<Eigen::MatrixXf> state_matrix(int t0, int steps);
  Eigen::Map<Eigen::MatrixXf> action_matrix(int agent);
  Eigen::Map<Eigen::MatrixXf> logp_matrix(int agent);
  float* value_r_at(int agent, int t) { return value_r.data() + (size_t(agent) * (T + 1) + t) * N; }
  float* value_c_at(int agent, int t) { return value_c.data() + (size_t(agent) * (T + 1) + t) * N; }

  // GAE for reward and cost of one agent, from its denormalised values (gamma, lambda); a
  // truncated episode's last reward and cost get gamma V(final state) added (its bootstrap).
  void compute_returns(int agent, const ValueNormalizer& reward_norm, const ValueNormalizer& cost_norm, float gamma,
                       float lambda);
  // The last slot becomes the first of the next rollout; the truncation list empties.
  void after_update();

 private:
  std::vector<float> values_, rewards_;  // compute_returns' denormalised values [T + 1][N], rewards [T][N]
};

}  // namespace safehands::rl
