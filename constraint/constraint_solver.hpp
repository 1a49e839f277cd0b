// Constraint stage: contacts with Coulomb friction, joint limits, the coupling bands and joint
// friction loss, solved together per env at the velocity (impulse) level after smooth dynamics.
//
// Formulation (docs/design.md §3.1, MuJoCo's constraint model). Smooth dynamics leaves the free velocity
// v* = v + h qacc and the factor of M-hat = M + h D + h^2 Kp (implicit damping and PD). With
// rows J and impulses lambda the end-of-step velocity is v+ = v* + M-hat^-1 J' lambda, and
//   lambda = argmin 1/2 lambda' (A + R) lambda + lambda' (J v* - v_ref),  A = J M-hat^-1 J',
// over lambda_n >= 0, |lambda_t| <= mu lambda_n (circular cone per contact; a normal row alone when
// mu = 0), lambda >= 0 on
// limit and band rows, |lambda| <= h f on friction-loss rows. Soft rows, MuJoCo's impedance in
// impulse form: R = (1 - d) / d A_ii, and for a penetrating row (phi < 0)
//   v_ref = (1 - h b) J v - h k d phi,  b = 2 / (d tc),  k = 1 / (d^2 tc^2 dr^2),  tc >= 2h,
// a critically damped push-out (no velocity bias is left behind, so no energy is injected),
// capped at push_velocity. Separated rows within the margin are speculative: v_ref = -phi / h
// (same R), so the pair lands in contact instead of passing through. A contact farther than
// margin_min gets rows only if its own free normal velocity closes the gap within two steps (the
// collision margin bounds the geoms' fastest points; most such pairs are not closing at all). Friction rows
// aim at zero slip with R = friction_regularization A_ii (creep ~ that times h g).
//
// Solver: projected Gauss-Seidel on the dense A + R built from the sparse L'DL factor
// (Y = D^-1/2 L^-T J'), rows in contact order then joint rows, warm-started from the previous
// step's impulses (contacts matched by pair and feature), stopped when a sweep lowers the dual
// cost by less than solver_tolerance times its magnitude, or after solver_iterations sweeps.
// Restitution 0.
#pragma once

#include "collision/contact_data.hpp"
#include "engine/data.hpp"

namespace safehands {

// A contact with friction has a normal row followed by its two friction rows; a frictionless one
// (friction 0, MuJoCo's condim 1: the hands' finger-finger pairs) has its normal row alone, so it
// costs a third of the rows in the Delassus product and the sweeps.
enum RowKind { kRowNormal, kRowFrictionless, kRowFriction, kRowUnilateral, kRowBox };

// A joint row's Jacobian: at most two (DoF, coefficient) pairs, dof[1] = -1 when unused
// (limits: +-1 on the joint's DoF; bands: the follower's and the leader's coefficients; friction
// loss: 1 on its DoF).
void joint_row_jacobian(const Model& m, const JointRow& row, int dof[2], double coef[2]);

// Adds to qfrc [nv] the generalized forces the joint rows (limits, coupling bands, friction
// loss) applied to env's DoFs in its last step: sum over rows of J_row' lambda / h.
void add_joint_row_forces(const Model& m, const ContactModel& cm, const ContactData& c, int env, double* qfrc);

// Solves every env of a block and adds M-hat^-1 J' lambda / h to its qacc.
template <class T>
void solve_constraints(const Model& m, const ContactModel& cm, Data<T>& d, ContactData& c, ConstraintWorkspace& ws,
                       int block);

}  // namespace safehands
