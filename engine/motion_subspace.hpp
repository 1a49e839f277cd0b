// The time derivative of a DoF's motion-subspace column, in world coordinates at the origin.
// An axis fixed in a body moving with spatial velocity V turns with it, s_dot = V x s
// (Featherstone, RBDA ch. 2: the derivative of a vector fixed in a moving body); a free
// joint's linear axes are fixed in the world, s_dot = 0. RNEA and ABA compute it where they use
// it: a cross product costs less than keeping 6 values per DoF and env in memory between stages.
#pragma once

#include "engine/model.hpp"
#include "engine/spatial.hpp"

namespace safehands {

// V: the body's velocity (cvel); s: the subspace column of its k-th DoF (cdof).
template <class T>
Motion<T> subspace_derivative(const Model& m, int body, int k, const Motion<T>& V, const Motion<T>& s) {
  if (k < 3 && m.jnt_type[m.body_jnt[body]] == JointType::kFree) {
    const T zero(0);
    return Motion<T>{{zero, zero, zero}, {zero, zero, zero}};
  }
  return cross_motion(V, s);
}

}  // namespace safehands
