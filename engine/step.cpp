#include "engine/step.hpp"

#include <omp.h>

#include <stdexcept>

#include "engine/algorithms.hpp"
#include "engine/parallel.hpp"

namespace safehands {

int engine_threads() { return omp_get_max_threads(); }
void set_engine_threads(int n) {
  if (n < 1) throw std::invalid_argument("thread count must be >= 1");
  omp_set_num_threads(n);
}

template <class T>
void forward_block(const Model& m, Data<T>& d, int blk) {
  forward_kinematics(m, d, blk);
  bias_forces(m, d, blk);
  mass_matrix(m, d, blk);
  smooth_dynamics(m, d, blk);
}

template <class T>
void step_block(const Model& m, Data<T>& d, int blk) {
  forward_block(m, d, blk);
  integrate(m, d, blk);
}

template <class T>
void step(const Model& m, Data<T>& d) {
  d.reserve_scratch(engine_threads());
  parallel_for_blocks(d.nblock, [&](int blk) { step_block(m, d, blk); });
}

template <class T>
void forward(const Model& m, Data<T>& d) {
  d.reserve_scratch(engine_threads());
  parallel_for_blocks(d.nblock, [&](int blk) { forward_block(m, d, blk); });
}

#define SAFEHANDS_INSTANTIATE(T)                                  \
  template void step(const Model&, Data<T>&);                     \
  template void forward(const Model&, Data<T>&);                  \
  template void forward_block(const Model&, Data<T>&, int);       \
  template void step_block(const Model&, Data<T>&, int);
SAFEHANDS_FOR_EACH_LANE_TYPE(SAFEHANDS_INSTANTIATE)
#undef SAFEHANDS_INSTANTIATE

}  // namespace safehands
