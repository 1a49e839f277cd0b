#include "rl/rollout_buffer.hpp"

#include <algorithm>

namespace safehands::rl {

RolloutBuffer::RolloutBuffer(int T_, int N_, int agents_, int obs_dim_, int state_dim_, int act_dim_)
    : T(T_), N(N_), agents(agents_), obs_dim(obs_dim_), state_dim(state_dim_), act_dim(act_dim_) {
  const size_t tn = size_t(T) * N, t1n = size_t(T + 1) * N;
  obs.assign(agents * t1n * obs_dim, 0.0f);
  state.assign(t1n * state_dim, 0.0f);
  action.assign(agents * tn * act_dim, 0.0f);
  logp.assign(agents * tn * act_dim, 0.0f);
  value_r.assign(agents * t1n, 0.0f);
  value_c.assign(agents * t1n, 0.0f);
  reward.assign(tn, 0.0f);
  cost.assign(agents * tn, 0.0f);
  mask.assign(t1n, 1.0f);
  adv_r.assign(agents * tn, 0.0f);
  ret_r = adv_c = ret_c = adv_r;
  truncated_sample.assign(tn, 0);
  truncated_state.assign(tn * state_dim, 0.0f);
  truncated_value_r.assign(agents * tn, 0.0f);
  truncated_value_c = truncated_value_r;
}

void RolloutBuffer::add_truncated(int t, int n, const float* final_state) {
  truncated_sample[ntruncated] = t * N + n;
  std::copy_n(final_state, state_dim, truncated_state.data() + size_t(ntruncated) * state_dim);
  ++ntruncated;
}

Eigen::Map<Eigen::MatrixXf> RolloutBuffer::obs_matrix(int agent, int t0, int steps) {
  return {obs.data() + ((size_t(agent) * (T + 1) + t0) * N) * obs_dim, obs_dim, long(steps) * N};
}
Eigen::Map<Eigen::MatrixXf> RolloutBuffer::state_matrix(int t0, int steps) {
  return {state.data() + size_t(t0) * N * state_dim, state_dim, long(steps) * N};
}
Eigen::Map<Eigen::MatrixXf> RolloutBuffer::action_matrix(int agent) {
  return {action.data() + size_t(agent) * T * N * act_dim, act_dim, long(T) * N};
}
Eigen::Map<Eigen::MatrixXf> RolloutBuffer::logp_matrix(int agent) {
  return {logp.data() + size_t(agent) * T * N * act_dim, act_dim, long(T) * N};
}

void RolloutBuffer::compute_returns(int a, const ValueNormalizer& reward_norm, const ValueNormalizer& cost_norm,
                                    float gamma, float lambda) {
  const size_t tn = size_t(T) * N;
  std::vector<float>&values = values_, &x = rewards_;
  values.resize(size_t(T + 1) * N), x.resize(tn);
  const float* v_final_r = truncated_value_r.data() + a * tn;
  const float* v_final_c = truncated_value_c.data() + a * tn;
  for (size_t i = 0; i < values.size(); ++i) values[i] = float(reward_norm.denormalize(value_r_at(a, 0)[i]));
  std::copy_n(reward.data(), tn, x.data());
  for (int k = 0; k < ntruncated; ++k) x[truncated_sample[k]] += gamma * float(reward_norm.denormalize(v_final_r[k]));
  gae(T, N, x.data(), values.data(), mask.data(), gamma, lambda, adv_r.data() + a * tn, ret_r.data() + a * tn);
  for (size_t i = 0; i < values.size(); ++i) values[i] = float(cost_norm.denormalize(value_c_at(a, 0)[i]));
  std::copy_n(cost.data() + a * tn, tn, x.data());
  for (int k = 0; k < ntruncated; ++k) x[truncated_sample[k]] += gamma * float(cost_norm.denormalize(v_final_c[k]));
  gae(T, N, x.data(), values.data(), mask.data(), gamma, lambda, adv_c.data() + a * tn, ret_c.data() + a * tn);
}

void RolloutBuffer::after_update() {
  for (int a = 0; a < agents; ++a) {
    float* o = obs.data() + size_t(a) * (T + 1) * N * obs_dim;
    std::copy_n(o + size_t(T) * N * obs_dim, size_t(N) * obs_dim, o);
    std::copy_n(value_r_at(a, T), N, value_r_at(a, 0));
    std::copy_n(value_c_at(a, T), N, value_c_at(a, 0));
  }
  std::copy_n(state.data() + size_t(T) * N * state_dim, size_t(N) * state_dim, state.data());
  std::copy_n(mask.data() + size_t(T) * N, N, mask.data());
  ntruncated = 0;
}

size_t RolloutBuffer::bytes() const {
  size_t floats = 0;
  for (const std::vector<float>* v : {&obs, &state, &action, &logp, &value_r, &value_c, &reward, &cost, &mask, &adv_r,
                                      &ret_r, &adv_c, &ret_c, &truncated_state, &truncated_value_r, &truncated_value_c,
                                      &values_, &rewards_})
    floats += v->size();
  return floats * sizeof(float) + truncated_sample.size() * sizeof(int);
}

}  // namespace safehands::rl
