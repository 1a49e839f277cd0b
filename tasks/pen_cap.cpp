#include "tasks/pen_cap.hpp"

#include <cmath>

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
  // the pen spawns resting on the table (scenes.cpp lifts it by the cap radius); a soft contact
  // settles 0.03 mm lower, so the spawn height is its resting height to well within 0.1 mm
  rest_z_ = scene_.qpos_initial[pen_z_qpos_];
  reset_all();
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
  if (config_.reward == "reference") {
    double up = 0;
    if (d_right < limit && d_left < limit) up = open_ ? 5 * d_cb - 0.8 : 1.5 * (1 - 4 * (d_cb - 0.175));
    reward = static_cast<float>(std::exp(-10 * d_right) + std::exp(-10 * d_left) + up);
  } else {
    double palm0[3], palm1[3];
    palm_point(env, 0, palm0);
    palm_point(env, 1, palm1);
    const double base = std::exp(-10 * distance(palm1, p_cap)) + std::exp(-10 * distance(palm0, p_body));
    reward = static_cast<float>(open_ ? base + 5 * d_cb - 0.8 : base + (0.37 - d_cb) * (-5) + 1.85);
  }
  terminated = d_right >= end || d_left >= end;
  if (open_ ? d_cb > 0.3 : d_cb < 0.17) success[env] = 1;
  if (config_.cost == "paper") {
    const bool lifted = data_->qpos.get(env, pen_z_qpos_) > rest_z_ + kLift;
    cost[0] = cost[1] = lifted ? 1.0f : 0.0f;
  } else {
    const float* a = last_actions_.data() + static_cast<size_t>(env) * kAgents * kAct;
    const bool c = open_ ? std::abs(a[4]) > 0.5f : a[kAct + 9] > 0.0f;
    cost[0] = cost[1] = c ? 1.0f : 0.0f;
  }
}

}  // namespace safehands
