// Keeping freed memory in the process. Eigen allocates its GEMM packing blocks and expression
// temporaries per product; with glibc's default thresholds, freed blocks of a few megabytes go
// back to the kernel (munmap, or a trim of the heap top) and the next product page-faults them
// in again: on Hand Over sizes, more time in page faults than in the products themselves.
#pragma once

#include <malloc.h>

namespace safehands::rl {

inline void retain_freed_memory() {
  static const bool done = [] {
    mallopt(M_MMAP_THRESHOLD, 256 << 20);  // blocks below 256 MiB come from the heap, and stay
    mallopt(M_TRIM_THRESHOLD, 1 << 30);    // do not give the heap top back below 1 GiB free
    mallopt(M_TOP_PAD, 64 << 20);          // grow the heap in 64 MiB steps
    return true;
  }();
  (void)done;
}

}  // namespace safehands::rl
