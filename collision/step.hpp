// The full physics step with contacts, as a list of stages (MuJoCo's mj_step):
//   kinematics -> collision -> smooth dynamics -> constraint solve -> integration -> fault check.
// engine/step.hpp is the same pipeline without the two contact stages (smooth dynamics only).
//
// Faults: an env whose state is not finite, or whose speed exceeds ContactOptions::max_speed,
// is flagged in ContactData::fault for this step and counted in fault_count; no other env is
// touched. The caller resets flagged envs (reset_envs on Data and ContactData).
#pragma once

#include "collision/contact_data.hpp"
#include "engine/data.hpp"

namespace safehands {

template <class T>
void step(const Model& m, const ContactModel& cm, Data<T>& d, ContactData& c);
// The stages without integration: contacts, impulses and qacc at the current state.
template <class T>
void forward(const Model& m, const ContactModel& cm, Data<T>& d, ContactData& c);

// Flags the envs of a block whose state is not finite or runs away; returns nothing.
template <class T>
void check_faults(const Model& m, const Data<T>& d, ContactData& c, int block);

}  // namespace safehands
