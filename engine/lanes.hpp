// Lane types: the arithmetic every engine kernel is written against.
//
// A kernel is a template over a lane type T. T is either a plain scalar (float, double: the
// reference path, one env at a time) or Lanes<S, W>: W envs side by side in one SIMD register
// (GCC vector extension). Both satisfy the same interface (+ - * /, comparisons, lane_select,
// lane_sqrt, lane_sincos), and every operation is an individually rounded IEEE operation, so with
// -ffp-contract=off the W-lane path computes exactly the bits of the scalar path, lane by lane.
// Transcendentals are our own polynomials for the same reason (libm and libmvec may differ).
#pragma once

#include <cmath>
#include <cstdint>
#include <type_traits>

namespace safehands {

// Native SIMD register width in bytes for the build's target (-march decides).
#if defined(__AVX512F__)
inline constexpr int kSimdBytes = 64;
#elif defined(__AVX__)
inline constexpr int kSimdBytes = 32;
#else
inline constexpr int kSimdBytes = 16;
#endif

template <class S, int W>
struct Lanes {
  static_assert(std::is_floating_point_v<S>, "Lanes holds float or double");
  // typedef, not using: GCC drops vector_size on a dependent alias declaration
  typedef S Vec __attribute__((vector_size(W * sizeof(S))));
  using IntS = std::conditional_t<sizeof(S) == 4, std::int32_t, std::int64_t>;
  typedef IntS Mask __attribute__((vector_size(W * sizeof(S))));

  Vec v;

  Lanes() = default;
  Lanes(S s) : v(Vec{} + s) {}  // NOLINT: broadcast a scalar, as a scalar T would accept it
  static Lanes from_vec(Vec x) {
    Lanes r;
    r.v = x;
    return r;
  }

  S operator[](int i) const { return v[i]; }
  void set(int i, S s) { v[i] = s; }

  friend Lanes operator+(Lanes a, Lanes b) { return from_vec(a.v + b.v); }
  friend Lanes operator-(Lanes a, Lanes b) { return from_vec(a.v - b.v); }
  friend Lanes operator*(Lanes a, Lanes b) { return from_vec(a.v * b.v); }
  friend Lanes operator/(Lanes a, Lanes b) { return from_vec(a.v / b.v); }
  friend Lanes operator-(Lanes a) { return from_vec(-a.v); }
  Lanes& operator+=(Lanes b) { v += b.v; return *this; }
  Lanes& operator-=(Lanes b) { v -= b.v; return *this; }
  Lanes& operator*=(Lanes b) { v *= b.v; return *this; }
  Lanes& operator/=(Lanes b) { v /= b.v; return *this; }

  friend Mask operator<(Lanes a, Lanes b) { return a.v < b.v; }
  friend Mask operator>(Lanes a, Lanes b) { return a.v > b.v; }
  friend Mask operator<=(Lanes a, Lanes b) { return a.v <= b.v; }
  friend Mask operator>=(Lanes a, Lanes b) { return a.v >= b.v; }
};

// ---- traits ---------------------------------------------------------------------------------
template <class T>
struct LaneTraits {
  using Scalar = T;
  static constexpr int width = 1;
};
template <class S, int W>
struct LaneTraits<Lanes<S, W>> {
  using Scalar = S;
  static constexpr int width = W;
};
template <class T>
using lane_scalar_t = typename LaneTraits<T>::Scalar;
template <class T>
inline constexpr int lane_width_v = LaneTraits<T>::width;

// Native-width packs: the throughput path.
using PackF = Lanes<float, kSimdBytes / 4>;
inline constexpr int kMaxLaneWidth = kSimdBytes / 4;  // the widest pack: floats
using PackD = Lanes<double, kSimdBytes / 8>;

// ---- per-lane access --------------------------------------------------------------------------
template <class S>
inline S lane_get(S x, int) { return x; }
template <class S, int W>
inline S lane_get(const Lanes<S, W>& x, int i) { return x.v[i]; }
template <class S>
inline void lane_set(S& x, int, S s) { x = s; }
template <class S, int W>
inline void lane_set(Lanes<S, W>& x, int i, S s) { x.v[i] = s; }

// ---- select, min, max, abs -------------------------------------------------------------------
template <class S>
inline S lane_select(bool c, S a, S b) { return c ? a : b; }
template <class S, int W>
inline Lanes<S, W> lane_select(typename Lanes<S, W>::Mask c, Lanes<S, W> a, Lanes<S, W> b) {
  return Lanes<S, W>::from_vec(c ? a.v : b.v);
}
// True if any lane of a comparison result is set.
inline bool lane_any(bool c) { return c; }
template <class M>
inline bool lane_any(const M& c) {
  for (int i = 0; i < static_cast<int>(sizeof(M) / sizeof(c[0])); ++i)
    if (c[i]) return true;
  return false;
}
template <class T>
inline T lane_min(T a, T b) { return lane_select(a < b, a, b); }
template <class T>
inline T lane_max(T a, T b) { return lane_select(a > b, a, b); }
template <class T>
inline T lane_abs(T a) { return lane_select(a < T(0), -a, a); }
template <class T>
inline T lane_clamp(T x, T lo, T hi) { return lane_min(lane_max(x, lo), hi); }

// ---- sqrt (correctly rounded in IEEE, so scalar and vector agree bit for bit) ---------------
inline float lane_sqrt(float x) { return __builtin_sqrtf(x); }
inline double lane_sqrt(double x) { return __builtin_sqrt(x); }
template <class S, int W>
inline Lanes<S, W> lane_sqrt(Lanes<S, W> x) {
  Lanes<S, W> r;
  for (int i = 0; i < W; ++i) r.v[i] = lane_sqrt(x.v[i]);
  return r;
}

// ---- round to nearest integer value, branch-free (add and subtract 1.5 * 2^mantissa) --------
template <class T>
inline T lane_round(T x) {
  using S = lane_scalar_t<T>;
  const T magic = T(sizeof(S) == 4 ? S(12582912.0f) : S(6755399441055744.0));
  return (x + magic) - magic;
}

// Quadrant bits of an integer-valued T: lane-wise (k mod 4) as masks for bit 0 and bit 1.
namespace detail {
inline bool quadrant_bit(float k, int bit) { return (static_cast<std::int32_t>(k) >> bit) & 1; }
inline bool quadrant_bit(double k, int bit) { return (static_cast<std::int64_t>(k) >> bit) & 1; }
template <class S, int W>
inline typename Lanes<S, W>::Mask quadrant_bit(Lanes<S, W> k, int bit) {
  using Mask = typename Lanes<S, W>::Mask;
  Mask ki = __builtin_convertvector(k.v, Mask);
  return ((ki >> bit) & 1) != 0;
}
}  // namespace detail

// sin and cos together. Range reduction by pi/2 in three parts (Cody-Waite), then Taylor
// polynomials on [-pi/4, pi/4] of degree 15 (sin) and 16 (cos): truncation error below 5e-17,
// so the double path is as accurate as libm for the angles joints reach (|x| < 1e5).
template <class T>
inline void lane_sincos(T x, T& s, T& c) {
  using S = lane_scalar_t<T>;
  const T two_over_pi = T(S(0.636619772367581343075535053490057448));
  // pi/2 = p1 + p2 + p3, each exactly representable with trailing zero bits.
  const T p1 = T(S(sizeof(S) == 4 ? 1.5703125 : 1.57079632673412561417));
  const T p2 = T(S(sizeof(S) == 4 ? 4.83751296997070312e-04 : 6.07710050650619224932e-11));
  const T p3 = T(S(sizeof(S) == 4 ? 7.54978995489188216e-08 : 2.02226624879595063154e-21));
  T k = lane_round(x * two_over_pi);
  T r = ((x - k * p1) - k * p2) - k * p3;
  T r2 = r * r;
  // sin(r) = r (1 - r^2/3! + r^4/5! - ...), Horner in r^2
  T ps = T(S(1.0 / 1307674368000.0));
  ps = ps * r2 - T(S(1.0 / 6227020800.0));
  ps = ps * r2 + T(S(1.0 / 39916800.0));
  ps = ps * r2 - T(S(1.0 / 362880.0));
  ps = ps * r2 + T(S(1.0 / 5040.0));
  ps = ps * r2 - T(S(1.0 / 120.0));
  ps = ps * r2 + T(S(1.0 / 6.0));
  T sin_r = r - r * r2 * ps;
  // cos(r) = 1 - r^2/2! + r^4/4! - ...
  T pc = T(S(1.0 / 20922789888000.0));
  pc = pc * r2 - T(S(1.0 / 87178291200.0));
  pc = pc * r2 + T(S(1.0 / 479001600.0));
  pc = pc * r2 - T(S(1.0 / 3628800.0));
  pc = pc * r2 + T(S(1.0 / 40320.0));
  pc = pc * r2 - T(S(1.0 / 720.0));
  pc = pc * r2 + T(S(1.0 / 24.0));
  pc = pc * r2 - T(S(0.5));
  T cos_r = T(S(1)) + r2 * pc;
  // quadrant: swap on odd k; negate sin for k mod 4 in {2,3}, cos for {1,2}
  auto odd = detail::quadrant_bit(k, 0);
  auto high = detail::quadrant_bit(k, 1);
  T s0 = lane_select(odd, cos_r, sin_r);
  T c0 = lane_select(odd, sin_r, cos_r);
  s = lane_select(high, -s0, s0);
  auto odd_xor_high = detail::quadrant_bit(k + T(S(1)), 1);  // k mod 4 in {1,2}
  c = lane_select(odd_xor_high, -c0, c0);
}

// Apply f to every lane type the engine is compiled for (explicit instantiations).
#define SAFEHANDS_FOR_EACH_LANE_TYPE(X) \
  X(float)                              \
  X(double)                             \
  X(::safehands::PackF)                 \
  X(::safehands::PackD)

}  // namespace safehands
