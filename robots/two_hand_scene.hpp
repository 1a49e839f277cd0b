// The benchmark scene until the task scenes land: two copies of a hand URDF on fixed bases,
// facing each other, plus a free egg-sized ellipsoid body. One env = 2 x 24 DoF + 6 DoF.
#pragma once

#include <string>

#include "engine/model.hpp"

namespace safehands {

// Directory of the model files that ship with safehands (robots/models in the source tree).
std::string models_dir();

// hand_gravity = false gives the tasks' setting (hands without gravity, the egg with it);
// true gives a model MuJoCo can represent exactly (it has no per-body gravity switch).
Model two_hand_scene(const std::string& hand_urdf, bool hand_gravity);

}  // namespace safehands
