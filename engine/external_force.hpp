// The external spatial force on a body (world coordinates at the origin): gravity at its COM when
// the body feels gravity, plus the user's xfrc_applied force and torque at the COM. Shared by the
// inverse and forward dynamics so both see exactly the same load.
#pragma once

#include "engine/data.hpp"
#include "engine/spatial.hpp"

namespace safehands {

template <class T>
inline Force<T> external_force(const Model& m, const T* xipos, const T* xfrc, int body, T mass,
                               const Vec3<T>& gravity) {
  Vec3<T> f = load3(xfrc + 6 * body);
  if (m.body_gravity[body]) f = f + mass * gravity;
  return {cross(load3(xipos + 3 * body), f) + load3(xfrc + 6 * body + 3), f};
}

}  // namespace safehands
