#include "engine/algorithms.hpp"
#include "engine/body_inertia.hpp"
#include "engine/spatial.hpp"

namespace safehands {

template <class T>
void energy(const Model& m, Data<T>& d, int blk, T& kinetic, T& potential) {
  const T* xmat = d.xmat.block(blk);
  const T* cvel = d.cvel.block(blk);
  const T* xpos = d.xpos.block(blk);
  const Vec3<T> gravity = broadcast3<T>(m.opt.gravity);
  kinetic = T(0);
  potential = T(0);
  for (int b = 1; b < m.nbody; ++b) {
    const Mat3<T> R_WB = load_mat3(xmat + 9 * b);
    const Vec3<T> com_W = body_com_world(m, b, R_WB, load3(xpos + 3 * b));
    const Inertia<T> I = body_world_inertia(m, b, R_WB, com_W);
    const Motion<T> V = motion_from(cvel + 6 * b);
    // kinetic energy 1/2 V . (I V) (RBDA eq. 2.76), including the armature's 1/2 a v^2
    kinetic += T(lane_scalar_t<T>(0.5)) * dot(V, I * V);
    if (m.body_gravity[b]) potential -= I.m * dot(gravity, com_W);
  }
  const T* qvel = d.qvel.block(blk);
  for (int i = 0; i < m.nv; ++i)
    kinetic += T(lane_scalar_t<T>(0.5)) * broadcast<T>(m.dof_armature[i]) * qvel[i] * qvel[i];
}

#define SAFEHANDS_INSTANTIATE(T) template void energy(const Model&, Data<T>&, int, T&, T&);
SAFEHANDS_FOR_EACH_LANE_TYPE(SAFEHANDS_INSTANTIATE)
#undef SAFEHANDS_INSTANTIATE

}  // namespace safehands
