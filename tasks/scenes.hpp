// The four task scenes, built from the project's URDFs at the reference poses
// (docs/design.md §5.1): two Shadow Hands per env, the task's object, the ground, the table.
//   Hand Over     two right hands on fixed bases, palms up and facing, a free egg over hand 0
//   Close Door    a right and a left hand on floating bases facing the open double door
//   Open/Close Pen Cap   a right and a left hand on floating bases over a pen on the table
// Floating bases: 6-DoF, no gravity, linear and angular damping 100 on every hand link (PhysX's
// link damping, engine/external_force.hpp), driven by
// a force and torque on the forearm (body 1 of each hand). Hands feel no gravity; objects do
// (the door does not: its asset option). Hands touch objects, table and ground, never each
// other, and inside a hand only through the listed finger/thumb pairs.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "engine/data.hpp"
#include "engine/model.hpp"

namespace safehands {

enum class Task { kHandOver, kCloseDoor, kOpenPenCap, kClosePenCap };
const char* task_name(Task task);

struct Scene {
  Task task;
  Model model;
  // per hand (0 = "right"/thrower, 1 = "left"/catcher)
  std::array<int, 2> hand_mount_body{};    // the hand's root body (its first of 26)
  std::array<int, 2> hand_first_joint_dof{};  // DoF of WRJ1 (24 joint DoFs follow)
  std::array<int, 2> hand_first_actuator{};   // A_WRJ1 (20 actuators follow)
  std::array<int, 2> hand_base_dof{{-1, -1}};  // first of the 6 floating-base DoFs, -1 if fixed
  int object_body = -1;                    // egg, door base or pen base
  std::vector<int> object_dofs;            // the object's own DoFs (free joint, hinges, cap slide)
  std::vector<double> qpos_initial;        // [nq] the reference reset state (door open, ...)
};

Scene build_scene(Task task);

// Puts env `env` of `d` in the scene's reset state: qpos_initial, zero velocity, every drive
// holding its joint's initial position.
template <class T>
void set_initial_state(const Scene& s, Data<T>& d, int env) {
  const Model& m = s.model;
  using S = lane_scalar_t<T>;
  for (int i = 0; i < m.nq; ++i) d.qpos.set(env, i, static_cast<S>(s.qpos_initial[i]));
  for (int i = 0; i < m.nv; ++i) d.qvel.set(env, i, S(0));
  for (int u = 0; u < m.nu; ++u) d.ctrl.set(env, u, static_cast<S>(s.qpos_initial[m.jnt_qposadr[m.actuator_jnt[u]]]));
}

}  // namespace safehands
