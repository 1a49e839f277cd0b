// Position-servo arithmetic shared by the implicit solve (smooth_dynamics.cpp) and the
// end-of-step torque report (integrate.cpp), so both evaluate the drive law with the same bits.
#pragma once

#include "engine/model.hpp"
#include "engine/spatial.hpp"

namespace safehands {

// Actuator u's position target: ctrl clamped to its ctrl range.
template <class T>
inline T drive_target(const Model& m, const T* ctrl, int u) {
  return lane_clamp(ctrl[u], broadcast<T>(m.actuator_ctrlrange[u][0]), broadcast<T>(m.actuator_ctrlrange[u][1]));
}

// The drive law at the end-of-step velocity v+: tau = kp (target - q - dt v+) - kd v+.
template <class T>
inline T drive_torque(const Model& m, int u, T target, T q, T v_next, T dt) {
  return broadcast<T>(m.actuator_kp[u]) * (target - q - dt * v_next) - broadcast<T>(m.actuator_kd[u]) * v_next;
}

}  // namespace safehands
