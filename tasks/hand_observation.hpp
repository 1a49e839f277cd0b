// The per-hand observation block every task starts with (tasks_reference 2.4), for one env:
//   24 joint positions scaled to [-1, 1] by their limits (0 for a locked joint), 24 velocities
//   x 0.2, 24 joint forces x 10 (the drive torque at the current state), 5 fingertip states
//   (distal body origin, quaternion x y z w, linear and angular velocity), 5 fingertip wrenches
//   x 10 (the contact force and torque on each distal body about its origin, in its frame).
// 167 values; the task appends the hand's own last action.
#pragma once

#include "collision/contact_data.hpp"
#include "engine/data.hpp"
#include "tasks/scenes.hpp"

namespace safehands {

inline constexpr int kHandBlock = 24 * 3 + 5 * 13 + 5 * 6;  // 167

// Writes hand h's block of env e into out[kHandBlock].
void observe_hand(const Scene& s, const Data<PackF>& d, const ContactData& c, int env, int hand, float* out);

// Helpers on one env of batched data.
struct BodyPose {
  double pos[3];
  double quat_xyzw[4];
  double rot[9];  // row-major world rotation
};
BodyPose body_pose(const Data<PackF>& d, int env, int body);
// Linear velocity of the body origin and angular velocity, world.
void body_velocity(const Data<PackF>& d, int env, int body, double lin[3], double ang[3]);

}  // namespace safehands
