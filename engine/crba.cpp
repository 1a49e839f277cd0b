#include "engine/algorithms.hpp"
#include "engine/spatial.hpp"

namespace safehands {

// Reads and writes only work arrays (the block's inertias and subspaces from forward_kinematics),
// so the block index is not needed.
template <class T>
void mass_matrix(const Model& m, Data<T>& d, int /*block*/) {
  const T* cinert = d.scratch(d.cinert);
  const T* cdof = d.scratch(d.cdof);
  T* crb = d.scratch(d.crb);
  T* M = d.scratch(d.qM);

  // composite inertias, leaves to root (RBDA Table 6.2, lines 2-6; world coordinates need no
  // transforms)
  for (int i = 0; i < 10 * m.nbody; ++i) crb[i] = cinert[i];
  for (int b = m.nbody - 1; b > 0; --b) {
    const int p = m.body_parent[b];
    if (p > 0) store_inertia(crb + 10 * p, load_inertia(crb + 10 * p) + load_inertia(crb + 10 * b));
  }
  // M(i, j) = s_j . (I^c_body(i) s_i) for every ancestor DoF j of i (lines 7-15)
  for (int i = 0; i < m.nv; ++i) {
    const Force<T> F = load_inertia(crb + 10 * m.dof_body[i]) * motion_from(cdof + 6 * i);
    T* row = M + m.dof_Madr[i];
    row[0] = dot(motion_from(cdof + 6 * i), F) + broadcast<T>(m.dof_armature[i]);
    int k = 1;
    for (int j = m.dof_parent[i]; j >= 0; j = m.dof_parent[j]) row[k++] = dot(motion_from(cdof + 6 * j), F);
  }
}

#define SAFEHANDS_INSTANTIATE(T) template void mass_matrix(const Model&, Data<T>&, int);
SAFEHANDS_FOR_EACH_LANE_TYPE(SAFEHANDS_INSTANTIATE)
#undef SAFEHANDS_INSTANTIATE

}  // namespace safehands
