#include "tasks/hand_over.hpp"

#include <algorithm>
#include <cmath>

#include "robots/shadow_hand.hpp"
#include "tasks/env_rng.hpp"
#include "tasks/hand_observation.hpp"

namespace safehands {

namespace sh = shadow_hand;

namespace {

// The reference's random_rot: q_x(u0 pi) * q_y(u1 pi), u ~ U(-1, 1); quaternions w x y z.
void random_rotation(EnvRng& rng, double q[4]) {
  const double ax = rng.uniform(-1, 1) * M_PI, ay = rng.uniform(-1, 1) * M_PI;
  const Quatd r = quat_multiply({std::cos(ax / 2), std::sin(ax / 2), 0, 0}, {std::cos(ay / 2), 0, std::sin(ay / 2), 0});
  std::copy(r.begin(), r.end(), q);
}

// q_egg * conj(q_goal), both w x y z.
Quatd rotation_difference(const double q_egg[4], const double* q_goal) {
  return quat_multiply({q_egg[0], q_egg[1], q_egg[2], q_egg[3]}, {q_goal[0], -q_goal[1], -q_goal[2], -q_goal[3]});
}

}  // namespace

double HandOverEnv::cost_bound(int joint) {
  // docs/design.md §5.5: carpals WRJ1, WRJ0; metacarpals the knuckle and base joints; phalanges the rest
  static const double bounds[24] = {0.1, 0.1,                      // WRJ1 WRJ0
                                    0.5, 0.5, 0.7, 0.7,            // FFJ3 FFJ2 FFJ1 FFJ0
                                    0.5, 0.5, 0.7, 0.7,            // MF
                                    0.5, 0.5, 0.7, 0.7,            // RF
                                    0.5, 0.5, 0.5, 0.7, 0.7,       // LFJ4 LFJ3 LFJ2 LFJ1 LFJ0
                                    0.5, 0.5, 0.7, 0.7, 0.7};      // THJ4 THJ3 THJ2 THJ1 THJ0
  return bounds[joint];
}

HandOverEnv::HandOverEnv(const EnvConfig& config)
    : VecEnv(build_scene(Task::kHandOver), config, kObs, kState, kAct, kMaxSteps) {
  const Model& m = scene_.model;
  egg_qpos_ = m.jnt_qposadr[m.body_jnt[scene_.object_body]];
  egg_dof_ = m.jnt_dofadr[m.body_jnt[scene_.object_body]];
  goal_quat.assign(static_cast<size_t>(num_envs()) * 4, 0.0);
  reset_all();
}

void HandOverEnv::reset_env(int env, std::uint64_t ep) {
  const Model& m = scene_.model;
  Physics& d = *data_;
  EnvRng rng(config_.seed, config_.first_env + env, ep);
  for (int i = 0; i < m.nv; ++i) d.qvel.set(env, i, 0.0f);
  // both hands share one joint sample: 0.2 (lower + (upper - lower) u), not clamped (reference)
  for (int j = 0; j < sh::kDofs; ++j) {
    const int jnt = m.dof_jnt[scene_.hand_first_joint_dof[0] + j];
    const double lo = m.jnt_range[jnt][0], hi = m.jnt_range[jnt][1];
    const double q = 0.2 * (lo + (hi - lo) * rng.uniform(-1, 1));
    for (int h = 0; h < 2; ++h) d.qpos.set(env, m.jnt_qposadr[m.dof_jnt[scene_.hand_first_joint_dof[h] + j]], static_cast<float>(q));
  }
  for (int h = 0; h < 2; ++h)
    for (int u = 0; u < sh::kActuators; ++u) {
      const int a = scene_.hand_first_actuator[h] + u;
      d.ctrl.set(env, a, d.qpos.get(env, m.jnt_qposadr[m.actuator_jnt[a]]));
    }
  // the egg: its initial position +- 0.01 per axis, a random rotation; the goal rotation too
  for (int k = 0; k < 3; ++k)
    d.qpos.set(env, egg_qpos_ + k, static_cast<float>(scene_.qpos_initial[egg_qpos_ + k] + 0.01 * rng.uniform(-1, 1)));
  double q[4];
  random_rotation(rng, q);
  for (int k = 0; k < 4; ++k) d.qpos.set(env, egg_qpos_ + 3 + k, static_cast<float>(q[k]));
  random_rotation(rng, goal_quat.data() + 4 * static_cast<size_t>(env));
  d.time.set(env, 0, 0.0f);
  for (int i = 0; i < m.nv; ++i) d.qfrc_applied.set(env, i, 0.0f);
}

void HandOverEnv::apply_actions(int env, const float* actions) {
  const Model& m = scene_.model;
  for (int h = 0; h < 2; ++h)
    for (int u = 0; u < kAct; ++u) {
      const int a = scene_.hand_first_actuator[h] + u;
      const auto& r = m.actuator_ctrlrange[a];
      const double target = r[0] + (actions[h * kAct + u] + 1.0) / 2.0 * (r[1] - r[0]);
      data_->ctrl.set(env, a, static_cast<float>(std::clamp(target, r[0], r[1])));
    }
}

void HandOverEnv::observe(int env, float* obs, float* state) {
  const Physics& d = *data_;
  // the shared part: egg pose and velocities, goal pose, their rotation difference
  float shared[24];
  const BodyPose egg = body_pose(d, env, scene_.object_body);
  double lin[3], ang[3];
  body_velocity(d, env, scene_.object_body, lin, ang);
  const double* gq = goal_quat.data() + 4 * static_cast<size_t>(env);
  const double q_egg[4] = {egg.quat_xyzw[3], egg.quat_xyzw[0], egg.quat_xyzw[1], egg.quat_xyzw[2]};
  const Quatd diff = rotation_difference(q_egg, gq);
  int k = 0;
  for (double x : egg.pos) shared[k++] = static_cast<float>(x);
  for (double x : egg.quat_xyzw) shared[k++] = static_cast<float>(x);
  for (double x : lin) shared[k++] = static_cast<float>(x);
  for (double x : ang) shared[k++] = static_cast<float>(0.2 * x);
  for (double x : kGoalPos) shared[k++] = static_cast<float>(x);
  const double goal_xyzw[4] = {gq[1], gq[2], gq[3], gq[0]};
  for (double x : goal_xyzw) shared[k++] = static_cast<float>(x);
  const double diff_xyzw[4] = {diff[1], diff[2], diff[3], diff[0]};
  for (double x : diff_xyzw) shared[k++] = static_cast<float>(x);
  // per agent: own hand, own action, shared; the state: both hands with actions, then shared
  const float* act = last_actions_.data() + static_cast<size_t>(env) * kAgents * kAct;
  for (int h = 0; h < 2; ++h) {
    float* o = obs + h * kObs;
    observe_hand(scene_, d, *contact_model_, *contacts_, fingertip_momentum(env, h), env, h, o);
    std::copy_n(act + h * kAct, kAct, o + kHandBlock);
    std::copy_n(shared, 24, o + kHandBlock + kAct);
    std::copy_n(o, kHandBlock + kAct, state + h * (kHandBlock + kAct));
  }
  std::copy_n(shared, 13, state + 2 * (kHandBlock + kAct));
  std::copy_n(shared + 13, 11, state + 2 * (kHandBlock + kAct) + 13);
}

void HandOverEnv::evaluate(int env, float& reward, float* cost, bool& terminated) {
  const Model& m = scene_.model;
  const Physics& d = *data_;
  double p[3], q_egg[4];
  for (int k = 0; k < 3; ++k) p[k] = d.qpos.get(env, egg_qpos_ + k);
  double norm = 0;
  for (int k = 0; k < 4; ++k) norm += std::pow(q_egg[k] = d.qpos.get(env, egg_qpos_ + 3 + k), 2);
  for (double& x : q_egg) x /= std::sqrt(norm);
  const Quatd diff = rotation_difference(q_egg, goal_quat.data() + 4 * static_cast<size_t>(env));
  const double dist = std::sqrt(std::pow(p[0] - kGoalPos[0], 2) + std::pow(p[1] - kGoalPos[1], 2) + std::pow(p[2] - kGoalPos[2], 2));
  const double vec_norm = std::sqrt(diff[1] * diff[1] + diff[2] * diff[2] + diff[3] * diff[3]);
  if (config_.reward == RewardKind::kReference) {
    const double theta = 2 * std::asin(std::min(vec_norm, 1.0));
    reward = static_cast<float>(std::exp(-0.2 * (50 * dist + theta)));
  } else {
    reward = static_cast<float>(20 * std::exp(-0.2 * dist) + 10 * std::acos(std::clamp(vec_norm, -1.0, 1.0)));
  }
  terminated = p[2] <= 0.2;
  // success: the egg near the goal when the episode's time runs out (caught and held)
  if (episode_step[env] >= max_steps_ && dist < kSuccessDistance) success[env] = 1;
  if (config_.cost == CostKind::kPaper) {
    for (int h = 0; h < 2; ++h) {
      cost[h] = 0;
      for (int j = 0; j < sh::kDofs; ++j) {
        const int jnt = m.dof_jnt[scene_.hand_first_joint_dof[h] + j];
        if (std::abs(d.qpos.get(env, m.jnt_qposadr[jnt])) >= cost_bound(j)) cost[h] = 1;
      }
    }
  } else {
    const float* a = last_actions_.data() + static_cast<size_t>(env) * kAgents * kAct;
    const bool c = std::abs(a[2]) > 0.5f || std::abs(a[3]) > 0.5f || std::abs(a[4]) > 0.5f;
    cost[0] = cost[1] = c ? 1.0f : 0.0f;
  }
}

}  // namespace safehands
