// Small fixed-size algebra over a lane type T: 3-vectors, 3x3 matrices, spatial motion and force
// vectors, spatial inertias. All spatial quantities in the engine are expressed in world
// coordinates at the world origin (Featherstone, RBDA section 2; MuJoCo's c-frame convention with
// the origin as reference point), so no coordinate transforms are needed between bodies.
// Ordering of 6-vectors: angular first, linear second.
#pragma once

#include "engine/lanes.hpp"

namespace safehands {

template <class T>
struct Vec3 {
  T x, y, z;
};
template <class T>
inline Vec3<T> operator+(const Vec3<T>& a, const Vec3<T>& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
template <class T>
inline Vec3<T> operator-(const Vec3<T>& a, const Vec3<T>& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
template <class T>
inline Vec3<T> operator-(const Vec3<T>& a) { return {-a.x, -a.y, -a.z}; }
template <class T>
inline Vec3<T> operator*(const T& s, const Vec3<T>& a) { return {s * a.x, s * a.y, s * a.z}; }
template <class T>
inline T dot(const Vec3<T>& a, const Vec3<T>& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
template <class T>
inline Vec3<T> cross(const Vec3<T>& a, const Vec3<T>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

// Row-major 3x3 matrix.
template <class T>
struct Mat3 {
  T m[9];
  Vec3<T> col(int j) const { return {m[j], m[3 + j], m[6 + j]}; }
};
template <class T>
inline Vec3<T> operator*(const Mat3<T>& a, const Vec3<T>& v) {
  return {a.m[0] * v.x + a.m[1] * v.y + a.m[2] * v.z, a.m[3] * v.x + a.m[4] * v.y + a.m[5] * v.z,
          a.m[6] * v.x + a.m[7] * v.y + a.m[8] * v.z};
}
template <class T>
inline Mat3<T> operator*(const Mat3<T>& a, const Mat3<T>& b) {
  Mat3<T> r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      r.m[3 * i + j] = a.m[3 * i] * b.m[j] + a.m[3 * i + 1] * b.m[3 + j] + a.m[3 * i + 2] * b.m[6 + j];
  return r;
}

// Symmetric 3x3 matrix stored as (xx, yy, zz, xy, xz, yz).
template <class T>
struct Sym3 {
  T xx, yy, zz, xy, xz, yz;
};
template <class T>
inline Vec3<T> operator*(const Sym3<T>& s, const Vec3<T>& v) {
  return {s.xx * v.x + s.xy * v.y + s.xz * v.z, s.xy * v.x + s.yy * v.y + s.yz * v.z,
          s.xz * v.x + s.yz * v.y + s.zz * v.z};
}
// R S R^T for a rotation R and symmetric S.
template <class T>
inline Sym3<T> rotate_sym(const Mat3<T>& R, const Sym3<T>& S) {
  Vec3<T> c0 = S * Vec3<T>{R.m[0], R.m[1], R.m[2]};  // S * (row 0 of R)^T
  Vec3<T> c1 = S * Vec3<T>{R.m[3], R.m[4], R.m[5]};
  Vec3<T> c2 = S * Vec3<T>{R.m[6], R.m[7], R.m[8]};
  Vec3<T> r0{R.m[0], R.m[1], R.m[2]}, r1{R.m[3], R.m[4], R.m[5]}, r2{R.m[6], R.m[7], R.m[8]};
  return {dot(r0, c0), dot(r1, c1), dot(r2, c2), dot(r0, c1), dot(r0, c2), dot(r1, c2)};
}

// Spatial motion vector (angular w, linear v at the world origin).
template <class T>
struct Motion {
  Vec3<T> w, v;
};
// Spatial force vector (moment n about the world origin, force f).
template <class T>
struct Force {
  Vec3<T> n, f;
};
template <class T>
inline Motion<T> operator+(const Motion<T>& a, const Motion<T>& b) { return {a.w + b.w, a.v + b.v}; }
template <class T>
inline Motion<T> operator*(const T& s, const Motion<T>& a) { return {s * a.w, s * a.v}; }
template <class T>
inline Force<T> operator+(const Force<T>& a, const Force<T>& b) { return {a.n + b.n, a.f + b.f}; }
template <class T>
inline Force<T> operator-(const Force<T>& a, const Force<T>& b) { return {a.n - b.n, a.f - b.f}; }
template <class T>
inline Force<T> operator*(const T& s, const Force<T>& a) { return {s * a.n, s * a.f}; }
// Power pairing of a motion and a force.
template <class T>
inline T dot(const Motion<T>& m, const Force<T>& f) { return dot(m.w, f.n) + dot(m.v, f.f); }
// Motion cross motion, RBDA eq. (2.31).
template <class T>
inline Motion<T> cross_motion(const Motion<T>& a, const Motion<T>& b) {
  return {cross(a.w, b.w), cross(a.w, b.v) + cross(a.v, b.w)};
}
// Motion cross force, RBDA eq. (2.32).
template <class T>
inline Force<T> cross_force(const Motion<T>& a, const Force<T>& f) {
  return {cross(a.w, f.n) + cross(a.v, f.f), cross(a.w, f.f)};
}

// Rigid-body spatial inertia about the world origin: mass m, first moment h = m * c (c = COM),
// rotational inertia I about the origin (RBDA eq. 2.63).
template <class T>
struct Inertia {
  T m;
  Vec3<T> h;
  Sym3<T> I;
};
template <class T>
inline Force<T> operator*(const Inertia<T>& in, const Motion<T>& a) {
  return {in.I * a.w + cross(in.h, a.v), in.m * a.v - cross(in.h, a.w)};
}
template <class T>
inline Inertia<T> operator+(const Inertia<T>& a, const Inertia<T>& b) {
  return {a.m + b.m, a.h + b.h,
          {a.I.xx + b.I.xx, a.I.yy + b.I.yy, a.I.zz + b.I.zz, a.I.xy + b.I.xy, a.I.xz + b.I.xz,
           a.I.yz + b.I.yz}};
}

// Dense symmetric 6x6 (articulated-body inertia), row-major lower triangle packed: 21 entries.
template <class T>
struct Sym6 {
  T a[21];
  static constexpr int index(int i, int j) { return i >= j ? i * (i + 1) / 2 + j : j * (j + 1) / 2 + i; }
  T operator()(int i, int j) const { return a[index(i, j)]; }
  T& operator()(int i, int j) { return a[index(i, j)]; }
};
template <class T>
inline void to_array(const Motion<T>& m, T* x) {
  x[0] = m.w.x; x[1] = m.w.y; x[2] = m.w.z; x[3] = m.v.x; x[4] = m.v.y; x[5] = m.v.z;
}
template <class T>
inline Motion<T> motion_from(const T* x) { return {{x[0], x[1], x[2]}, {x[3], x[4], x[5]}}; }
template <class T>
inline Force<T> force_from(const T* x) { return {{x[0], x[1], x[2]}, {x[3], x[4], x[5]}}; }
template <class T>
inline void to_array(const Force<T>& f, T* x) {
  x[0] = f.n.x; x[1] = f.n.y; x[2] = f.n.z; x[3] = f.f.x; x[4] = f.f.y; x[5] = f.f.z;
}
// Sym6 times a motion vector gives a force vector.
template <class T>
inline Force<T> operator*(const Sym6<T>& A, const Motion<T>& m) {
  T x[6], y[6];
  to_array(m, x);
  for (int i = 0; i < 6; ++i) {
    T s = A(i, 0) * x[0];
    for (int j = 1; j < 6; ++j) s += A(i, j) * x[j];
    y[i] = s;
  }
  return force_from(y);
}
// Expand a rigid-body inertia into a Sym6 (RBDA eq. 2.63 in angular-first order).
template <class T>
inline Sym6<T> to_sym6(const Inertia<T>& in) {
  Sym6<T> A;
  const T zero(0);
  A(0, 0) = in.I.xx; A(1, 1) = in.I.yy; A(2, 2) = in.I.zz;
  A(1, 0) = in.I.xy; A(2, 0) = in.I.xz; A(2, 1) = in.I.yz;
  // off-diagonal blocks: n = ... + [h]x v and f = ... - [h]x w, so A(3+j, i) = [h]x(i, j)
  A(3, 0) = zero;    A(4, 0) = -in.h.z; A(5, 0) = in.h.y;
  A(3, 1) = in.h.z;  A(4, 1) = zero;    A(5, 1) = -in.h.x;
  A(3, 2) = -in.h.y; A(4, 2) = in.h.x;  A(5, 2) = zero;
  A(3, 3) = in.m; A(4, 4) = in.m; A(5, 5) = in.m;
  A(4, 3) = zero; A(5, 3) = zero; A(5, 4) = zero;
  return A;
}

// ---- loads and stores between kernel values and batched arrays; broadcasts of model constants
template <class T>
inline Vec3<T> load3(const T* p) { return {p[0], p[1], p[2]}; }
template <class T>
inline void store3(T* p, const Vec3<T>& v) { p[0] = v.x; p[1] = v.y; p[2] = v.z; }
template <class T>
inline Mat3<T> load_mat3(const T* p) {
  Mat3<T> r;
  for (int i = 0; i < 9; ++i) r.m[i] = p[i];
  return r;
}
template <class T>
inline void store_mat3(T* p, const Mat3<T>& r) {
  for (int i = 0; i < 9; ++i) p[i] = r.m[i];
}
template <class T>
inline Inertia<T> load_inertia(const T* p) {
  return {p[0], {p[1], p[2], p[3]}, {p[4], p[5], p[6], p[7], p[8], p[9]}};
}
template <class T>
inline void store_inertia(T* p, const Inertia<T>& in) {
  p[0] = in.m; store3(p + 1, in.h);
  p[4] = in.I.xx; p[5] = in.I.yy; p[6] = in.I.zz; p[7] = in.I.xy; p[8] = in.I.xz; p[9] = in.I.yz;
}
template <class T, class A>
inline Vec3<T> broadcast3(const A& a) {
  using S = lane_scalar_t<T>;
  return {T(static_cast<S>(a[0])), T(static_cast<S>(a[1])), T(static_cast<S>(a[2]))};
}
template <class T, class A>
inline Mat3<T> broadcast_mat3(const A& a) {
  using S = lane_scalar_t<T>;
  Mat3<T> r;
  for (int i = 0; i < 9; ++i) r.m[i] = T(static_cast<S>(a[i]));
  return r;
}
template <class T>
inline T broadcast(double a) { return T(static_cast<lane_scalar_t<T>>(a)); }

}  // namespace safehands
