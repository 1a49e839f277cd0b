#include "engine/algorithms.hpp"
#include "engine/external_force.hpp"
#include "engine/motion_subspace.hpp"
#include "engine/prefetch.hpp"
#include "engine/spatial.hpp"

namespace safehands {

template <class T>
void inverse_dynamics(const Model& m, Data<T>& d, int blk, const T* qacc, T* tau) {
  const T* qvel = d.qvel.block(blk);
  const T* cinert = d.scratch(d.cinert);
  const T* cvel = d.cvel.block(blk);
  const T* cdof = d.scratch(d.cdof);
  const T* xipos = d.scratch(d.xipos);
  const T* xfrc = d.xfrc_applied.block(blk);
  T* cacc = d.scratch(d.cacc);
  T* cfrc = d.scratch(d.cfrc);
  const T zero(0);
  const Vec3<T> gravity = broadcast3<T>(m.opt.gravity);

  for (int i = 0; i < 6; ++i) cacc[i] = zero;
  // forward pass: accelerations and net body forces (RBDA Table 5.1, lines 4-8)
  for (int b = 1; b < m.nbody; ++b) {
    if (b + kPrefetchAhead < m.nbody) prefetch_read(xfrc + 6 * (b + kPrefetchAhead), 6);
    Motion<T> a = motion_from(cacc + 6 * m.body_parent[b]);
    const Motion<T> V = motion_from(cvel + 6 * b);
    const int dof = m.body_dofadr[b];
    for (int k = 0; k < m.body_dofnum[b]; ++k) {
      const Motion<T> s = motion_from(cdof + 6 * (dof + k));
      a = a + qacc[dof + k] * s;
      a = a + qvel[dof + k] * subspace_derivative(m, b, k, V, s);
    }
    to_array(a, cacc + 6 * b);
    const Inertia<T> I = load_inertia(cinert + 10 * b);
    Force<T> f = I * a + cross_force(V, I * V);
    to_array(f - external_force(m, xipos, xfrc, b, I, V, gravity), cfrc + 6 * b);
  }
  // backward pass: project onto the joint axes, accumulate into parents (lines 10-13)
  for (int b = m.nbody - 1; b > 0; --b) {
    const Force<T> f = force_from(cfrc + 6 * b);
    const int dof = m.body_dofadr[b];
    // rotor inertia (armature) acts on the joint coordinate alone, as in M's diagonal
    for (int k = 0; k < m.body_dofnum[b]; ++k)
      tau[dof + k] = dot(motion_from(cdof + 6 * (dof + k)), f) + broadcast<T>(m.dof_armature[dof + k]) * qacc[dof + k];
    const int p = m.body_parent[b];
    if (p > 0) to_array(force_from(cfrc + 6 * p) + f, cfrc + 6 * p);
  }
}

template <class T>
void bias_forces(const Model& m, Data<T>& d, int blk) {
  T* bias = d.scratch(d.qfrc_bias);
  // qacc = 0 without a scratch array: pass the output as input after zeroing it
  for (int i = 0; i < m.nv; ++i) bias[i] = T(0);
  inverse_dynamics(m, d, blk, bias, bias);
}

#define SAFEHANDS_INSTANTIATE(T)                                                  \
  template void inverse_dynamics(const Model&, Data<T>&, int, const T*, T*);      \
  template void bias_forces(const Model&, Data<T>&, int);
SAFEHANDS_FOR_EACH_LANE_TYPE(SAFEHANDS_INSTANTIATE)
#undef SAFEHANDS_INSTANTIATE

}  // namespace safehands
