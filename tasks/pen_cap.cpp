#include "tasks/pen_cap.hpp"

#include <cmath>

#include "constraint/step.hpp"

namespace safehands {

namespace {
double distance(const double a[3], const double b[3]) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}
}  // namespace

PenCapEnv::PenCapEnv(Task task, const EnvConfig& config)
    : FloatingHandsEnv(task, config, kMaxSteps, 0.1), open_(task == Task::kOpenPenCap) {
  if (task != Task::kOpenPenCap && task != Task::kClosePenCap) throw std::invalid_argument("PenCapEnv: not a pen task");
  const Model& m = scene_.model;
  cap_body_ = m.body_id("pen:cap");
  pen_body_ = m.body_id("pen:body");
  pen_z_qpos_ = m.jnt_qposadr[m.body_jnt[scene_.object_body]] + 2;
  settle_pen();
  reset_all();
}

// The pen spawns lying on the table (scenes.cpp), but on its two parts of different radius it
// tips and sinks into the soft contact by a fraction of a millimetre, more than the lift cost's
// 0.1 mm. So the spawn pose is replaced by the pose it comes to rest in: 2 s of the scene with
// the hands holding still, in the envs' own float lanes, and the resting height is read there.
void PenCapEnv::settle_pen() {
  const Model& m = scene_.model;
  Physics d(m, 1);
  ContactData c(m, *contact_model_, 1);
  set_initial_state(scene_, d, 0);
  for (int i = 0; i < 240; ++i) safehands::step(m, *contact_model_, d, c);
  const int pen = m.body_articulation[scene_.object_body];
  for (int j = 0; j < m.njnt; ++j) {
    if (m.body_articulation[m.jnt_body[j]] != pen) continue;
    for (int k = 0; k < joint_nq(m.jnt_type[j]); ++k)
      scene_.qpos_initial[m.jnt_qposadr[j] + k] = d.qpos.get(0, m.jnt_qposadr[j] + k);
  }
  rest_z_ = scene_.qpos_initial[pen_z_qpos_];
}

void PenCapEnv::object_points(int env, double first[3], double second[3]) const {
  const double cap[3] = {0, -0.1, 0}, body[3] = {0, 0.07, 0};
  body_point(env, cap_body_, cap, first);
  body_point(env, pen_body_, body, second);
}

void PenCapEnv::evaluate(int env, float& reward, float* cost, bool& terminated) {
  double p_cap[3], p_body[3];
  object_points(env, p_cap, p_body);
  const double d_right = fingertip_distance_sum(env, 0, p_cap), d_left = fingertip_distance_sum(env, 1, p_body);
  const double d_cb = distance(p_cap, p_body);
  const double limit = 0.75, end = open_ ? 1.5 : 1.2;
  if (config_.reward == RewardKind::kReference) {
    double up = 0;
    if (d_right < limit && d_left < limit) up = open_ ? 5 * d_cb - 0.8 : 1.5 * (1 - 4 * (d_cb - 0.175));
    reward = static_cast<float>(std::exp(-10 * d_right) + std::exp(-10 * d_left) + up);
  } else {
    double palm0[3], palm1[3];
    palm_point(env, 0, palm0);
    palm_point(env, 1, palm1);
    const double base = std::exp(-10 * distance(palm1, p_cap)) + std::exp(-10 * distance(palm0, p_body));
    // close: the paper prints (0.37 - d_cb) (-5) + 1.85, which is 5 d_cb and rewards opening; its
    // evident intent, one sign away, is (0.37 - d_cb) 5 + 1.85 (docs/design.md)
    reward = static_cast<float>(open_ ? base + 5 * d_cb - 0.8 : base + (0.37 - d_cb) * 5 + 1.85);
  }
  terminated = d_right >= end || d_left >= end;
  if (open_ ? d_cb > 0.3 : d_cb < 0.17) success[env] = 1;
  if (config_.cost == CostKind::kPaper) {
    const bool lifted = data_->qpos.get(env, pen_z_qpos_) > rest_z_ + kLift;
    cost[0] = cost[1] = lifted ? 1.0f : 0.0f;
  } else {
    const float* a = last_actions_.data() + static_cast<size_t>(env) * kAgents * kAct;
    const bool c = open_ ? std::abs(a[4]) > 0.5f : a[kAct + 9] > 0.0f;
    cost[0] = cost[1] = c ? 1.0f : 0.0f;
  }
}

}  // namespace safehands
