#include "engine/env_queries.hpp"

#include <stdexcept>
#include <string>

#include "engine/algorithms.hpp"

namespace safehands {

namespace {
// Forward kinematics and then `stage` on env's block, on the calling thread; returns env's lane.
template <class T, class Stage>
int run_for_env(const Model& m, Data<T>& d, int env, const Stage& stage) {
  if (env < 0 || env >= d.nenv)
    throw std::out_of_range("env " + std::to_string(env) + " out of range [0, " + std::to_string(d.nenv) + ")");
  const int blk = env / lane_width_v<T>;
  forward_kinematics(m, d, blk);
  stage(blk);
  return env % lane_width_v<T>;
}
}  // namespace

template <class T>
std::vector<double> mass_matrix_of(const Model& m, Data<T>& d, int env) {
  const int lane = run_for_env(m, d, env, [&](int blk) { mass_matrix(m, d, blk); });
  return dense_from_tree_sparse(m, d.scratch(d.qM), lane);
}

template <class T>
std::vector<double> dense_from_tree_sparse(const Model& m, const T* M, int lane) {
  std::vector<double> dense(static_cast<size_t>(m.nv) * m.nv, 0.0);
  for (int i = 0; i < m.nv; ++i)
    for (int j = i; j >= 0; j = m.dof_parent[j])
      dense[i * m.nv + j] = dense[j * m.nv + i] = double(lane_get(M[m.M_index(i, j)], lane));
  return dense;
}

template <class T>
std::vector<double> bias_forces_of(const Model& m, Data<T>& d, int env) {
  const int lane = run_for_env(m, d, env, [&](int blk) { bias_forces(m, d, blk); });
  const T* bias = d.scratch(d.qfrc_bias);
  std::vector<double> out(m.nv);
  for (int i = 0; i < m.nv; ++i) out[i] = double(lane_get(bias[i], lane));
  return out;
}

#define SAFEHANDS_INSTANTIATE(T)                                                      \
  template std::vector<double> mass_matrix_of(const Model&, Data<T>&, int);           \
  template std::vector<double> bias_forces_of(const Model&, Data<T>&, int);           \
  template std::vector<double> dense_from_tree_sparse(const Model&, const T*, int);
SAFEHANDS_FOR_EACH_LANE_TYPE(SAFEHANDS_INSTANTIATE)
#undef SAFEHANDS_INSTANTIATE

}  // namespace safehands
