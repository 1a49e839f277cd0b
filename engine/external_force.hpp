// The passive and applied load on a body (a spatial force in world coordinates at the origin),
// shared by the inverse and forward dynamics so both see exactly the same load:
//   - gravity m g at the COM, when the body feels gravity;
//   - the user's xfrc_applied force and torque at the COM;
//   - link damping as PhysX applies it to every articulation link in forward dynamics (PhysX 5,
//     DyFeatherstoneForwardDynamic.cpp, the zDamp term): with c_l, c_a the body's linear and
//     angular damping, each capped at 1/dt,
//       f_damp = -c_l m v_com - c_l dt F_ext,   tau_damp = -c_a I_com w - c_a dt tau_ext,
//     so that a lone body's velocity follows v+ = (1 - c dt)(v + dt a_ext) (docs/design.md).
//     In origin coordinates, with L = m v_com the linear momentum, h_O = I_com w + c x L the
//     angular momentum about the origin and c the COM:
//       torque = -(c_a h_O + (c_l - c_a) c x L),  force = -c_l L.
#pragma once

#include <algorithm>

#include "engine/data.hpp"
#include "engine/spatial.hpp"

namespace safehands {

template <class T>
inline Force<T> external_force(const Model& m, const T* xipos, const T* xfrc, int body, const Inertia<T>& I,
                               const Motion<T>& V, const Vec3<T>& gravity) {
  const Vec3<T> com = load3(xipos + 3 * body);
  Vec3<T> f = load3(xfrc + 6 * body);
  if (m.body_gravity[body]) f = f + I.m * gravity;
  Vec3<T> tau = load3(xfrc + 6 * body + 3);
  if (!m.body_damped[body]) return {cross(com, f) + tau, f};
  const double dt = m.opt.timestep;
  const double c_lin = std::min(m.body_linear_damping[body], 1 / dt);
  const double c_ang = std::min(m.body_angular_damping[body], 1 / dt);
  const Force<T> momentum = I * V;  // {h_O, L}
  // the scaled external load, (1 - c dt) F_ext and (1 - c dt) tau_ext
  f = broadcast<T>(1 - c_lin * dt) * f;
  tau = broadcast<T>(1 - c_ang * dt) * tau;
  const Vec3<T> com_x_L = cross(com, momentum.f);
  const Vec3<T> damp_torque = broadcast<T>(c_ang) * momentum.n + broadcast<T>(c_lin - c_ang) * com_x_L;
  return {cross(com, f) + tau - damp_torque, f - broadcast<T>(c_lin) * momentum.f};
}

}  // namespace safehands
