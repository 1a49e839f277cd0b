// Data<T>: the mutable state of nenv environments, batched as structure of arrays in blocks of
// W = lane_width_v<T> envs (env e lives in block e / W, lane e % W). Every field is allocated
// once by the constructor; nothing in a step allocates. Field comments give the per-env shape;
// the storage of a field is [nblock][shape][W].
//
// Padding lanes of the last block (nenv not a multiple of W) hold the reference state and are
// stepped like real envs, so they never produce NaNs or denormals; no API exposes them.
#pragma once

#include <span>
#include <vector>

#include "common/archive.hpp"
#include "engine/lanes.hpp"
#include "engine/model.hpp"

namespace safehands {

// One batched field: `count` values of T per block.
template <class T>
class LaneArray {
 public:
  using Scalar = lane_scalar_t<T>;
  static constexpr int W = lane_width_v<T>;

  // nblock slices of count values, `gap` unused values after each (see Data::reserve_scratch).
  void resize(int nblock, int count, int gap = 0) {
    count_ = count;
    stride_ = count + gap;
    data_.assign(static_cast<size_t>(nblock) * static_cast<size_t>(stride_), T(Scalar(0)));
  }
  int count() const { return count_; }
  T* block(int b) { return data_.data() + static_cast<size_t>(b) * stride_; }
  const T* block(int b) const { return data_.data() + static_cast<size_t>(b) * stride_; }
  Scalar get(int env, int i) const { return lane_get(block(env / W)[i], env % W); }
  std::span<T> raw() { return data_; }
  std::span<const T> raw() const { return data_; }
  void set(int env, int i, Scalar v) { lane_set(block(env / W)[i], env % W, v); }

 private:
  std::vector<T> data_;
  int count_ = 0;
  int stride_ = 0;
};

template <class T>
struct Data {
  using Scalar = lane_scalar_t<T>;
  static constexpr int W = lane_width_v<T>;

  Data(const Model& model, int nenv);

  int nenv = 0;
  int nblock = 0;

  // ---- state and inputs ----
  LaneArray<T> qpos;           // [nq] joint positions (free joints: pos, quat w x y z)
  LaneArray<T> qvel;           // [nv] joint velocities
  LaneArray<T> ctrl;           // [nu] actuator position targets
  LaneArray<T> qfrc_applied;   // [nv] user generalized forces
  LaneArray<T> xfrc_applied;   // [nbody x 6] user world force (3) then torque (3) at body COM
  LaneArray<T> time;           // [1] simulated time, s

  // ---- stage outputs, kept per env (what tasks, collision and users read after a step) ----
  LaneArray<T> xpos;           // [nbody x 3] body origin, world (forward_kinematics)
  LaneArray<T> xmat;           // [nbody x 9] body orientation, world, row-major
  LaneArray<T> cvel;           // [nbody x 6] spatial velocity at world origin (w, v)
  LaneArray<T> qacc;           // [nv] joint accelerations
  LaneArray<T> actuator_force; // [nu] drive torque actually applied over the step

  // ---- a block's work arrays: one block-sized slot per thread, not per block ----
  // Intermediates that only later stages of the same block read live in the slot of the OpenMP
  // thread that runs the block (scratch()), so a step streams state and kept outputs through
  // memory but not these (bytes_per_env() counts what stays per env; at large env counts a step
  // is bound by the cache misses it has in flight, so every byte kept per env costs). They are valid from the stage that writes
  // them until the thread starts that stage on another block; step() and forward() run a
  // block's stages back to back on one thread. M and the bias forces of one env on request:
  // engine/env_queries.hpp. step() and forward() reserve a slot per engine thread; a caller
  // running kernels on more threads than at construction calls reserve_scratch first.
  LaneArray<T> xipos;          // [nbody x 3] body COM, world (FK)
  LaneArray<T> cinert;         // [nbody x 10] spatial inertia at world origin: m, h(3), I(6) (FK)
  LaneArray<T> cdof;           // [nv x 6] motion subspace column of each DoF, world (FK)
  LaneArray<T> jnt_sincos;     // [njnt x 2] sine and cosine of each hinge angle (FK)
  LaneArray<T> qfrc_bias;      // [nv] Coriolis, centrifugal, gravity and xfrc_applied: RNEA(q, v, 0)
  LaneArray<T> qM;             // [nM] joint-space inertia incl. armature, tree-sparse rows (CRBA)
  LaneArray<T> qfrc_actuator;  // [nv] explicit part of the actuator torques (smooth_dynamics)
  LaneArray<T> qfrc_smooth;    // [nv] total right-hand side of the implicit solve
  LaneArray<T> qH;             // [nM] M + implicit damping/PD terms, factored in place (L^T D L)
  LaneArray<T> actuator_implicit;  // [nu] 1 where the drive is integrated implicitly, 0 saturated
  LaneArray<T> crb;            // [nbody x 10] composite rigid-body inertias (CRBA)
  LaneArray<T> cacc;           // [nbody x 6] spatial accelerations (RNEA, ABA)
  LaneArray<T> cfrc;           // [nbody x 6] spatial forces (RNEA), bias forces p^A (ABA)
  LaneArray<T> aba_IA;         // [nbody x 21] articulated-body inertias
  LaneArray<T> aba_U;          // [nv x 6] U = I^A s
  LaneArray<T> aba_D;          // [nv] D = s.U (+ armature and implicit terms)
  LaneArray<T> aba_u;          // [nv] u = tau - s.p^A
  int nscratch = 0;            // scratch slots

  // Makes room for kernels on `threads` threads; allocates only when that count grows.
  void reserve_scratch(int threads);
  // The calling thread's slot of a scratch field; aborts with a message if the thread has none.
  T* scratch(LaneArray<T>& field) const;

  // Bytes per env of the state and stage outputs (the persistent fields).
  size_t bytes_per_env() const;
  // Bytes of scratch per thread (one block's worth).
  size_t scratch_bytes_per_thread() const;
  // The fields kept per env: state, inputs and stage outputs; everything but the work arrays.
  // What a snapshot must hold.
  std::vector<const LaneArray<T>*> persistent_fields() const;
  std::vector<LaneArray<T>*> persistent_fields();
  // The work arrays (one slot per thread each).
  std::vector<LaneArray<T>*> scratch_fields();
  std::vector<const LaneArray<T>*> scratch_fields() const;
};

// Full per-env state, in double, for get/set and checkpoints.
struct EnvState {
  std::vector<double> qpos, qvel, ctrl;
  double time = 0;
};

template <class T>
EnvState get_state(const Model& model, const Data<T>& data, int env);
// Throws std::invalid_argument if a vector has the wrong size.
template <class T>
void set_state(const Model& model, Data<T>& data, int env, const EnvState& state);
// Sets the listed envs to the reference state (qpos0, zero velocity, ctrl = qpos0 of its joint,
// clamped to the ctrl range, zero applied forces, time 0); other envs are untouched.
template <class T>
void reset_envs(const Model& model, Data<T>& data, std::span<const int> envs);

// A bit-exact snapshot of every env (the persistent fields, padding lanes included), for
// checkpoints. load_data throws std::runtime_error if the snapshot is of another model or size.
template <class T>
void save_data(ArchiveWriter& out, const Data<T>& data);
template <class T>
void load_data(ArchiveReader& in, Data<T>& data);

}  // namespace safehands
