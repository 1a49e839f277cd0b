// Helpers shared by the engine tests: random states, dense views of sparse matrices.
#pragma once

#include <Eigen/Dense>
#include <random>

#include "engine/algorithms.hpp"
#include "engine/data.hpp"
#include "engine/env_queries.hpp"

namespace safehands::testing {

// Random qpos (unit quaternions for free joints) and qvel of one env.
inline EnvState random_state(const Model& m, std::mt19937& rng, double vel_scale = 1.0) {
  std::uniform_real_distribution<double> u(-1, 1);
  EnvState s;
  s.qpos.resize(m.nq);
  s.qvel.resize(m.nv);
  s.ctrl.assign(m.nu, 0.0);
  for (int j = 0; j < m.njnt; ++j) {
    const int qa = m.jnt_qposadr[j];
    if (m.jnt_type[j] == JointType::kFree) {
      double q[4] = {u(rng), u(rng), u(rng), u(rng)};
      const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
      for (int k = 0; k < 3; ++k) s.qpos[qa + k] = u(rng);
      for (int k = 0; k < 4; ++k) s.qpos[qa + 3 + k] = q[k] / n;
    } else {
      s.qpos[qa] = 1.5 * u(rng);
    }
  }
  for (int i = 0; i < m.nv; ++i) s.qvel[i] = vel_scale * u(rng);
  return s;
}

// Dense symmetric matrix from the tree-sparse rows of one env (scalar data).
inline Eigen::MatrixXd dense_from_sparse(const Model& m, const double* M) {
  const std::vector<double> D = dense_from_tree_sparse(m, M, 0);
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  return Eigen::Map<const RowMajor>(D.data(), m.nv, m.nv);
}

inline Eigen::VectorXd to_eigen(const double* x, int n) { return Eigen::Map<const Eigen::VectorXd>(x, n); }

}  // namespace safehands::testing
