// Per-env queries of quantities a step computes but does not keep per env: the joint-space
// inertia M and the bias forces live in a block's work arrays (engine/data.hpp), as Isaac Gym
// computes mass matrices only when asked. Each query runs the stages it needs on the env's block
// on the calling thread (overwriting that thread's work arrays; the env's state is untouched)
// and returns the env's lane in double. Throws std::out_of_range for an env outside [0, nenv).
#pragma once

#include <vector>

#include "engine/data.hpp"
#include "engine/model.hpp"

namespace safehands {

// M(q) including armature, dense nv x nv, row-major (MuJoCo's mj_fullM of qM).
template <class T>
std::vector<double> mass_matrix_of(const Model& m, Data<T>& d, int env);

// RNEA(q, v, 0): Coriolis, centrifugal, gravity and xfrc_applied, [nv] (MuJoCo's qfrc_bias).
template <class T>
std::vector<double> bias_forces_of(const Model& m, Data<T>& d, int env);

// The dense symmetric nv x nv matrix (row-major) of one lane of a tree-sparse matrix such as qM
// (rows of each DoF's ancestors, Model::M_index).
template <class T>
std::vector<double> dense_from_tree_sparse(const Model& m, const T* M, int lane);

}  // namespace safehands
