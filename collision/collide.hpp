// Collision stage: for every env of a block, geom poses from the body poses of
// forward_kinematics, bounding-sphere culling of the candidate pairs with a velocity-scaled
// speculative margin, the narrow phase, and the env's contact list (capacity-limited, in pair
// order, each contact with its frame and the tags of its geoms). Runs per env in double.
#pragma once

#include "collision/contact_data.hpp"
#include "engine/data.hpp"

namespace safehands {

template <class T>
void collide(const Model& m, const ContactModel& cm, const Data<T>& d, ContactData& c, ConstraintWorkspace& ws,
             int block);

// The speculative margin of a pair whose geoms move at most at speeds sa and sb:
// clamp(dt (sa + sb), margin_min, margin_max), so no contact is missed within one step below
// margin_max / dt of closing speed.
double pair_margin(const Model& m, double sa, double sb);

}  // namespace safehands
