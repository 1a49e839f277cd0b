// step(): advance every env by one timestep, as a list of stages (MuJoCo's mj_step):
//   kinematics -> collision -> smooth dynamics -> constraint solve -> integration.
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
