// The per-hand observation block every task starts with, for one env:
//   24 joint positions scaled to [-1, 1] by their limits (0 for a locked joint), 24 velocities
//   x 0.2, 24 DoF forces x 10, 5 fingertip states (distal body origin, quaternion x y z w, linear
//   and angular velocity), 5 fingertip force-torque sensors x 10.
// DoF force: what Isaac Gym's DoF force tensor reports, the generalized force the joint's drive
//   and its constraints applied in the last physics step: the drive torque (with its damping
//   term, as integrated) plus the limit and coupling-band forces on the DoF. A J0 joint has no
//   drive: it reads the band force that makes it follow J1.
// Fingertip sensor: what an Isaac Gym force sensor on the distal body reports, the net force and
//   torque on the body (contacts, the joint's reaction and drive, everything): its change of
//   spatial momentum over the last physics step over dt, the torque about the body origin, both
//   in the body frame. A fingertip resting on an object reads about zero, as in Isaac Gym.
// 167 values; the task appends the hand's own last action.
#pragma once

#include "collision/contact_data.hpp"
#include "engine/data.hpp"
#include "tasks/scenes.hpp"

namespace safehands {

inline constexpr int kHandBlock = 24 * 3 + 5 * 13 + 5 * 6;  // 167

// Writes hand h's block of env e into out[kHandBlock]. fingertip_momentum_before [5][6]: the
// fingertips' spatial momentum (body_momentum) at the start of the last physics step.
void observe_hand(const Scene& s, const Data<PackF>& d, const ContactModel& cm, const ContactData& c,
                  const double* fingertip_momentum_before, int env, int hand, float* out);

// Helpers on one env of batched data.
struct BodyPose {
  double pos[3];
  double quat_xyzw[4];
  double rot[9];  // row-major world rotation
};
BodyPose body_pose(const Data<PackF>& d, int env, int body);
// Linear velocity of the body origin and angular velocity, world.
void body_velocity(const Data<PackF>& d, int env, int body, double lin[3], double ang[3]);
// The body's spatial momentum about the world origin, {angular, linear}, from its kept pose and
// velocity (the kinematics last computed).
void body_momentum(const Model& m, const Data<PackF>& d, int env, int body, double h[6]);

}  // namespace safehands
