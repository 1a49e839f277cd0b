// Software prefetch for the kernels' body loops.
//
// A block's slice of a per-body field spans several 4 KB pages (xmat: 9 values x 64 bytes per
// body for 16 float lanes), and the hardware prefetchers start over at each page, so once the
// batch outgrows the last-level cache (8192 envs of two hands) a body loop stalls on every page
// it enters. The body loops therefore ask for the fields of the body kPrefetchAhead ahead.
#pragma once

#include <cstdint>

namespace safehands {

// How many bodies (or DoFs) ahead a loop prefetches: a few hundred cycles of work per body and
// block against ~100 ns of memory latency.
inline constexpr int kPrefetchAhead = 4;

namespace detail {
template <int kWrite, class T>
inline void prefetch_lines(const T* p, int count) {
  constexpr std::uintptr_t kLine = 64;
  const auto begin = reinterpret_cast<std::uintptr_t>(p) & ~(kLine - 1);
  const auto end = reinterpret_cast<std::uintptr_t>(p + count);
  for (std::uintptr_t a = begin; a < end; a += kLine) __builtin_prefetch(reinterpret_cast<const void*>(a), kWrite, 3);
}
}  // namespace detail

// The cache lines of count values of T starting at p, to be read soon.
template <class T>
inline void prefetch_read(const T* p, int count) {
  detail::prefetch_lines<0>(p, count);
}
// The same, to be written soon (fetched for ownership).
template <class T>
inline void prefetch_write(const T* p, int count) {
  detail::prefetch_lines<1>(p, count);
}

}  // namespace safehands
