#include "collision/collide.hpp"

#include <algorithm>
#include <cmath>

namespace safehands {

using Eigen::Vector3d;

double pair_margin(const Model& m, double sa, double sb) {
  const ContactOptions& o = m.opt.contact;
  return std::clamp(m.opt.timestep * (sa + sb), o.margin_min, o.margin_max);
}

namespace {

// Geom poses and speed bounds of every env of a block, computed for all lanes at once in the lane
// type, then stored per lane in double (ws.geom_pose, ws.geom_speed); bad[lane] is set where the
// state is not finite.
template <class T>
void block_geom_poses(const Model& m, const ContactModel& cm, const Data<T>& d, int blk, ConstraintWorkspace& ws,
                      bool* bad) {
  constexpr int W = lane_width_v<T>;
  const T* xpos = d.xpos.block(blk);
  const T* xmat = d.xmat.block(blk);
  const T* cvel = d.cvel.block(blk);
  const double gravity_step = m.opt.timestep * std::sqrt(m.opt.gravity[0] * m.opt.gravity[0] +
                                                         m.opt.gravity[1] * m.opt.gravity[1] +
                                                         m.opt.gravity[2] * m.opt.gravity[2]);
  for (int lane = 0; lane < W; ++lane) bad[lane] = false;
  for (int g = 0; g < m.ngeom; ++g) {
    const int b = m.geom_body[g];
    const Vec3d& gpos = m.geom_pos[g];
    const T* R = xmat + 9 * b;  // row-major body rotation
    const Eigen::Matrix3d& local = cm.geom_local_rot[g];
    T p[3], rot[9];
    for (int i = 0; i < 3; ++i)
      p[i] = xpos[3 * b + i] + R[3 * i] * T(gpos[0]) + R[3 * i + 1] * T(gpos[1]) + R[3 * i + 2] * T(gpos[2]);
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 3; ++k)
        rot[3 * i + k] = R[3 * i] * T(local(0, k)) + R[3 * i + 1] * T(local(1, k)) + R[3 * i + 2] * T(local(2, k));
    T speed = T(0);
    if (!cm.geom_static[g]) {
      const T* w = cvel + 6 * b;
      const T* v = w + 3;
      // velocity of the geom origin (cvel is the spatial velocity at the world origin), plus the
      // rotation's share at the bounding radius, plus one step of gravity
      const T u0 = v[0] + w[1] * p[2] - w[2] * p[1];
      const T u1 = v[1] + w[2] * p[0] - w[0] * p[2];
      const T u2 = v[2] + w[0] * p[1] - w[1] * p[0];
      const double rb = std::isfinite(cm.geom_rbound[g]) ? cm.geom_rbound[g] : 0.0;
      speed = lane_sqrt(u0 * u0 + u1 * u1 + u2 * u2) + lane_sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]) * T(rb) +
              T(m.body_gravity[b] ? gravity_step : 0.0);
    }
    for (int lane = 0; lane < W; ++lane) {
      GeomPose& pose = ws.geom_pose[static_cast<size_t>(lane) * m.ngeom + g];
      for (int i = 0; i < 3; ++i) pose.pos[i] = double(lane_get(p[i], lane));
      for (int i = 0; i < 9; ++i) pose.rot(i / 3, i % 3) = double(lane_get(rot[i], lane));
      const double sp = double(lane_get(speed, lane));
      ws.geom_speed[static_cast<size_t>(lane) * m.ngeom + g] = sp;
      // NaN or inf anywhere in the pose or the velocity makes the sum non-finite
      bad[lane] |= !std::isfinite(sp + pose.pos.sum() + pose.rot.sum());
    }
  }
}

// Bounding-sphere test: can the pair be closer than margin?
bool may_touch(const Model& m, const ContactModel& cm, const GeomPair& pair, const GeomPose* pose, double margin) {
  const int a = pair.geom[0], b = pair.geom[1];
  const GeomPose &pa = pose[a], &pb = pose[b];
  if (m.geom_type[a] == GeomType::kPlane)
    return pa.rot.col(2).dot(pb.pos - pa.pos) - cm.geom_rbound[b] < margin;
  const double reach = cm.geom_rbound[a] + cm.geom_rbound[b] + margin;
  if ((pb.pos - pa.pos).squaredNorm() >= reach * reach) return false;
  // a sphere or capsule near an ellipsoid (the egg among the fingers): a tighter bound spares
  // most of the iterative narrow-phase solves
  // ordered by type: the ellipsoid is b
  const GeomType ta = m.geom_type[a], tb = m.geom_type[b];
  if (tb == GeomType::kEllipsoid && (ta == GeomType::kSphere || ta == GeomType::kCapsule)) {
    const Vec3d &sa = m.geom_size[a], &sb = m.geom_size[b];
    const double half = ta == GeomType::kCapsule ? sa[1] : 0.0;
    return ellipsoid_capsule_distance_bound(pb, Vector3d(sb[0], sb[1], sb[2]), pa, sa[0], half) < margin;
  }
  return true;
}

}  // namespace

template <class T>
void collide(const Model& m, const ContactModel& cm, const Data<T>& d, ContactData& c, ConstraintWorkspace& ws,
             int blk) {
  constexpr int W = lane_width_v<T>;
  bool bad[W];
  block_geom_poses(m, cm, d, blk, ws, bad);
  for (int lane = 0; lane < W; ++lane) {
    const int env = blk * W + lane;
    if (env >= c.nenv) break;
    Contact* out = c.begin_contacts(env);
    c.dropped[env] = 0;
    if (bad[lane]) {
      c.fault[env] = 1;
      continue;
    }
    const GeomPose* pose = ws.geom_pose.data() + static_cast<size_t>(lane) * m.ngeom;
    const double* speed = ws.geom_speed.data() + static_cast<size_t>(lane) * m.ngeom;
    // narrow phase of every pair that survives culling
    int npoint = 0;
    for (int p = 0; p < static_cast<int>(cm.pairs.size()); ++p) {
      const GeomPair& pair = cm.pairs[p];
      const double margin = pair_margin(m, speed[pair.geom[0]], speed[pair.geom[1]]);
      if (!may_touch(m, cm, pair, pose, margin)) continue;
      const int n = collide_pair(m, cm, pair, pose[pair.geom[0]], pose[pair.geom[1]], margin, ws.points.data() + npoint);
      for (int k = 0; k < n; ++k) ws.point_pair[npoint + k] = p;
      npoint += n;
    }
    // over capacity: keep the deepest points (ties by pair order), still listed in pair order
    if (npoint > c.capacity) {
      c.dropped[env] = npoint - c.capacity;
      // the capacity-th smallest distance is the cut; ties are kept in pair order
      double* dist = ws.depth_scratch.data();
      for (int i = 0; i < npoint; ++i) dist[i] = ws.points[i].dist;
      std::nth_element(dist, dist + (c.capacity - 1), dist + npoint);
      const double cutoff = dist[c.capacity - 1];
      int ties_left = c.capacity;
      for (int i = 0; i < npoint; ++i) ties_left -= ws.points[i].dist < cutoff;
      int kept = 0;
      for (int i = 0; i < npoint; ++i) {
        if (ws.points[i].dist < cutoff || (ws.points[i].dist == cutoff && ties_left-- > 0)) {
          ws.points[kept] = ws.points[i];
          ws.point_pair[kept] = ws.point_pair[i];
          ++kept;
        }
      }
      npoint = kept;
    }
    for (int i = 0; i < npoint; ++i) {
      const ContactPoint& pt = ws.points[i];
      const GeomPair& pair = cm.pairs[ws.point_pair[i]];
      Contact& con = out[i];
      con.pair = ws.point_pair[i];
      con.feature = pt.feature;
      for (int s = 0; s < 2; ++s) {
        con.geom[s] = pair.geom[s];
        con.body[s] = m.geom_body[pair.geom[s]];
        con.tag[s] = cm.geom_tag[pair.geom[s]];
      }
      con.pos = pt.pos;
      const Vector3d t1 = contact_tangent(pt.normal);
      con.frame.col(0) = pt.normal;
      con.frame.col(1) = t1;
      con.frame.col(2) = pt.normal.cross(t1);
      con.dist = pt.dist;
      con.friction = pair.friction;
      con.impulse.setZero();
    }
    c.set_ncontact(env, npoint);
  }
}

#define SAFEHANDS_INSTANTIATE(T) \
  template void collide(const Model&, const ContactModel&, const Data<T>&, ContactData&, ConstraintWorkspace&, int);
SAFEHANDS_FOR_EACH_LANE_TYPE(SAFEHANDS_INSTANTIATE)
#undef SAFEHANDS_INSTANTIATE

}  // namespace safehands
