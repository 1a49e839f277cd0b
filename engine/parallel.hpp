// The engine's parallel loops: blocks of envs spread over OpenMP threads (a static schedule for
// the smooth step, a dynamic one with contacts). Results never depend on the partition because a
// block reads and writes only its own slices and a thread's scratch carries nothing between
// blocks. Each thread sets flush-to-zero / denormals-are-zero first: a thread inherits the
// floating-point mode of its creator, and denormal arithmetic is far slower than normal.
#pragma once

#include <omp.h>

#if defined(__SSE__)
#include <xmmintrin.h>
#endif

namespace safehands {

inline void enable_flush_to_zero() {
#if defined(__SSE__)
  _mm_setcsr(_mm_getcsr() | 0x8040);  // FTZ (bit 15) | DAZ (bit 6)
#endif
}

// Number of threads parallel_for_blocks uses (OpenMP's current default).
int engine_threads();
// Sets it for subsequent calls; n >= 1.
void set_engine_threads(int n);

template <class F>
void parallel_for_blocks(int nblock, const F& fn) {
#pragma omp parallel
  {
    enable_flush_to_zero();
#pragma omp for schedule(static)
    for (int b = 0; b < nblock; ++b) fn(b);
  }
}

// The same loop, also passing the thread's index (0 .. engine_threads() - 1) so a stage can use
// that thread's scratch. Which thread runs a block never changes a result, so blocks are handed
// out dynamically: with contacts, blocks differ in cost (contact counts vary from env to env).
template <class F>
void parallel_for_blocks_with_thread(int nblock, const F& fn) {
#pragma omp parallel
  {
    enable_flush_to_zero();
    const int thread = omp_get_thread_num();
#pragma omp for schedule(dynamic, 1)
    for (int b = 0; b < nblock; ++b) fn(b, thread);
  }
}

}  // namespace safehands
