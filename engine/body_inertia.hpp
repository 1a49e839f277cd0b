// A body's COM and spatial inertia in world coordinates at the world origin, from its pose and
// the model's body-frame mass properties. Forward kinematics stores them in the block's work
// arrays (xipos, cinert); functions that run outside a step's block pipeline (energy) rebuild
// them from the kept pose instead.
#pragma once

#include "engine/model.hpp"
#include "engine/spatial.hpp"

namespace safehands {

// World inertia at the origin from body-frame mass properties (RBDA eq. 2.63 and 2.71).
template <class T>
Inertia<T> world_inertia(T mass, const Vec3<T>& com_W, const Mat3<T>& R_WB, const Sym3<T>& I_com_B) {
  Sym3<T> I = rotate_sym(R_WB, I_com_B);
  // parallel axis: I_O = I_c + m (|c|^2 1 - c c^T)
  const Vec3<T> c = com_W;
  const T cc = dot(c, c);
  I.xx += mass * (cc - c.x * c.x);
  I.yy += mass * (cc - c.y * c.y);
  I.zz += mass * (cc - c.z * c.z);
  I.xy -= mass * c.x * c.y;
  I.xz -= mass * c.x * c.z;
  I.yz -= mass * c.y * c.z;
  return {mass, mass * c, I};
}

// Body b's COM in world coordinates given its pose (R_WB, p_WB).
template <class T>
Vec3<T> body_com_world(const Model& m, int b, const Mat3<T>& R_WB, const Vec3<T>& p_WB) {
  return p_WB + R_WB * broadcast3<T>(m.body_com[b]);
}

// Body b's world inertia given its orientation R_WB and world COM.
template <class T>
Inertia<T> body_world_inertia(const Model& m, int b, const Mat3<T>& R_WB, const Vec3<T>& com_W) {
  const auto& Ib = m.body_inertia[b];
  const Sym3<T> I_com_B{broadcast<T>(Ib[0]), broadcast<T>(Ib[1]), broadcast<T>(Ib[2]),
                        broadcast<T>(Ib[3]), broadcast<T>(Ib[4]), broadcast<T>(Ib[5])};
  return world_inertia(broadcast<T>(m.body_mass[b]), com_W, R_WB, I_com_B);
}

}  // namespace safehands
