// The engine's algorithms: free functions over (const Model&, Data<T>&, block). Each works on
// one block of W envs and touches only that block's slices, so blocks are independent and any
// partition of blocks over threads gives bit-identical results. None allocates.
//
// Dependencies between stages (as in MuJoCo's mj_forward):
//   forward_kinematics  -> bias_forces, mass_matrix, inverse_dynamics, aba
//   mass_matrix         -> smooth_dynamics (adds implicit terms, factors, solves)
// A stage that needs another's work arrays (Data's cinert, cdof, qH, ...: thread scratch, not
// kept per env) runs on the same thread after it, before that thread runs the earlier stage on
// another block. step() and forward() (step.hpp) run a block's stages back to back, then
// integrate.
#pragma once

#include "engine/data.hpp"
#include "engine/model.hpp"

namespace safehands {

// Body poses, COM inertias, DoF motion subspaces and body velocities, all in world
// coordinates at the world origin (the subspaces' time derivatives: motion_subspace.hpp).
// Poses and velocities are kept per env; COMs (xipos), inertias (cinert) and subspaces (cdof)
// go to the calling thread's work arrays.
template <class T>
void forward_kinematics(const Model& m, Data<T>& d, int block);

// Recursive Newton-Euler (RBDA Table 5.1, in world coordinates): tau = M(q) qacc + C(q, v)
// including gravity (per body_gravity), xfrc_applied and the armature's inertia. Arrays are the block's [nv] lanes.
template <class T>
void inverse_dynamics(const Model& m, Data<T>& d, int block, const T* qacc, T* tau);

// qfrc_bias = inverse_dynamics with qacc = 0 (a work array; one env's on request:
// engine/env_queries.hpp).
template <class T>
void bias_forces(const Model& m, Data<T>& d, int block);

// Composite rigid-body algorithm (RBDA Table 6.2): qM, tree-sparse, with armature on the diagonal
// (a work array, as qfrc_bias).
template <class T>
void mass_matrix(const Model& m, Data<T>& d, int block);

// In-place L^T D L factorization of a tree-sparse SPD matrix (RBDA Table 6.3) and the solve
// H x = b (RBDA Table 6.4). Fill-in stays inside the ancestor pattern, so the cost is
// sum over DoFs of depth^2 instead of nv^3, and separate trees (articulations) never interact.
template <class T>
void factor_ltdl(const Model& m, T* H);
template <class T>
void solve_ltdl(const Model& m, const T* H, T* x);

// Articulated-body algorithm (RBDA Table 7.1, world coordinates; multi-DoF joints as chains of
// 1-DoF sub-joints through massless frames). qacc = (M + diag(extra_diag))^-1 (tau - C);
// extra_diag may be null. Kept as the oracle of the CRBA path and for users who want it.
template <class T>
void aba(const Model& m, Data<T>& d, int block, const T* tau, const T* extra_diag, T* qacc);

// Actuation, passive forces and the implicit solve for this step:
//   (M + dt (damping + kd) + dt^2 kp) qacc = qfrc_smooth     (M includes armature)
// with qfrc_smooth = qfrc_applied + drives + passive - qfrc_bias. A drive whose torque at the
// end-of-step velocity would exceed its effort limit applies the clamped torque instead (two
// passes: all implicit, then saturated drives explicit).
// Needs forward_kinematics, bias_forces and mass_matrix of this block.
template <class T>
void smooth_dynamics(const Model& m, Data<T>& d, int block);

// Semi-implicit Euler: v += dt qacc (then floating-base damping), q += dt v, quaternions by the
// exponential map with renormalization; updates actuator_force with the end-of-step velocity
// (which drives were implicit: the work array smooth_dynamics of this block left).
template <class T>
void integrate(const Model& m, Data<T>& d, int block);

// Kinetic energy (bodies and armature) and gravitational potential of each lane; needs the
// kept outputs of forward_kinematics only (poses and velocities), so it may run after forward().
template <class T>
void energy(const Model& m, Data<T>& d, int block, T& kinetic, T& potential);

}  // namespace safehands
