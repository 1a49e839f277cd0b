#include "tasks/close_door.hpp"

#include <cmath>

#include "robots/shadow_hand.hpp"

namespace safehands {

namespace sh = shadow_hand;

namespace {
double distance(const double a[3], const double b[3]) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}
}  // namespace

CloseDoorEnv::CloseDoorEnv(const EnvConfig& config) : FloatingHandsEnv(Task::kCloseDoor, config, kMaxSteps, 0.5) {
  const Model& m = scene_.model;
  leaf_right_ = m.body_id("door:leaf_1");
  leaf_left_ = m.body_id("door:leaf_2");
  door_tag_ = contact_model_->tag_id("door");
  frame_tag_ = contact_model_->tag_id("frame");
  reset_all();
}

void CloseDoorEnv::object_points(int env, double first[3], double second[3]) const {
  const double left[3] = {-0.39, -0.5, 0.04}, right[3] = {0.39, -0.5, 0.04};
  body_point(env, leaf_left_, left, first);
  body_point(env, leaf_right_, right, second);
}

void CloseDoorEnv::reset_env(int env, std::uint64_t episode) {
  FloatingHandsEnv::reset_env(env, episode);  // the scene's reset state has both leaves at 1.57
}

void CloseDoorEnv::evaluate(int env, float& reward, float* cost, bool& terminated) {
  double h_left[3], h_right[3];
  object_points(env, h_left, h_right);
  const double d_right = fingertip_distance_sum(env, 0, h_right), d_left = fingertip_distance_sum(env, 1, h_left);
  const double gap = std::abs(h_right[1] - h_left[1]);
  if (config_.reward == RewardKind::kReference) {
    const double up = d_right < 0.5 && d_left < 0.5 ? 1 - 2 * gap : 0.0;
    reward = static_cast<float>(2 - d_right - d_left + up);
  } else {
    double palm0[3], palm1[3];
    palm_point(env, 0, palm0);
    palm_point(env, 1, palm1);
    reward = static_cast<float>(0.5 - distance(palm1, h_left) - distance(palm0, h_right) + 2 * (1 - distance(h_left, h_right)));
  }
  terminated = d_right >= 1.5 || d_left >= 1.5;
  if (gap < 0.5) success[env] = 1;
  if (config_.cost == CostKind::kPaper) {
    bool moving = false;
    for (int dof : scene_.object_dofs) moving = moving || std::abs(data_->qvel.get(env, dof)) > kLeafMoving;
    for (int h = 0; h < 2; ++h) {
      cost[h] = 0;
      if (!moving) continue;
      const int first = scene_.hand_mount_body[h], last = first + sh::kBodies;
      for (const Contact& c : contacts_->contacts(env)) {
        if (!c.touching()) continue;
        for (int side = 0; side < 2; ++side) {
          const bool hand_side = c.body[side] >= first && c.body[side] < last;
          const int other_tag = c.tag[1 - side];
          if (hand_side && (other_tag == door_tag_ || other_tag == frame_tag_)) cost[h] = 1;
        }
      }
    }
  } else {
    const float torque_y = last_actions_[static_cast<size_t>(env) * kAgents * kAct + 4];
    cost[0] = cost[1] = (torque_y > -0.5f && torque_y < 0.5f) ? 1.0f : 0.0f;
  }
}

}  // namespace safehands
