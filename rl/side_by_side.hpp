// Two independent pieces of learner work side by side, one thread each. The learner's networks
// come in pairs that share nothing but their input (an agent's reward and cost critics; the two
// agents' actors during a rollout), and at these sizes a GEMM reaches a larger share of a core
// alone than split over two. Inside a section the networks' GEMMs and layer loops run on its
// own thread (OpenMP regions do not nest), so a result does not depend on which thread takes
// which piece. With one thread, or when `allowed` is false, the two run in order on the caller.
#pragma once

#include <omp.h>

namespace safehands::rl {

template <class First, class Second>
void side_by_side(const First& first, const Second& second, bool allowed = true) {
#pragma omp parallel sections num_threads(2) if (allowed && omp_get_max_threads() > 1)
  {
#pragma omp section
    first();
#pragma omp section
    second();
  }
}

}  // namespace safehands::rl
