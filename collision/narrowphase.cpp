#include "collision/narrowphase.hpp"

#include <algorithm>
#include <cmath>
#include <fcl/fcl.h>

namespace safehands {

using Eigen::Vector3d;

Vector3d contact_tangent(const Vector3d& n) {
  const Vector3d axis = std::abs(n.x()) < 0.57735 ? Vector3d::UnitX() : Vector3d::UnitY();
  return (axis - n * n.dot(axis)).normalized();
}

namespace {

// Contact between two spheres given by centres and radii; normal from a to b, or
// fallback_normal() where the centres coincide (evaluated only then: most pairs tested are apart).
template <class FallbackNormal>
int sphere_pair(const Vector3d& ca, double ra, const Vector3d& cb, double rb, double margin, int feature,
                const FallbackNormal& fallback_normal, ContactPoint* out) {
  const Vector3d d = cb - ca;
  const double len = d.norm();
  const double dist = len - ra - rb;
  if (dist >= margin) return 0;
  const Vector3d n = len > 1e-12 ? Vector3d(d / len) : Vector3d(fallback_normal());
  out->normal = n;
  out->dist = dist;
  out->pos = ca + n * (ra + 0.5 * dist);
  out->feature = feature;
  return 1;
}

// Closest point parameters of segments p1 + s d1 and p2 + t d2, s, t in [0, 1]
// (Ericson, Real-Time Collision Detection, 5.1.9).
void closest_segment_params(const Vector3d& p1, const Vector3d& d1, const Vector3d& p2, const Vector3d& d2,
                            double& s, double& t) {
  const Vector3d r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  const double c = d1.dot(r), b = d1.dot(d2);
  const double denom = a * e - b * b;
  // parallel segments: take the middle of the overlap, so the point does not jump between ends
  if (denom <= 1e-12 * a * e) {
    const double lo = std::clamp(-c / a, 0.0, 1.0), hi = std::clamp((b - c) / a, 0.0, 1.0);
    s = 0.5 * (std::min(lo, hi) + std::max(lo, hi));
    t = std::clamp((b * s + f) / e, 0.0, 1.0);
    s = std::clamp((t * b - c) / a, 0.0, 1.0);
    return;
  }
  s = std::clamp((b * f - c * e) / denom, 0.0, 1.0);
  t = (b * s + f) / e;
  if (t < 0) {
    t = 0;
    s = std::clamp(-c / a, 0.0, 1.0);
  } else if (t > 1) {
    t = 1;
    s = std::clamp((b - c) / a, 0.0, 1.0);
  }
}

// Keeps at most 4 of n points (in place): the deepest, then the one farthest from it, then the
// two that span the largest area with them (Bullet's persistent-manifold reduction).
int reduce_manifold(ContactPoint* pts, int n) {
  if (n <= kMaxPairPoints) return n;
  int keep[4];
  keep[0] = 0;
  for (int i = 1; i < n; ++i)
    if (pts[i].dist < pts[keep[0]].dist) keep[0] = i;
  keep[1] = keep[0] == 0 ? 1 : 0;
  for (int i = 0; i < n; ++i)
    if ((pts[i].pos - pts[keep[0]].pos).squaredNorm() > (pts[keep[1]].pos - pts[keep[0]].pos).squaredNorm())
      keep[1] = i;
  const Vector3d& a = pts[keep[0]].pos;
  const Vector3d ab = pts[keep[1]].pos - a;
  const Vector3d n0 = pts[keep[0]].normal;
  double best_pos = -1, best_neg = 1;
  keep[2] = keep[3] = -1;
  for (int i = 0; i < n; ++i) {
    if (i == keep[0] || i == keep[1]) continue;
    const double side = n0.dot(ab.cross(pts[i].pos - a));
    if (side > best_pos) best_pos = side, keep[2] = i;
    if (side < best_neg) best_neg = side, keep[3] = i;
  }
  ContactPoint out[4];
  int m = 0;
  for (int k : keep)
    if (k >= 0 && std::find(keep, keep + m, k) == keep + m) out[m++] = pts[k];
  // keep the survivors in feature order so row order does not depend on the reduction
  for (int i = 1; i < m; ++i)
    for (int j = i; j > 0 && out[j].feature < out[j - 1].feature; --j) std::swap(out[j], out[j - 1]);
  std::copy(out, out + m, pts);
  return m;
}

}  // namespace

int collide_plane_sphere(const GeomPose& plane, const GeomPose& s, double radius, double margin, ContactPoint* out) {
  const Vector3d n = plane.rot.col(2);
  const double dist = n.dot(s.pos - plane.pos) - radius;
  if (dist >= margin) return 0;
  out->normal = n;
  out->dist = dist;
  out->pos = s.pos - n * (radius + 0.5 * dist);
  out->feature = 0;
  return 1;
}

int collide_plane_capsule(const GeomPose& plane, const GeomPose& c, double radius, double half_length,
                          double margin, ContactPoint* out) {
  int k = 0;
  for (int end = 0; end < 2; ++end) {
    GeomPose s{c.pos + c.rot.col(2) * (end == 0 ? -half_length : half_length), c.rot};
    if (collide_plane_sphere(plane, s, radius, margin, out + k)) out[k++].feature = end;
  }
  return k;
}

int collide_plane_vertices(const GeomPose& plane, const GeomPose& body, const Vec3d* vertices, int nvertex,
                           double margin, ContactPoint* out) {
  // at most 64 candidate vertices are considered; a hull with more below the plane is reduced
  constexpr int kMaxCandidates = 64;
  ContactPoint cand[kMaxCandidates];
  const Vector3d n = plane.rot.col(2);
  int k = 0;
  for (int i = 0; i < nvertex && k < kMaxCandidates; ++i) {
    const Vector3d p = body.pos + body.rot * Vector3d(vertices[i][0], vertices[i][1], vertices[i][2]);
    const double dist = n.dot(p - plane.pos);
    if (dist >= margin) continue;
    cand[k].normal = n;
    cand[k].dist = dist;
    cand[k].pos = p - n * (0.5 * dist);
    cand[k].feature = i;
    ++k;
  }
  k = reduce_manifold(cand, k);
  std::copy(cand, cand + k, out);
  return k;
}

int collide_plane_box(const GeomPose& plane, const GeomPose& box, const Vector3d& half, double margin,
                      ContactPoint* out) {
  Vec3d corners[8];
  for (int i = 0; i < 8; ++i)
    corners[i] = {(i & 1 ? 1 : -1) * half.x(), (i & 2 ? 1 : -1) * half.y(), (i & 4 ? 1 : -1) * half.z()};
  return collide_plane_vertices(plane, box, corners, 8, margin, out);
}

int collide_plane_ellipsoid(const GeomPose& plane, const GeomPose& e, const Vector3d& radii, double margin,
                            ContactPoint* out) {
  const Vector3d n = plane.rot.col(2);
  // support point towards -n: x = -S^2 m / sqrt(m' S^2 m), m = R' n in the ellipsoid frame
  const Vector3d m = e.rot.transpose() * n;
  const Vector3d s2m = radii.cwiseProduct(radii).cwiseProduct(m);
  const double h = std::sqrt(m.dot(s2m));
  const double dist = n.dot(e.pos - plane.pos) - h;
  if (dist >= margin) return 0;
  const Vector3d deepest = e.pos - e.rot * (s2m / h);
  out->normal = n;
  out->dist = dist;
  out->pos = deepest - n * (0.5 * dist);
  out->feature = 0;
  return 1;
}

int collide_sphere_sphere(const GeomPose& a, double ra, const GeomPose& b, double rb, double margin,
                          ContactPoint* out) {
  return sphere_pair(a.pos, ra, b.pos, rb, margin, 0, [] { return Vector3d::UnitZ(); }, out);
}

int collide_sphere_capsule(const GeomPose& s, double rs, const GeomPose& c, double rc, double half_length,
                           double margin, ContactPoint* out) {
  const Vector3d axis = c.rot.col(2);
  const double t = std::clamp(axis.dot(s.pos - c.pos), -half_length, half_length);
  return sphere_pair(s.pos, rs, c.pos + t * axis, rc, margin, 0, [&] { return contact_tangent(axis); }, out);
}

int collide_sphere_box(const GeomPose& s, double rs, const GeomPose& box, const Vector3d& half, double margin,
                       ContactPoint* out) {
  const Vector3d local = box.rot.transpose() * (s.pos - box.pos);
  const Vector3d clamped = local.cwiseMax(-half).cwiseMin(half);
  Vector3d n_local, surface;
  double dist;
  if (clamped != local) {  // centre outside: nearest point on the surface
    const Vector3d d = local - clamped;
    const double len = d.norm();
    dist = len - rs;
    n_local = d / len;
    surface = clamped;
  } else {  // centre inside: leave through the nearest face
    int axis = 0;
    double best = INFINITY;
    for (int i = 0; i < 3; ++i) {
      const double depth = half[i] - std::abs(local[i]);
      if (depth < best) best = depth, axis = i;
    }
    n_local = Vector3d::Zero();
    n_local[axis] = local[axis] >= 0 ? 1 : -1;
    surface = local;
    surface[axis] = n_local[axis] * half[axis];
    dist = -best - rs;
  }
  if (dist >= margin) return 0;
  const Vector3d n_box_to_sphere = box.rot * n_local;
  const Vector3d surface_w = box.pos + box.rot * surface;
  out->normal = -n_box_to_sphere;  // from the sphere (first) to the box
  out->dist = dist;
  out->pos = surface_w + n_box_to_sphere * (0.5 * dist);
  out->feature = 0;
  return 1;
}

int collide_capsule_capsule(const GeomPose& a, double ra, double ha, const GeomPose& b, double rb, double hb,
                            double margin, ContactPoint* out) {
  const Vector3d pa = a.pos - ha * a.rot.col(2), da = 2 * ha * a.rot.col(2);
  const Vector3d pb = b.pos - hb * b.rot.col(2), db = 2 * hb * b.rot.col(2);
  double s, t;
  closest_segment_params(pa, da, pb, db, s, t);
  // where the axes meet: across both axes, or across a's where they are parallel
  const auto fallback = [&] {
    const Vector3d across = a.rot.col(2).cross(b.rot.col(2));
    return across.norm() > 1e-9 ? Vector3d(across.normalized()) : contact_tangent(a.rot.col(2));
  };
  return sphere_pair(pa + s * da, ra, pb + t * db, rb, margin, 0, fallback, out);
}

int collide_box_box(const GeomPose& a, const Vector3d& ha, const GeomPose& b, const Vector3d& hb, double margin,
                    ContactPoint* out) {
  // separating-axis test over the 15 axes; the separation along an axis is |d.L| - rA - rB
  const Vector3d d = b.pos - a.pos;
  auto radius = [](const GeomPose& g, const Vector3d& h, const Vector3d& L) {
    return h.x() * std::abs(g.rot.col(0).dot(L)) + h.y() * std::abs(g.rot.col(1).dot(L)) +
           h.z() * std::abs(g.rot.col(2).dot(L));
  };
  double best_face = -INFINITY, best_edge = -INFINITY;
  int face_box = 0, face_axis = 0;
  for (int box = 0; box < 2; ++box) {
    const GeomPose& g = box == 0 ? a : b;
    for (int i = 0; i < 3; ++i) {
      const Vector3d L = g.rot.col(i);
      const double sep = std::abs(d.dot(L)) - radius(a, ha, L) - radius(b, hb, L);
      if (sep >= margin) return 0;
      // faces of b must beat faces of a clearly, so the reference face does not flicker
      if (sep > best_face + (box == 1 ? 1e-9 : 0.0)) best_face = sep, face_box = box, face_axis = i;
    }
  }
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      Vector3d L = a.rot.col(i).cross(b.rot.col(j));
      const double len = L.norm();
      if (len < 1e-6) continue;  // parallel edges: covered by the face axes
      L /= len;
      const double sep = std::abs(d.dot(L)) - radius(a, ha, L) - radius(b, hb, L);
      if (sep >= margin) return 0;
      best_edge = std::max(best_edge, sep);
    }
  // edge-edge contact: a single point, from the general path
  if (best_edge > best_face + 1e-5) return -1;

  // face contact: clip the incident face of the other box against the reference face's sides
  const GeomPose& ref = face_box == 0 ? a : b;
  const GeomPose& inc = face_box == 0 ? b : a;
  const Vector3d& href = face_box == 0 ? ha : hb;
  const Vector3d& hinc = face_box == 0 ? hb : ha;
  const Vector3d to_inc = face_box == 0 ? d : Vector3d(-d);
  const Vector3d n = ref.rot.col(face_axis) * (to_inc.dot(ref.rot.col(face_axis)) >= 0 ? 1.0 : -1.0);
  int inc_axis = 0;
  double most_anti = INFINITY;
  for (int k = 0; k < 3; ++k) {
    const double c = n.dot(inc.rot.col(k));
    if (-std::abs(c) < most_anti) most_anti = -std::abs(c), inc_axis = k;
  }
  const double inc_sign = n.dot(inc.rot.col(inc_axis)) > 0 ? -1.0 : 1.0;  // the face looking back at ref
  const int u = (inc_axis + 1) % 3, v = (inc_axis + 2) % 3;
  const Vector3d face_c = inc.pos + inc_sign * hinc[inc_axis] * inc.rot.col(inc_axis);
  Vector3d poly[8], next[8];
  int np = 4;
  const double su[4] = {-1, 1, 1, -1}, sv[4] = {-1, -1, 1, 1};
  for (int k = 0; k < 4; ++k) poly[k] = face_c + su[k] * hinc[u] * inc.rot.col(u) + sv[k] * hinc[v] * inc.rot.col(v);
  // Sutherland-Hodgman against the four side planes of the reference face
  for (int side = 0; side < 4; ++side) {
    const int axis = (face_axis + 1 + side / 2) % 3;
    const double sgn = side % 2 ? -1.0 : 1.0;
    const Vector3d pn = sgn * ref.rot.col(axis);
    const double off = pn.dot(ref.pos) + href[axis];
    int nn = 0;
    for (int k = 0; k < np; ++k) {
      const Vector3d& p = poly[k];
      const Vector3d& q = poly[(k + 1) % np];
      const double dp = pn.dot(p) - off, dq = pn.dot(q) - off;
      // a convex polygon gains at most one vertex per clipping plane: 4 + 4 fit in poly[8]
      const bool p_inside = dp <= 0, q_inside = dq <= 0;
      if (p_inside) next[nn++] = p;
      if (p_inside != q_inside) next[nn++] = p + (q - p) * (dp / (dp - dq));
    }
    np = nn;
    std::copy(next, next + np, poly);
    if (np == 0) return -1;
  }
  const Vector3d face_p = ref.pos + n * href[face_axis];
  ContactPoint cand[8];
  int k = 0;
  for (int i = 0; i < np; ++i) {
    const double dist = n.dot(poly[i] - face_p);
    if (dist >= margin) continue;
    cand[k].normal = face_box == 0 ? n : Vector3d(-n);
    cand[k].dist = dist;
    cand[k].pos = poly[i] - n * (0.5 * dist);
    cand[k].feature = i;
    ++k;
  }
  k = reduce_manifold(cand, k);
  std::copy(cand, cand + k, out);
  return k;
}

// Signed distance from a point to a box (half-extents h, box frame) and the outward normal.
double box_signed_distance(const Vector3d& q, const Vector3d& h, Vector3d& normal) {
  const Vector3d d = q.cwiseAbs() - h;
  const Vector3d sign(q.x() < 0 ? -1 : 1, q.y() < 0 ? -1 : 1, q.z() < 0 ? -1 : 1);
  if (d.maxCoeff() > 0) {
    const Vector3d outside = d.cwiseMax(0.0);
    const double len = outside.norm();
    normal = outside.cwiseProduct(sign) / len;
    return len;
  }
  int axis = 0;
  const double depth = d.maxCoeff(&axis);
  normal = Vector3d::Zero();
  normal[axis] = sign[axis];
  return depth;
}

namespace {

// The parameter t in [0, 1] of the deepest point of the segment a + t d (box frame) in the box of
// half-extents h: the minimum of the signed distance f(t), which is convex in t (the distance to
// a convex set outside it, the largest face distance inside). Exact, by pieces: the t where a
// coordinate crosses a face plane (a_i + t d_i = +-h_i) cut [0, 1] into at most 7 intervals, on
// each of which every coordinate keeps its side. On an interval with coordinates outside, f^2 is
// the sum of their squared excesses s_i (a_i + t d_i) - h_i (s_i their side), a quadratic in t
// minimized in closed form. On the one interval inside the box (if the segment enters it),
// f = max_i (|a_i + t d_i| - h_i) is piecewise linear, so its minimum is at an end of the interval,
// where a coordinate crosses 0, or where two of the face distances are equal.
double deepest_segment_point(const Vector3d& a, const Vector3d& d, const Vector3d& h) {
  double cut[8];
  int ncut = 0;
  cut[ncut++] = 0;
  for (int i = 0; i < 3; ++i) {
    if (d[i] == 0) continue;
    for (const double face : {-h[i], h[i]}) {
      const double t = (face - a[i]) / d[i];
      if (!(t > 0 && t < 1)) continue;
      int k = ncut++;  // insertion keeps the cuts sorted
      for (; cut[k - 1] > t; --k) cut[k] = cut[k - 1];
      cut[k] = t;
    }
  }
  cut[ncut++] = 1;
  auto inside_depth = [&](double t) {
    return std::max({std::abs(a[0] + t * d[0]) - h[0], std::abs(a[1] + t * d[1]) - h[1], std::abs(a[2] + t * d[2]) - h[2]});
  };
  double best_t = 0, best_f = INFINITY;
  auto consider = [&](double t, double f) {
    if (f < best_f) best_f = f, best_t = t;
  };
  for (int k = 0; k + 1 < ncut; ++k) {
    const double t0 = cut[k], t1 = cut[k + 1];
    const double mid = 0.5 * (t0 + t1);
    double cc = 0, cg = 0, gg = 0;  // sum c_i^2, c_i g_i, g_i^2 of the excesses c_i + t g_i
    bool outside = false;
    for (int i = 0; i < 3; ++i) {
      const double p = a[i] + mid * d[i];
      if (std::abs(p) <= h[i]) continue;
      const double s = p > 0 ? 1.0 : -1.0;
      const double c = s * a[i] - h[i], g = s * d[i];
      cc += c * c, cg += c * g, gg += g * g;
      outside = true;
    }
    if (outside) {
      const double t = gg > 0 ? std::clamp(-cg / gg, t0, t1) : t0;
      consider(t, std::sqrt(std::max(cc + t * (2 * cg + t * gg), 0.0)));
      continue;
    }
    auto candidate = [&](double t) {
      if (t >= t0 && t <= t1) consider(t, inside_depth(t));
    };
    candidate(t0);
    candidate(t1);
    for (int i = 0; i < 3; ++i) {
      if (d[i] != 0) candidate(-a[i] / d[i]);
      for (int j = i + 1; j < 3; ++j)
        for (const double si : {-1.0, 1.0})
          for (const double sj : {-1.0, 1.0}) {
            // si (a_i + t d_i) - h_i = sj (a_j + t d_j) - h_j
            const double slope = si * d[i] - sj * d[j];
            if (slope != 0) candidate((h[i] - h[j] - si * a[i] + sj * a[j]) / slope);
          }
    }
  }
  return best_t;
}

}  // namespace

int collide_capsule_box(const GeomPose& c, double radius, double half_length, const GeomPose& box, const Vector3d& half,
                        double margin, ContactPoint* out) {
  // the segment in the box frame
  const Vector3d a = box.rot.transpose() * (c.pos - half_length * c.rot.col(2) - box.pos);
  const Vector3d b = box.rot.transpose() * (c.pos + half_length * c.rot.col(2) - box.pos);
  // no point within the margin if the segment's bounds, grown by radius and margin, miss the box
  // on an axis of the box frame (a box near a finger usually ends here)
  const Vector3d reach = half.array() + (radius + margin);
  if ((a.cwiseMin(b).array() >= reach.array()).any() || (a.cwiseMax(b).array() <= -reach.array()).any()) return 0;
  auto sd = [&](double t, Vector3d& n) { return box_signed_distance(a + t * (b - a), half, n); };
  const double t_min = deepest_segment_point(a, b - a, half);
  Vector3d n0, n1, nm;
  const double s0 = sd(0, n0), s1 = sd(1, n1), sm = sd(t_min, nm);
  int k = 0;
  auto emit = [&](double t, double s, const Vector3d& n_local, int feature) {
    const double dist = s - radius;
    if (dist >= margin) return;
    const Vector3d q = box.pos + box.rot * (a + t * (b - a));
    const Vector3d n_world = box.rot * n_local;  // box -> capsule
    out[k].normal = -n_world;                     // first geom (capsule) -> second (box)
    out[k].dist = dist;
    out[k].pos = q - n_world * (0.5 * (s + radius));
    out[k].feature = feature;
    ++k;
  };
  // both ends (a capsule lying on a face rests on two points), and an interior minimum when the
  // segment dips lower between them (a capsule across an edge)
  emit(0, s0, n0, 0);
  emit(1, s1, n1, 1);
  if (sm < std::min(s0, s1) - 1e-7) emit(t_min, sm, nm, 2);
  return k;
}

namespace {
// Parameter in [0, 1] of the point of the segment u0 + s du nearest to the origin.
double nearest_to_origin(const Vector3d& u0, const Vector3d& du) {
  return du.squaredNorm() > 0 ? std::clamp(-u0.dot(du) / du.squaredNorm(), 0.0, 1.0) : 0.0;
}
}  // namespace

double ellipsoid_capsule_distance_bound(const GeomPose& e, const Vector3d& radii, const GeomPose& c, double radius,
                                        double half_length) {
  const Vector3d inv_s = radii.cwiseInverse();
  const Vector3d u0 = (e.rot.transpose() * (c.pos - half_length * c.rot.col(2) - e.pos)).cwiseProduct(inv_s);
  const Vector3d du = (e.rot.transpose() * (2 * half_length * c.rot.col(2))).cwiseProduct(inv_s);
  return radii.minCoeff() * ((u0 + nearest_to_origin(u0, du) * du).norm() - 1) - radius;
}

namespace {

// Closest point y of the ellipsoid sum (y_i / r_i)^2 <= 1 (its own frame, r2 = squared semi-axes)
// to a point p outside it: y_i = r2_i p_i / (r2_i + t), t > 0 the root of
//   q(t) = |(D + t I)^-1 g| = 1,  D = diag(r2), g_i = r_i p_i
// (Eberly, "Distance from a point to an ellipse, an ellipsoid, or a hyperellipsoid", 2013). This is
// the trust-region secular equation: 1/q(t) is concave and increasing (More and Sorensen, 1983), so
// Newton on 1/q = 1 from a start at or below the root climbs to it monotonically, and from above
// it lands below in one step; for a near-spherical ellipsoid (1/q is linear for a sphere) it takes
// two or three steps. `t` is the start on entry (the previous root along a segment), the root on exit.
//
// The tolerances of this search and of the segment's below are set by what a contact needs: its
// points to well below a micrometre (the state itself is float: 1e-8 m at a metre), not to the
// last bit of a double.
constexpr double kRootStep = 1e-6;     // Newton: the last step relative to t + the largest r2
constexpr double kSegmentSlope = 1e-9;  // the segment's minimum: |g'(s)| / |d|, and the bracket in s
// Newton's step on 1/q = 1, q^2 = sum_i g2_i / (c_i + v)^2, at v; NaN where q has no slope (p at
// the centre). The step on 1/q is (q - 1) q^2 / s with s = -d(q^2)/dv / 2 = sum_i g2_i / (c_i + v)^3.
double secular_newton_step(const Vector3d& g2, const Vector3d& c, double v) {
  double q2 = 0, slope = 0;
  for (int i = 0; i < 3; ++i) {
    const double inv = 1 / (c[i] + v);
    const double a = g2[i] * inv * inv;
    q2 += a;
    slope += a * inv;
  }
  if (!(slope > 0)) return NAN;
  const double q = std::sqrt(q2);
  return (q - 1) * q2 / slope;
}

Vector3d closest_on_ellipsoid(const Vector3d& r2, const Vector3d& p, double& t) {
  const Vector3d g2 = r2.cwiseProduct(p).cwiseProduct(p);
  if (!(t > 0)) t = 0;  // any start is fine (see the loop); 0 is below every root
  const double scale = r2.maxCoeff();
  for (int it = 0; it < 100; ++it) {
    const double step = secular_newton_step(g2, r2, t);
    if (std::isnan(step)) break;
    // quadratic convergence: after a step this small the error is about its square, 1e-12 of
    // the scale (y to 1e-14 m on an egg of centimetres)
    const bool converged = std::abs(step) <= kRootStep * (t + scale);
    // a negative step means the start was above the root: 1/q is concave, so the step lands at
    // or below it, where the iteration is monotone (or at 0, below every root of an outside point)
    t = std::max(t + step, 0.0);
    if (converged) break;
  }
  return {r2[0] * p[0] / (r2[0] + t), r2[1] * p[1] / (r2[1] + t), r2[2] * p[2] / (r2[2] + t)};
}

// Closest surface point y to a point p inside the ellipsoid (sum p_i^2 / r2_i < 1): the same
// y_i = r2_i p_i / (r2_i + t), now with t in (-min r2, 0). q(t) = 1 has one root there (q falls
// from infinity at -min r2 to below 1 at 0), the one of the nearest surface point (the
// trust-region condition t >= -min r2 selects it among the stationary points), and 1/q is
// concave and increasing on the whole range, so Newton climbs to it from any start below it: for
// each axis with p_i != 0 the term g2_i / (r2_i + t)^2 alone reaches 1 at r2_i + t = r_i |p_i|,
// and the largest such t is a start. The unknown is u = t + min r2, the distance from the pole:
// near it (p close to the plane of the larger semi-axes) r2_i + t would lose its digits to
// cancellation. False when every component along the smallest semi-axes is zero (p on that
// plane, where the nearest points can form a circle): the caller takes the general path.
bool closest_on_ellipsoid_from_inside(const Vector3d& r2, const Vector3d& radii, const Vector3d& p, Vector3d& y) {
  const Vector3d g2 = r2.cwiseProduct(p).cwiseProduct(p);
  const double r2_min = r2.minCoeff();
  const Vector3d gap = r2.array() - r2_min;  // r2_i + t = gap_i + u, exactly 0 + u on the smallest axes
  double u = 0;
  for (int i = 0; i < 3; ++i)
    if (g2[i] > 0) u = std::max(u, radii[i] * std::abs(p[i]) - gap[i]);
  if (!(u > 0)) return false;
  for (int it = 0; it < 100; ++it) {
    const double step = secular_newton_step(g2, gap, u);
    if (std::isnan(step)) break;
    // relative to u, the nearest axis's denominator (a rare path: to full precision)
    const bool converged = std::abs(step) <= 1e-12 * u;
    u = std::min(u + std::max(step, 0.0), r2_min);  // monotone from below; the root is below t = 0
    if (converged) break;
  }
  for (int i = 0; i < 3; ++i) y[i] = r2[i] * p[i] / (gap[i] + u);
  return true;
}

// The minimum over s in [0, 1] of a convex function of s given by its derivative slope(s)
// (increasing): a bracketed root of the derivative (regula falsi, Illinois variant) unless an end
// is the minimum. The first probe is s_first, a guess near the answer: its sign says which end
// brackets the root, and an end that does not bracket it is the minimum. `scale` is what the
// slopes are measured against (|d| for a segment s d).
template <class Slope>
double minimize_on_unit_interval(const Slope& slope, double s_first, double scale) {
  double s = s_first;
  const double f_mid = slope(s_first);
  if (std::abs(f_mid) <= kSegmentSlope * scale) return s;
  const bool root_above = f_mid < 0;
  const double end = root_above ? 1.0 : 0.0;
  const double f_end = end == s_first ? f_mid : slope(end);
  if (root_above ? f_end <= 0 : f_end >= 0) return end;
  double lo = root_above ? s_first : 0.0, hi = root_above ? 1.0 : s_first;
  double f_lo = root_above ? f_mid : f_end, f_hi = root_above ? f_end : f_mid;
  int side = 0;
  for (int it = 0; it < 100 && hi - lo > kSegmentSlope; ++it) {
    s = (lo * f_hi - hi * f_lo) / (f_hi - f_lo);
    const double f = slope(s);
    if (std::abs(f) <= kSegmentSlope * scale) break;
    if (f < 0) {
      lo = s, f_lo = f;
      if (side == -1) f_hi *= 0.5;  // Illinois: halve the stale end so it does not stall
      side = -1;
    } else {
      hi = s, f_hi = f;
      if (side == 1) f_lo *= 0.5;
      side = 1;
    }
  }
  return s;
}

// Closest points x (on the segment x0 + s d, s in [0, 1]) and y (on the ellipsoid surface) in the
// ellipsoid's frame; false when the segment enters the ellipsoid.
bool segment_ellipsoid_closest(const Vector3d& x0, const Vector3d& d, const Vector3d& radii, Vector3d& x, Vector3d& y) {
  // inside test in the scaled frame, where the ellipsoid is the unit ball: the segment's nearest
  // point to the origin in closed form
  const Vector3d inv_r = radii.cwiseInverse();
  const Vector3d u0 = x0.cwiseProduct(inv_r), du = d.cwiseProduct(inv_r);
  const double s_in = nearest_to_origin(u0, du);
  if ((u0 + s_in * du).squaredNorm() <= 1) return false;

  // g(s) = |x(s) - y(x(s))|, the distance of the segment point to the ellipsoid, is convex and C1
  // outside it with g'(s) = n(s) . d, n the outward unit direction. The first probe is s_in, the
  // nearest point in the scaled frame, which for a near-spherical ellipsoid is close to the answer.
  const Vector3d r2 = radii.cwiseProduct(radii);
  double t = 0;
  double last_s = -1;
  auto slope = [&](double s) {  // g'(s); leaves y at the closest point of x(s)
    last_s = s;
    const Vector3d xs = x0 + s * d;
    y = closest_on_ellipsoid(r2, xs, t);
    const Vector3d gap = xs - y;
    const double len = gap.norm();
    return len > 0 ? gap.dot(d) / len : 0.0;
  };
  const double d_len = d.norm();
  const double s = d_len > 0 ? minimize_on_unit_interval(slope, s_in, d_len) : s_in;
  x = x0 + s * d;
  if (s != last_s) y = closest_on_ellipsoid(r2, x, t);  // else y is still that of x(s)
  return true;
}

// For a segment that enters the ellipsoid: its deepest point x (the minimum over the segment of
// the signed distance to the surface, negative inside) and x's nearest surface point y, in the
// ellipsoid's frame. The signed distance of a convex body is convex (a supremum of its
// supporting planes' distances), with gradient the outward normal at y, so the same search as
// segment_ellipsoid_closest finds its minimum. False in the hard case of
// closest_on_ellipsoid_from_inside.
bool segment_ellipsoid_deepest(const Vector3d& x0, const Vector3d& d, const Vector3d& radii, Vector3d& x, Vector3d& y) {
  const Vector3d inv_r = radii.cwiseInverse();
  const Vector3d u0 = x0.cwiseProduct(inv_r), du = d.cwiseProduct(inv_r);
  const Vector3d r2 = radii.cwiseProduct(radii);
  double t = 0;  // the outside points' warm start
  bool found = true;
  // y for the segment point xs and the outward normal direction there (not normalised)
  auto nearest = [&](const Vector3d& xs) -> Vector3d {
    if (xs.cwiseProduct(inv_r).squaredNorm() >= 1) {
      y = closest_on_ellipsoid(r2, xs, t);
      return xs - y;
    }
    if (!closest_on_ellipsoid_from_inside(r2, radii, xs, y)) found = false;
    return y - xs;
  };
  double last_s = -1;
  auto slope = [&](double s) {
    last_s = s;
    const Vector3d outward = nearest(x0 + s * d);
    const double len = outward.norm();
    return len > 0 ? outward.dot(d) / len : 0.0;
  };
  const double d_len = d.norm();
  const double s_in = nearest_to_origin(u0, du);
  const double s = d_len > 0 ? minimize_on_unit_interval(slope, s_in, d_len) : s_in;
  x = x0 + s * d;
  if (s != last_s) nearest(x);
  return found;
}

// Unit direction from the segment point x to the ellipsoid point y (ellipsoid frame); where they
// coincide, the inward surface normal at y.
Vector3d towards_ellipsoid(const Vector3d& x, const Vector3d& y, const Vector3d& radii) {
  const Vector3d gap = y - x;
  const double len = gap.norm();
  if (len > 1e-12) return gap / len;
  return -y.cwiseQuotient(radii.cwiseProduct(radii)).normalized();
}

}  // namespace

int collide_capsule_ellipsoid(const GeomPose& c, double radius, double half_length, const GeomPose& e,
                              const Vector3d& radii, double margin, ContactPoint* out) {
  // the axis x0 + s d, s in [0, 1], in the ellipsoid frame
  const Vector3d x0 = e.rot.transpose() * (c.pos - half_length * c.rot.col(2) - e.pos);
  const Vector3d d = e.rot.transpose() * (2 * half_length * c.rot.col(2));
  Vector3d x, y, n;
  double dist;
  if (segment_ellipsoid_closest(x0, d, radii, x, y)) {
    dist = (y - x).norm() - radius;
    if (dist >= margin) return 0;
    n = towards_ellipsoid(x, y, radii);
  } else {
    // the axis enters the ellipsoid, a deep overlap (deeper than the capsule radius): the
    // contact at the axis point deepest inside, pushed out through its nearest surface point;
    // the normal (from the capsule into the ellipsoid) is minus the outward one there, as it is
    // for the separated pair, so it does not flip as the axis crosses the surface
    if (!segment_ellipsoid_deepest(x0, d, radii, x, y)) return -1;
    const double depth = (x - y).norm();
    dist = -depth - radius;
    n = depth > 1e-12 ? Vector3d((x - y) / depth) : Vector3d(-y.cwiseQuotient(radii.cwiseProduct(radii)).normalized());
  }
  out->normal = e.rot * n;
  out->dist = dist;
  out->pos = e.pos + e.rot * (0.5 * (x + radius * n + y));
  out->feature = 0;
  return 1;
}

namespace {

// The separated box-ellipsoid pair beside the best face (axis, side): the closest points between
// the ellipsoid and the box edges next to where its extreme point overhangs, accepted only when
// they meet the optimality conditions of the whole box (the direction to the ellipsoid lies in
// the box's normal cone at the edge point), so the answer is exact or deferred (-1).
int box_edge_ellipsoid(const GeomPose& box, const Vector3d& half, const GeomPose& e, const Vector3d& radii, int axis,
                       double side, const Vector3d& support, double margin, ContactPoint* out) {
  // the corner below the overhang, and the candidate edges through it
  Vector3d corner;
  int over = 0;
  for (int j = 0; j < 3; ++j) {
    const bool beyond = j != axis && std::abs(support[j]) > half[j];
    over += beyond;
    corner[j] = (j == axis ? side : support[j] >= 0 ? 1.0 : -1.0) * half[j];
  }
  const Eigen::Matrix3d to_e = e.rot.transpose() * box.rot;
  const Vector3d offset = e.rot.transpose() * (box.pos - e.pos);
  double best = INFINITY;
  Vector3d best_x, best_y, x_box;
  int best_edge = -1;
  for (int k = 0; k < 3; ++k) {  // the edge along axis k through the corner
    // one overhang: only the edge along the axis that does not overhang; two: all three
    if (over == 1 && (k == axis || std::abs(support[k]) > half[k])) continue;
    Vector3d a = corner, b = corner;
    a[k] = -half[k];
    b[k] = half[k];
    Vector3d x, y;
    const Vector3d x0 = to_e * a + offset, d = to_e * (b - a);
    if (!segment_ellipsoid_closest(x0, d, radii, x, y)) return -1;
    const double dist = (y - x).norm();
    if (dist < best) {
      best = dist, best_x = x, best_y = y, best_edge = k;
      // the point on the edge in the box frame from its parameter, not by mapping x back: the
      // rotations of a float state are orthonormal only to ~1e-7, so to_e' is not quite the
      // inverse of to_e, and x_box would leave the box's faces by ~1e-9 m, which the face
      // tests below (to 1e-12) read as the interior
      x_box = a + ((x - x0).dot(d) / d.squaredNorm()) * (b - a);
    }
  }
  if (best_edge < 0) return -1;
  // optimality in the box frame: u = direction to the ellipsoid must lie in the normal cone at x.
  // Only a certified pair is the distance (an edge alone bounds it from above), so the margin
  // test comes after. (u . (b - a) = u_e . d holds whatever to_e, so the edge's own test keeps
  // the segment search's accuracy.)
  const Vector3d u = to_e.transpose() * towards_ellipsoid(best_x, best_y, radii);
  for (int j = 0; j < 3; ++j) {
    const double tol = 1e-9;
    if (std::abs(x_box[j]) >= half[j] - 1e-12) {  // on the face side j: u may not point inwards
      if ((x_box[j] > 0 ? u[j] : -u[j]) < -tol) return -1;
    } else if (std::abs(u[j]) > tol) {  // interior along j: u perpendicular to it
      return -1;
    }
  }
  if (best >= margin) return 0;
  out->normal = box.rot * u;
  out->dist = best;
  out->pos = box.pos + box.rot * (0.5 * (x_box + to_e.transpose() * (best_y - offset)));
  out->feature = 6 + best_edge;
  return 1;
}

}  // namespace

int collide_box_ellipsoid(const GeomPose& box, const Vector3d& half, const GeomPose& e, const Vector3d& radii,
                          double margin, ContactPoint* out) {
  // in the box frame: ellipsoid centre c and M = R S^2 R', whose support point towards -n is
  // c - M n / sqrt(n' M n). Across a face (axis i, side sign(c_i)) the gap between that point
  // and the face plane is phi_i = |c_i| - sqrt(M_ii) - half_i, and every phi_i is a lower bound
  // on the signed distance (a separating-axis value)
  const Vector3d c = box.rot.transpose() * (e.pos - box.pos);
  const Eigen::Matrix3d rot = box.rot.transpose() * e.rot;
  const Eigen::Matrix3d M = rot * radii.cwiseProduct(radii).asDiagonal() * rot.transpose();
  int axis = 0;
  double phi = -INFINITY;
  for (int i = 0; i < 3; ++i) {
    const double gap = std::abs(c[i]) - std::sqrt(M(i, i)) - half[i];
    if (gap > phi) phi = gap, axis = i;
  }
  if (phi >= margin) return 0;
  // the best face is the answer when the support point lies over it: the pair (support point,
  // its foot on the face) realizes the bound. Elsewhere, the edges under the overhang.
  const double side = c[axis] >= 0 ? 1.0 : -1.0;
  const Vector3d support = c - side * M.col(axis) / std::sqrt(M(axis, axis));
  bool over_face = true;
  for (int j = 0; j < 3; ++j) over_face &= j == axis || std::abs(support[j]) <= half[j];
  if (!over_face) return box_edge_ellipsoid(box, half, e, radii, axis, side, support, margin, out);
  Vector3d foot = support;
  foot[axis] = side * half[axis];
  Vector3d n = Vector3d::Zero();
  n[axis] = side;
  out->normal = box.rot * n;
  out->dist = phi;
  out->pos = box.pos + box.rot * (0.5 * (support + foot));
  out->feature = 2 * axis + (side > 0);
  return 1;
}

int collide_fcl(const fcl::CollisionGeometryd& a, const GeomPose& pa, const fcl::CollisionGeometryd& b,
                const GeomPose& pb, double margin, ContactPoint* out) {
  fcl::Transform3d ta = fcl::Transform3d::Identity(), tb = fcl::Transform3d::Identity();
  ta.linear() = pa.rot;
  ta.translation() = pa.pos;
  tb.linear() = pb.rot;
  tb.translation() = pb.pos;
  // separated: one speculative point from the nearest points
  fcl::DistanceRequestd dreq(true);
  fcl::DistanceResultd dres;
  const double dist = fcl::distance(&a, ta, &b, tb, dreq, dres);
  if (dist > 0) {
    if (dist >= margin) return 0;
    const Vector3d d = dres.nearest_points[1] - dres.nearest_points[0];
    if (!(d.norm() > 0)) return 0;
    out->normal = d / d.norm();
    out->dist = dist;
    out->pos = 0.5 * (dres.nearest_points[0] + dres.nearest_points[1]);
    out->feature = 0;
    return 1;
  }
  // overlapping: penetration points from FCL (normal from the first object to the second)
  fcl::CollisionRequestd creq(kMaxPairPoints, true);
  fcl::CollisionResultd cres;
  fcl::collide(&a, ta, &b, tb, creq, cres);
  const int n = std::min<int>(static_cast<int>(cres.numContacts()), kMaxPairPoints);
  for (int i = 0; i < n; ++i) {
    const fcl::Contactd& c = cres.getContact(i);
    out[i].normal = c.normal.normalized();
    out[i].dist = -c.penetration_depth;
    out[i].pos = c.pos;
    out[i].feature = i;
  }
  return n;
}

int collide_pair(const Model& m, const ContactModel& cm, const GeomPair& pair, const GeomPose& pa,
                 const GeomPose& pb, double margin, ContactPoint* out) {
  const Vec3d &size_a = m.geom_size[pair.geom[0]], &size_b = m.geom_size[pair.geom[1]];
  const Vector3d sa(size_a[0], size_a[1], size_a[2]), sb(size_b[0], size_b[1], size_b[2]);
  switch (pair.kind) {
    case PairKind::kPlaneSphere: return collide_plane_sphere(pa, pb, sb[0], margin, out);
    case PairKind::kPlaneCapsule: return collide_plane_capsule(pa, pb, sb[0], sb[1], margin, out);
    case PairKind::kPlaneBox: return collide_plane_box(pa, pb, sb, margin, out);
    case PairKind::kPlaneEllipsoid: return collide_plane_ellipsoid(pa, pb, sb, margin, out);
    case PairKind::kPlaneMesh: {
      const std::vector<Vec3d>& v = m.meshes[m.geom_mesh[pair.geom[1]]].vertices;
      return collide_plane_vertices(pa, pb, v.data(), static_cast<int>(v.size()), margin, out);
    }
    case PairKind::kSphereSphere: return collide_sphere_sphere(pa, sa[0], pb, sb[0], margin, out);
    case PairKind::kSphereCapsule: return collide_sphere_capsule(pa, sa[0], pb, sb[0], sb[1], margin, out);
    case PairKind::kSphereBox: return collide_sphere_box(pa, sa[0], pb, sb, margin, out);
    case PairKind::kCapsuleCapsule: return collide_capsule_capsule(pa, sa[0], sa[1], pb, sb[0], sb[1], margin, out);
    case PairKind::kCapsuleBox: return collide_capsule_box(pa, sa[0], sa[1], pb, sb, margin, out);
    case PairKind::kSphereEllipsoid:
    case PairKind::kCapsuleEllipsoid: {
      const double half_length = pair.kind == PairKind::kCapsuleEllipsoid ? sa[1] : 0.0;
      const int n = collide_capsule_ellipsoid(pa, sa[0], half_length, pb, sb, margin, out);
      if (n >= 0) return n;
      // the axis inside the ellipsoid at a point with no unique nearest surface point: the
      // general path
      return collide_fcl(*cm.geom_shape[pair.geom[0]], pa, *cm.geom_shape[pair.geom[1]], pb, margin, out);
    }
    case PairKind::kBoxEllipsoid: {
      const int n = collide_box_ellipsoid(pa, sa, pb, sb, margin, out);
      if (n >= 0) return n;
      // an overlap over an edge or corner, or an uncertified pair: the general path
      return collide_fcl(*cm.geom_shape[pair.geom[0]], pa, *cm.geom_shape[pair.geom[1]], pb, margin, out);
    }
    case PairKind::kBoxBox: {
      const int n = collide_box_box(pa, sa, pb, sb, margin, out);
      if (n >= 0) return n;
      // edge-edge: one point from the general path
      return collide_fcl(*cm.geom_shape[pair.geom[0]], pa, *cm.geom_shape[pair.geom[1]], pb, margin, out);
    }
    case PairKind::kFcl:
      return collide_fcl(*cm.geom_shape[pair.geom[0]], pa, *cm.geom_shape[pair.geom[1]], pb, margin, out);
  }
  return 0;
}

}  // namespace safehands
