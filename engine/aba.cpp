#include "engine/algorithms.hpp"
#include "engine/external_force.hpp"
#include "engine/motion_subspace.hpp"
#include "engine/prefetch.hpp"
#include "engine/spatial.hpp"

namespace safehands {

namespace {
template <class T>
Sym6<T> load_sym6(const T* p) {
  Sym6<T> A;
  for (int i = 0; i < 21; ++i) A.a[i] = p[i];
  return A;
}
template <class T>
void store_sym6(T* p, const Sym6<T>& A) {
  for (int i = 0; i < 21; ++i) p[i] = A.a[i];
}
}  // namespace

template <class T>
void aba(const Model& m, Data<T>& d, int blk, const T* tau, const T* extra_diag, T* qacc) {
  const T* qvel = d.qvel.block(blk);
  const T* cinert = d.scratch(d.cinert);
  const T* cvel = d.cvel.block(blk);
  const T* cdof = d.scratch(d.cdof);
  const T* xipos = d.scratch(d.xipos);
  const T* xfrc = d.xfrc_applied.block(blk);
  T* IA = d.scratch(d.aba_IA);
  T* pA = d.scratch(d.cfrc);
  T* U = d.scratch(d.aba_U);
  T* D = d.scratch(d.aba_D);
  T* u = d.scratch(d.aba_u);
  T* cacc = d.scratch(d.cacc);
  const Vec3<T> gravity = broadcast3<T>(m.opt.gravity);

  // pass 1: rigid-body inertias and bias forces (RBDA Table 7.1, lines 5-8)
  for (int b = 1; b < m.nbody; ++b) {
    if (const int a = b + kPrefetchAhead; a < m.nbody) {
      prefetch_read(cvel + 6 * a, 6);
      prefetch_read(xfrc + 6 * a, 6);
    }
    const Inertia<T> I = load_inertia(cinert + 10 * b);
    const Motion<T> V = motion_from(cvel + 6 * b);
    store_sym6(IA + 21 * b, to_sym6(I));
    to_array(cross_force(V, I * V) - external_force(m, xipos, xfrc, b, I, V, gravity), pA + 6 * b);
  }
  // pass 2: articulated inertias, leaves to root (lines 10-20); a body's DoFs are eliminated
  // last to first, each through a massless frame
  for (int b = m.nbody - 1; b > 0; --b) {
    Sym6<T> A = load_sym6(IA + 21 * b);
    Force<T> p = force_from(pA + 6 * b);
    const Motion<T> V = motion_from(cvel + 6 * b);
    const int dof0 = m.body_dofadr[b];
    for (int k = m.body_dofnum[b] - 1; k >= 0; --k) {
      const int i = dof0 + k;
      const Motion<T> s = motion_from(cdof + 6 * i);
      const Force<T> Ui = A * s;
      T Di = dot(s, Ui) + broadcast<T>(m.dof_armature[i]);
      if (extra_diag) Di += extra_diag[i];
      const T ui = tau[i] - dot(s, p);
      to_array(Ui, U + 6 * i);
      D[i] = Di;
      u[i] = ui;
      // A <- A - U U^T / D ;  p <- p + A c + U u / D   (c = sdot qdot)
      T Uv[6];
      to_array(Ui, Uv);
      const T inv_D = T(1) / Di;
      for (int r = 0; r < 6; ++r)
        for (int c = 0; c <= r; ++c) A(r, c) -= Uv[r] * Uv[c] * inv_D;
      const Motion<T> c = qvel[i] * subspace_derivative(m, b, k, V, s);
      p = p + A * c + (ui * inv_D) * Ui;
    }
    const int parent = m.body_parent[b];
    if (parent > 0) {
      Sym6<T> Ap = load_sym6(IA + 21 * parent);
      for (int t = 0; t < 21; ++t) Ap.a[t] += A.a[t];
      store_sym6(IA + 21 * parent, Ap);
      to_array(force_from(pA + 6 * parent) + p, pA + 6 * parent);
    }
  }
  // pass 3: accelerations, root to leaves (lines 22-26); gravity entered as a force
  for (int i = 0; i < 6; ++i) cacc[i] = T(0);
  for (int b = 1; b < m.nbody; ++b) {
    Motion<T> a = motion_from(cacc + 6 * m.body_parent[b]);
    const Motion<T> V = motion_from(cvel + 6 * b);
    const int dof0 = m.body_dofadr[b];
    for (int k = 0; k < m.body_dofnum[b]; ++k) {
      const int i = dof0 + k;
      const Motion<T> s = motion_from(cdof + 6 * i);
      a = a + qvel[i] * subspace_derivative(m, b, k, V, s);
      qacc[i] = (u[i] - dot(a, force_from(U + 6 * i))) / D[i];
      a = a + qacc[i] * s;
    }
    to_array(a, cacc + 6 * b);
  }
}

#define SAFEHANDS_INSTANTIATE(T) \
  template void aba(const Model&, Data<T>&, int, const T*, const T*, T*);
SAFEHANDS_FOR_EACH_LANE_TYPE(SAFEHANDS_INSTANTIATE)
#undef SAFEHANDS_INSTANTIATE

}  // namespace safehands
