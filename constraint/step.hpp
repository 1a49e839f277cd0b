// The physics step, one list of stages (MuJoCo's mj_step):
//   forward kinematics -> collision -> bias forces (RNEA) -> mass matrix (CRBA) -> smooth
//   dynamics (implicit drives and damping) -> constraint solve -> integration -> fault check
// With a ContactModel and ContactData the contact stages (collision, constraint solve, fault
// check) run; without them the step is the smooth dynamics alone (MuJoCo with contacts and
// constraints disabled), which the engine's own tests and benchmarks use.
// forward(): the same stages without integration: qacc (and contacts, impulses) at the current
// state, for inspection and tests.
//
// Faults: an env whose state is not finite, or whose speed exceeds ContactOptions::max_speed,
// is flagged in ContactData::fault for this step and counted in fault_count; no other env is
// touched. The caller resets flagged envs (reset_envs on Data and ContactData).
#pragma once

#include "collision/contact_data.hpp"
#include "engine/data.hpp"
#include "engine/parallel.hpp"

namespace safehands {

template <class T>
void step(const Model& m, const ContactModel& cm, Data<T>& d, ContactData& c);
template <class T>
void forward(const Model& m, const ContactModel& cm, Data<T>& d, ContactData& c);

// Smooth dynamics only.
template <class T>
void step(const Model& m, Data<T>& d);
template <class T>
void forward(const Model& m, Data<T>& d);

// Flags the envs of a block whose state is not finite, runs away (max_speed) or has left the
// workspace (workspace_radius).
template <class T>
void check_faults(const Model& m, const Data<T>& d, ContactData& c, int block);

}  // namespace safehands
