#include "engine/algorithms.hpp"
#include "engine/drive.hpp"
#include "engine/prefetch.hpp"
#include "engine/spatial.hpp"

namespace safehands {

template <class T>
void smooth_dynamics(const Model& m, Data<T>& d, int blk) {
  const T* qpos = d.qpos.block(blk);
  const T* qvel = d.qvel.block(blk);
  const T* ctrl = d.ctrl.block(blk);
  const T* applied = d.qfrc_applied.block(blk);
  const T* bias = d.scratch(d.qfrc_bias);
  const T* M = d.scratch(d.qM);
  T* H = d.scratch(d.qH);
  T* rhs = d.scratch(d.qfrc_smooth);
  T* qfrc_act = d.scratch(d.qfrc_actuator);
  T* act_force = d.actuator_force.block(blk);
  T* act_implicit = d.scratch(d.actuator_implicit);
  T* qacc = d.qacc.block(blk);
  const T dt = broadcast<T>(m.opt.timestep);
  const T zero(0), one(1);

  // passive damping is implicit: rhs gets -b v, H gets dt b
  auto assemble_passive = [&] {
    for (int i = 0; i < m.nM; ++i) H[i] = M[i];
    for (int i = 0; i < m.nv; ++i) {
      if (i + kPrefetchAhead < m.nv) {
        prefetch_read(applied + i + kPrefetchAhead, 1);
        prefetch_write(qacc + i + kPrefetchAhead, 1);
      }
      const T b = broadcast<T>(m.dof_damping[i]);
      rhs[i] = applied[i] - bias[i] - b * qvel[i];
      H[m.dof_Madr[i]] += dt * b;
      qfrc_act[i] = zero;
    }
  };
  auto solve = [&] {
    factor_ltdl(m, H);
    for (int i = 0; i < m.nv; ++i) qacc[i] = rhs[i];
    solve_ltdl(m, H, qacc);
  };
  // A drive's torque at the end-of-step velocity v+ = v + dt qacc is
  //   tau(v+) = kp (target - q - dt v+) - kd v+,
  // so an unsaturated drive adds kp (target - q) - (kd + dt kp) v to rhs and dt kd + dt^2 kp to
  // H's diagonal (docs/design.md §2.2). Pass 1 treats every drive as unsaturated; a drive whose
  // tau(v+) then exceeds its effort limit applies the clamped torque instead in pass 2.
  assemble_passive();
  for (int u = 0; u < m.nu; ++u) {
    if (u + kPrefetchAhead < m.nu) {
      prefetch_read(ctrl + u + kPrefetchAhead, 1);
      prefetch_write(act_force + u + kPrefetchAhead, 1);
    }
    act_implicit[u] = one;
  }
  for (int pass = 0; pass < 2; ++pass) {
    if (pass == 1) {
      // decide saturation from pass 1's velocities, then rebuild the system; when no drive of
      // any lane saturates, pass 2 would rebuild the same system, so pass 1's solution stands
      bool any_saturated = false;
      for (int u = 0; u < m.nu; ++u) {
        const int i = m.actuator_dof[u];
        const T q = qpos[m.jnt_qposadr[m.actuator_jnt[u]]];
        const T v_next = qvel[i] + dt * qacc[i];
        const T effort = broadcast<T>(m.actuator_effort_limit[u]);
        const T tau = drive_torque(m, u, drive_target(m, ctrl, u), q, v_next, dt);
        const auto saturated = lane_abs(tau) > effort;
        any_saturated = any_saturated || lane_any(saturated);
        act_implicit[u] = lane_select(saturated, zero, one);
        act_force[u] = lane_select(saturated, lane_clamp(tau, -effort, effort), zero);
      }
      if (!any_saturated) break;
      assemble_passive();
    }
    for (int u = 0; u < m.nu; ++u) {
      const int i = m.actuator_dof[u];
      const T q = qpos[m.jnt_qposadr[m.actuator_jnt[u]]];
      const T kp = broadcast<T>(m.actuator_kp[u]), kd = broadcast<T>(m.actuator_kd[u]);
      const T target = drive_target(m, ctrl, u);
      const auto implicit = act_implicit[u] > zero;
      const T force = lane_select(implicit, kp * (target - q) - (kd + dt * kp) * qvel[i], act_force[u]);
      rhs[i] += force;
      qfrc_act[i] += force;
      H[m.dof_Madr[i]] += lane_select(implicit, dt * kd + dt * dt * kp, zero);
    }
    solve();
  }
}

#define SAFEHANDS_INSTANTIATE(T) template void smooth_dynamics(const Model&, Data<T>&, int);
SAFEHANDS_FOR_EACH_LANE_TYPE(SAFEHANDS_INSTANTIATE)
#undef SAFEHANDS_INSTANTIATE

}  // namespace safehands
