// Writes a Model as MuJoCo MJCF so MuJoCo can simulate exactly the same system (tests and
// benchmarks cross-check against it). Bodies, joints (hinge, slide, free; fixed joints weld),
// explicit inertials, armature, damping, gravity, timestep, and actuators as MuJoCo position
// servos with damping (gain kp, bias -kp q - kd qdot, force range = effort limit). Contacts and
// all constraints are disabled: the file describes smooth dynamics only, as our engine has it.
#pragma once

#include <string>

#include "engine/model.hpp"

namespace safehands {

// Throws ModelError for what MJCF cannot express here (a body without gravity, since MuJoCo
// 2.2.2 has no per-body gravity switch).
std::string to_mjcf(const Model& model);

}  // namespace safehands
