#include "engine/algorithms.hpp"

namespace safehands {

// Row i of H holds H(i, i), H(i, parent(i)), H(i, parent(parent(i))), ... (Model::M_index).
template <class T>
void factor_ltdl(const Model& m, T* H) {
  // RBDA Table 6.3: eliminate from the leaves; row k only touches its ancestors' rows
  for (int k = m.nv - 1; k >= 0; --k) {
    T* row_k = H + m.dof_Madr[k];
    const T inv_Dk = T(1) / row_k[0];
    int ki = 1;  // position of H(k, i) in row k
    for (int i = m.dof_parent[k]; i >= 0; i = m.dof_parent[i], ++ki) {
      const T a = row_k[ki] * inv_Dk;
      // H(i, j) -= a H(k, j) for j = i and its ancestors: row i and the tail of row k align
      T* row_i = H + m.dof_Madr[i];
      const int n = m.dof_depth[i] + 1;
      for (int t = 0; t < n; ++t) row_i[t] -= a * row_k[ki + t];
      row_k[ki] = a;
    }
  }
}

template <class T>
void solve_ltdl(const Model& m, const T* H, T* x) {
  // L^T y = b, leaves first (RBDA Table 6.4)
  for (int i = m.nv - 1; i >= 0; --i) {
    const T* row = H + m.dof_Madr[i];
    int k = 1;
    for (int j = m.dof_parent[i]; j >= 0; j = m.dof_parent[j]) x[j] -= row[k++] * x[i];
  }
  // D z = y
  for (int i = 0; i < m.nv; ++i) x[i] = x[i] / H[m.dof_Madr[i]];
  // L x = z, root first
  for (int i = 0; i < m.nv; ++i) {
    const T* row = H + m.dof_Madr[i];
    int k = 1;
    for (int j = m.dof_parent[i]; j >= 0; j = m.dof_parent[j]) x[i] -= row[k++] * x[j];
  }
}

#define SAFEHANDS_INSTANTIATE(T)                     \
  template void factor_ltdl(const Model&, T*);       \
  template void solve_ltdl(const Model&, const T*, T*);
SAFEHANDS_FOR_EACH_LANE_TYPE(SAFEHANDS_INSTANTIATE)
#undef SAFEHANDS_INSTANTIATE

}  // namespace safehands
