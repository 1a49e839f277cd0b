// step(): advance every env by one timestep through the smooth stages (MuJoCo's mj_step without
// contacts and constraints): kinematics -> smooth dynamics -> integration. The full step with the
// collision and constraint stages between them is collision/step.hpp, the layer above (it needs
// FCL, which the engine does not).
// forward(): the same stages without integration (qacc and all derived quantities at the
// current state), for inspection and tests.
#pragma once

#include "engine/data.hpp"
#include "engine/model.hpp"

namespace safehands {

template <class T>
void step(const Model& m, Data<T>& d);
template <class T>
void forward(const Model& m, Data<T>& d);

// The stages of one block; step() runs this over all blocks in parallel.
template <class T>
void forward_block(const Model& m, Data<T>& d, int block);
template <class T>
void step_block(const Model& m, Data<T>& d, int block);

}  // namespace safehands
