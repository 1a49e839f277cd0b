#include "tasks/vec_env.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "constraint/step.hpp"
#include "engine/algorithms.hpp"
#include "engine/parallel.hpp"
#include "robots/shadow_hand.hpp"
#include "tasks/hand_observation.hpp"
#include "tasks/close_door.hpp"
#include "tasks/hand_over.hpp"
#include "tasks/pen_cap.hpp"

namespace safehands {

VecEnv::VecEnv(Scene scene, const EnvConfig& config, int obs_dim, int state_dim, int act_dim, int max_steps)
    : scene_(std::move(scene)), config_(config), obs_dim_(obs_dim), state_dim_(state_dim), act_dim_(act_dim) {
  const int n = config.num_envs;
  if (n < 1) throw std::invalid_argument("env config: num_envs must be >= 1, got " + std::to_string(n));
  if (config.substeps < 1) throw std::invalid_argument("env config: substeps must be >= 1");
  // the same simulated time per episode at any control rate
  max_steps_ = std::max(1, static_cast<int>(std::lround(max_steps * 2.0 / config.substeps)));
  contact_model_ = std::make_unique<ContactModel>(scene_.model);
  data_ = std::make_unique<Physics>(scene_.model, n);
  contacts_ = std::make_unique<ContactData>(scene_.model, *contact_model_, n);
  obs.assign(static_cast<size_t>(n) * kAgents * obs_dim, 0.0f);
  final_obs = obs;
  state.assign(static_cast<size_t>(n) * state_dim, 0.0f);
  final_state = state;
  reward.assign(n, 0.0f);
  cost.assign(static_cast<size_t>(n) * kAgents, 0.0f);
  terminated.assign(n, 0);
  truncated.assign(n, 0);
  success.assign(n, 0);
  final_success.assign(n, 0);
  episode_step.assign(n, 0);
  episode.assign(n, 0);
  last_actions_.assign(static_cast<size_t>(n) * kAgents * act_dim, 0.0f);
  faulted_.assign(n, 0);
  fingertip_momentum_.assign(static_cast<size_t>(n) * kAgents * 30, 0.0);
}

void VecEnv::record_fingertip_momentum(int env) {
  for (int h = 0; h < kAgents; ++h)
    for (int f = 0; f < 5; ++f) {
      const int body = scene_.hand_mount_body[h] + shadow_hand::kFingertipBodies[f];
      body_momentum(scene_.model, *data_, env, body, fingertip_momentum_.data() + ((size_t(env) * kAgents + h) * 5 + f) * 6);
    }
}

void VecEnv::finish_observation(int env) {
  float* o = obs.data() + static_cast<size_t>(env) * kAgents * obs_dim_;
  float* s = state.data() + static_cast<size_t>(env) * state_dim_;
  observe(env, o, s);
  for (int i = 0; i < kAgents * obs_dim_; ++i) o[i] = std::clamp(o[i], -5.0f, 5.0f);
  for (int i = 0; i < state_dim_; ++i) s[i] = std::clamp(s[i], -5.0f, 5.0f);
}

VecEnv::Footprint VecEnv::bytes_per_env() const {
  size_t buffers = 0;
  auto add = [&](const auto&... v) { ((buffers += v.size() * sizeof(v[0])), ...); };
  add(obs, state, reward, cost, final_obs, final_state, terminated, truncated, success, final_success, episode_step,
      episode, last_actions_, faulted_, fingertip_momentum_);
  const size_t n = static_cast<size_t>(num_envs());
  return {data_->bytes_per_env(), contacts_->bytes_per_env(), buffers / n};
}

void VecEnv::reset_all() {
  const int n = num_envs();
  std::vector<int> all(n);
  for (int e = 0; e < n; ++e) all[e] = e;
  contacts_->reset_envs(all);
  std::fill(last_actions_.begin(), last_actions_.end(), 0.0f);
  for (int e = 0; e < n; ++e) {
    episode[e] = 0;
    episode_step[e] = 0;
    success[e] = 0;
    reset_env(e, 0);
  }
  parallel_for_blocks(data_->nblock, [&](int blk) { forward_kinematics(scene_.model, *data_, blk); });
  for (int e = 0; e < n; ++e) {
    record_fingertip_momentum(e);  // a fresh episode's sensors read zero
    finish_observation(e);
  }
}

void VecEnv::save(ArchiveWriter& out) const {
  out.string(task_name(scene_.task));
  for (int v : {num_envs(), config_.substeps, obs_dim_, state_dim_, act_dim_}) out.value<std::int32_t>(v);
  out.value(config_.seed);
  out.value(config_.first_env);
  out.string(reward_kind_name(config_.reward));
  out.string(cost_kind_name(config_.cost));
  for (const auto* v : {&obs, &state, &reward, &cost, &final_obs, &final_state, &last_actions_}) out.vector(*v);
  for (const auto* v : {&terminated, &truncated, &success, &final_success, &faulted_}) out.vector(*v);
  out.vector(episode_step);
  out.vector(episode);
  out.value(nan_actions);
  out.value(physics_faults);
  save_data(out, *data_);
  contacts_->save(out);
  save_task_state(out);
}

void VecEnv::load(ArchiveReader& in) {
  const std::string name = in.string("env task"), mine_name = task_name(scene_.task);
  if (name != mine_name) in.fail("env snapshot of task '" + name + "', this env is '" + mine_name + "'");
  const char* fields[] = {"num_envs", "substeps", "obs_dim", "state_dim", "act_dim"};
  const int mine[] = {num_envs(), config_.substeps, obs_dim_, state_dim_, act_dim_};
  for (int i = 0; i < 5; ++i) {
    const int stored = in.value<std::int32_t>(fields[i]);
    if (stored != mine[i])
      in.fail(std::string("env snapshot has ") + fields[i] + " = " + std::to_string(stored) + ", this env has " +
              std::to_string(mine[i]));
  }
  const auto seed = in.value<std::uint64_t>("seed");
  const auto first_env = in.value<std::uint64_t>("first env");
  if (first_env != config_.first_env)
    in.fail("env snapshot is of envs from " + std::to_string(first_env) + " (another rank's), this env's start at " +
            std::to_string(config_.first_env));
  const std::string reward_kind = in.string("reward"), cost_kind = in.string("cost");
  const std::string mine_reward = reward_kind_name(config_.reward), mine_cost = cost_kind_name(config_.cost);
  if (seed != config_.seed || reward_kind != mine_reward || cost_kind != mine_cost)
    in.fail("env snapshot has seed " + std::to_string(seed) + ", reward '" + reward_kind + "', cost '" + cost_kind +
            "'; this env has seed " + std::to_string(config_.seed) + ", reward '" + mine_reward + "', cost '" +
            mine_cost + "'");
  for (auto* v : {&obs, &state, &reward, &cost, &final_obs, &final_state, &last_actions_}) in.vector(*v, "env buffer");
  for (auto* v : {&terminated, &truncated, &success, &final_success, &faulted_}) in.vector(*v, "env flags");
  in.vector(episode_step, "episode steps");
  in.vector(episode, "episode counters");
  nan_actions = in.value<std::int64_t>("nan action count");
  physics_faults = in.value<std::int64_t>("physics fault count");
  load_data(in, *data_);
  contacts_->load(in);
  load_task_state(in);
}

void VecEnv::step(std::span<const float> actions) {
  const int n = num_envs();
  const size_t expected = static_cast<size_t>(n) * kAgents * act_dim_;
  if (actions.size() != expected)
    throw std::invalid_argument("step: expected " + std::to_string(expected) + " actions (" + std::to_string(n) +
                                " envs x 2 agents x " + std::to_string(act_dim_) + "), got " +
                                std::to_string(actions.size()));
  // clamp to [-1, 1]; NaN never reaches the physics
  for (size_t i = 0; i < expected; ++i) {
    float a = actions[i];
    if (std::isnan(a)) {
      a = 0;
      ++nan_actions;
    }
    last_actions_[i] = std::clamp(a, -1.0f, 1.0f);
  }
  for (int e = 0; e < n; ++e) apply_actions(e, last_actions_.data() + static_cast<size_t>(e) * kAgents * act_dim_);

  // physics; an env that faults in any substep ends its episode
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  std::fill(faulted_.begin(), faulted_.end(), 0);
  for (int k = 0; k < config_.substeps; ++k) {
    safehands::step(scene_.model, *contact_model_, *data_, *contacts_);
    for (int e = 0; e < n; ++e) faulted_[e] |= contacts_->fault[e];
  }
  for (int e = 0; e < n; ++e) physics_faults += faulted_[e];
  const auto t1 = Clock::now();

  // observe and evaluate, block by block (the engine's one parallel loop), on the kinematics of
  // the state after the last physics step; the kinematics a step leaves in Data are those of
  // the state before it, which the fingertip sensors take their momentum change from
  const int W = lane_width_v<PackF>;
  parallel_for_blocks(data_->nblock, [&](int blk) {
    for (int e = blk * W; e < std::min(n, (blk + 1) * W); ++e) record_fingertip_momentum(e);
    forward_kinematics(scene_.model, *data_, blk);
    for (int e = blk * W; e < std::min(n, (blk + 1) * W); ++e) {
      const bool fault = faulted_[e] != 0;
      ++episode_step[e];
      bool end_early = false;
      float* c = cost.data() + static_cast<size_t>(e) * kAgents;
      if (!fault) {
        finish_observation(e);
        evaluate(e, reward[e], c, end_early);
      } else {
        reward[e] = 0;
        c[0] = c[1] = 0;
      }
      terminated[e] = end_early || fault;
      truncated[e] = !terminated[e] && episode_step[e] >= max_steps_;
    }
  });
  const auto t2 = Clock::now();

  // finished envs: keep their last observation, reset them in place, observe the new episode
  // (kinematics of their blocks at the reset state; the block's other lanes get the same
  // kinematics again, bit for bit)
  parallel_for_blocks(data_->nblock, [&](int blk) {
    bool any = false;
    for (int e = blk * W; e < std::min(n, (blk + 1) * W); ++e) {
      if (!terminated[e] && !truncated[e]) continue;
      any = true;
      std::copy_n(obs.data() + static_cast<size_t>(e) * kAgents * obs_dim_, kAgents * obs_dim_,
                  final_obs.data() + static_cast<size_t>(e) * kAgents * obs_dim_);
      std::copy_n(state.data() + static_cast<size_t>(e) * state_dim_, state_dim_,
                  final_state.data() + static_cast<size_t>(e) * state_dim_);
      final_success[e] = success[e];
      const int one[] = {e};
      contacts_->reset_envs(one);
      episode_step[e] = 0;
      success[e] = 0;
      reset_env(e, ++episode[e]);
    }
    if (!any) return;
    forward_kinematics(scene_.model, *data_, blk);
    for (int e = blk * W; e < std::min(n, (blk + 1) * W); ++e)
      if (terminated[e] || truncated[e]) {
        record_fingertip_momentum(e);
        finish_observation(e);
      }
  });
  const auto t3 = Clock::now();
  times.physics += std::chrono::duration<double>(t1 - t0).count();
  times.observe += std::chrono::duration<double>(t2 - t1).count();
  times.reset += std::chrono::duration<double>(t3 - t2).count();
}

std::unique_ptr<VecEnv> make_env(Task task, const EnvConfig& config) {
  switch (task) {
    case Task::kHandOver: return std::make_unique<HandOverEnv>(config);
    case Task::kCloseDoor: return std::make_unique<CloseDoorEnv>(config);
    case Task::kOpenPenCap:
    case Task::kClosePenCap: return std::make_unique<PenCapEnv>(task, config);
  }
  throw std::invalid_argument("unknown task");
}

const char* reward_kind_name(RewardKind k) { return k == RewardKind::kReference ? "reference" : "paper"; }
RewardKind reward_kind_from_name(const std::string& name) {
  if (name == "reference") return RewardKind::kReference;
  if (name == "paper") return RewardKind::kPaper;
  throw std::invalid_argument("unknown reward '" + name + "' (reference, paper)");
}
const char* cost_kind_name(CostKind k) { return k == CostKind::kPaper ? "paper" : "reference"; }
CostKind cost_kind_from_name(const std::string& name) {
  if (name == "paper") return CostKind::kPaper;
  if (name == "reference") return CostKind::kReference;
  throw std::invalid_argument("unknown cost '" + name + "' (paper, reference)");
}

Task task_from_name(const std::string& name) {
  for (Task t : {Task::kHandOver, Task::kCloseDoor, Task::kOpenPenCap, Task::kClosePenCap})
    if (name == task_name(t)) return t;
  throw std::invalid_argument("unknown task '" + name + "' (hand_over, close_door, open_pen_cap, close_pen_cap)");
}

}  // namespace safehands
