#include "tasks/floating_hands.hpp"

#include <algorithm>
#include <cmath>

#include "robots/shadow_hand.hpp"
#include "tasks/hand_observation.hpp"

namespace safehands {

namespace sh = shadow_hand;

namespace {
constexpr double kControlDt = 1.0 / 60.0;  // the reference's dt in its force law
}

FloatingHandsEnv::FloatingHandsEnv(Task task, const EnvConfig& config, int max_steps, double orientation_scale)
    : VecEnv(build_scene(task), config, kObs, kState, kAct, max_steps),
      force_scale_(kControlDt * 0.5 * 1e5),
      torque_scale_(kControlDt * orientation_scale * 1e3) {}

void FloatingHandsEnv::reset_env(int env, std::uint64_t) {
  const Model& m = scene_.model;
  Physics& d = *data_;
  set_initial_state(scene_, d, env);
  for (int i = 0; i < m.nv; ++i) d.qfrc_applied.set(env, i, 0.0f);
  for (int i = 0; i < 6 * m.nbody; ++i) d.xfrc_applied.set(env, i, 0.0f);
  d.time.set(env, 0, 0.0f);
}

void FloatingHandsEnv::apply_actions(int env, const float* actions) {
  const Model& m = scene_.model;
  for (int h = 0; h < 2; ++h) {
    const float* a = actions + h * kAct;
    const int forearm = scene_.hand_mount_body[h] + sh::kForearmBody;
    for (int k = 0; k < 3; ++k) {
      data_->xfrc_applied.set(env, 6 * forearm + k, static_cast<float>(force_scale_ * a[k]));
      data_->xfrc_applied.set(env, 6 * forearm + 3 + k, static_cast<float>(torque_scale_ * a[3 + k]));
    }
    for (int u = 0; u < sh::kActuators; ++u) {
      const int act = scene_.hand_first_actuator[h] + u;
      const auto& r = m.actuator_ctrlrange[act];
      const double target = r[0] + (a[6 + u] + 1.0) / 2.0 * (r[1] - r[0]);
      data_->ctrl.set(env, act, static_cast<float>(std::clamp(target, r[0], r[1])));
    }
  }
}

void FloatingHandsEnv::body_point(int env, int body, const double local[3], double out[3]) const {
  const BodyPose p = body_pose(*data_, env, body);
  for (int i = 0; i < 3; ++i)
    out[i] = p.pos[i] + p.rot[3 * i] * local[0] + p.rot[3 * i + 1] * local[1] + p.rot[3 * i + 2] * local[2];
}

void FloatingHandsEnv::palm_point(int env, int hand, double out[3]) const {
  const double offset[3] = {0, -0.02, 0.08};
  body_point(env, scene_.hand_mount_body[hand] + sh::kPalmBody, offset, out);
}

void FloatingHandsEnv::fingertip_points(int env, int hand, double out[5][3]) const {
  const double offset[3] = {0, 0, 0.02};
  for (int f = 0; f < 5; ++f) body_point(env, scene_.hand_mount_body[hand] + sh::kFingertipBodies[f], offset, out[f]);
}

double FloatingHandsEnv::fingertip_distance_sum(int env, int hand, const double point[3]) const {
  double tips[5][3], sum = 0;
  fingertip_points(env, hand, tips);
  for (auto& t : tips) sum += std::sqrt(std::pow(t[0] - point[0], 2) + std::pow(t[1] - point[1], 2) + std::pow(t[2] - point[2], 2));
  return sum;
}

void FloatingHandsEnv::observe(int env, float* obs, float* state) {
  const Physics& d = *data_;
  // the object part: root pose and velocities, the task's two points
  float object[19];
  int k = 0;
  const BodyPose root = body_pose(d, env, scene_.object_body);
  double lin[3], ang[3];
  body_velocity(d, env, scene_.object_body, lin, ang);
  for (double x : root.pos) object[k++] = static_cast<float>(x);
  for (double x : root.quat_xyzw) object[k++] = static_cast<float>(x);
  for (double x : lin) object[k++] = static_cast<float>(x);
  for (double x : ang) object[k++] = static_cast<float>(0.2 * x);
  double first[3], second[3];
  object_points(env, first, second);
  for (double x : first) object[k++] = static_cast<float>(x);
  for (double x : second) object[k++] = static_cast<float>(x);
  const float* act = last_actions_.data() + static_cast<size_t>(env) * kAgents * kAct;
  for (int h = 0; h < 2; ++h) {
    float* o = obs + h * kObs;
    observe_hand(scene_, d, *contact_model_, *contacts_, fingertip_momentum(env, h), env, h, o);
    int j = kHandBlock;
    double palm[3];
    palm_point(env, h, palm);
    for (double x : palm) o[j++] = static_cast<float>(x);
    // roll, pitch, yaw of the hand's root (Isaac Gym's get_euler_xyz), each in [0, 2 pi)
    const BodyPose base = body_pose(d, env, scene_.hand_mount_body[h]);
    const double* R = base.rot;
    const double euler[3] = {std::atan2(R[7], R[8]), std::asin(std::clamp(-R[6], -1.0, 1.0)), std::atan2(R[3], R[0])};
    for (double e : euler) o[j++] = static_cast<float>(std::fmod(e + 2 * M_PI, 2 * M_PI));
    std::copy_n(act + h * kAct, kAct, o + j);
    j += kAct;
    std::copy_n(object, 19, o + j);
    std::copy_n(o, kHandPart, state + h * kHandPart);
  }
  std::copy_n(object, 19, state + 2 * kHandPart);
}

}  // namespace safehands
