#include "engine/algorithms.hpp"
#include "engine/drive.hpp"
#include "engine/spatial.hpp"

namespace safehands {

namespace {
// q <- q (x) exp(w dt / 2) for a body-frame angular velocity w, then renormalize.
template <class T>
void integrate_quaternion(T* q, const Vec3<T>& w, T dt) {
  using S = lane_scalar_t<T>;
  const T w_norm = lane_sqrt(dot(w, w));
  const T half = T(S(0.5)) * dt * w_norm;
  T s, c;
  lane_sincos(half, s, c);
  // sin(half) / |w|, by its series where |w| is tiny (error half^4 / 120 < 1e-18)
  const auto tiny = lane_abs(half) < T(S(1e-4));
  const T series = T(S(0.5)) * dt * (T(S(1)) - half * half / T(S(6)));
  const T k = lane_select(tiny, series, s / lane_select(tiny, T(S(1)), w_norm));
  const T dw = c, dx = k * w.x, dy = k * w.y, dz = k * w.z;
  const T qw = q[0], qx = q[1], qy = q[2], qz = q[3];
  const T nw = qw * dw - qx * dx - qy * dy - qz * dz;
  const T nx = qw * dx + qx * dw + qy * dz - qz * dy;
  const T ny = qw * dy - qx * dz + qy * dw + qz * dx;
  const T nz = qw * dz + qx * dy - qy * dx + qz * dw;
  const T inv_norm = T(S(1)) / lane_sqrt(nw * nw + nx * nx + ny * ny + nz * nz);
  q[0] = nw * inv_norm; q[1] = nx * inv_norm; q[2] = ny * inv_norm; q[3] = nz * inv_norm;
}
}  // namespace

template <class T>
void integrate(const Model& m, Data<T>& d, int blk) {
  T* qpos = d.qpos.block(blk);
  T* qvel = d.qvel.block(blk);
  const T* qacc = d.qacc.block(blk);
  const T* ctrl = d.ctrl.block(blk);
  T* act_force = d.actuator_force.block(blk);
  const T* act_implicit = d.scratch(d.actuator_implicit);
  const T dt = broadcast<T>(m.opt.timestep);

  // velocities first (semi-implicit Euler)
  for (int i = 0; i < m.nv; ++i) qvel[i] += dt * qacc[i];
  // the torque an implicit drive applied over the step, at the start-of-step position
  for (int u = 0; u < m.nu; ++u) {
    const int i = m.actuator_dof[u];
    const T q = qpos[m.jnt_qposadr[m.actuator_jnt[u]]];
    const T implicit_force = drive_torque(m, u, drive_target(m, ctrl, u), q, qvel[i], dt);
    act_force[u] = lane_select(act_implicit[u] > T(0), implicit_force, act_force[u]);
  }
  // positions with the new velocities
  for (int j = 0; j < m.njnt; ++j) {
    const int qa = m.jnt_qposadr[j], dof = m.jnt_dofadr[j];
    if (m.jnt_type[j] == JointType::kFree) {
      for (int k = 0; k < 3; ++k) qpos[qa + k] += dt * qvel[dof + k];
      integrate_quaternion(qpos + qa + 3, Vec3<T>{qvel[dof + 3], qvel[dof + 4], qvel[dof + 5]}, dt);
    } else {
      qpos[qa] += dt * qvel[dof];
    }
  }
  d.time.block(blk)[0] += dt;
}

#define SAFEHANDS_INSTANTIATE(T) template void integrate(const Model&, Data<T>&, int);
SAFEHANDS_FOR_EACH_LANE_TYPE(SAFEHANDS_INSTANTIATE)
#undef SAFEHANDS_INSTANTIATE

}  // namespace safehands
