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

// Geom poses and speed bounds of one env; false if the state is not finite.
template <class T>
bool geom_poses(const Model& m, const ContactModel& cm, const Data<T>& d, int blk, int lane,
                ConstraintWorkspace& ws) {
  const T* xpos = d.xpos.block(blk);
  const T* xmat = d.xmat.block(blk);
  const T* cvel = d.cvel.block(blk);
  const double gravity_step = m.opt.timestep * std::sqrt(m.opt.gravity[0] * m.opt.gravity[0] +
                                                         m.opt.gravity[1] * m.opt.gravity[1] +
                                                         m.opt.gravity[2] * m.opt.gravity[2]);
  for (int g = 0; g < m.ngeom; ++g) {
    const GeomSpec& gs = m.geoms[g];
    const int b = gs.body;
    Vector3d p;
    Eigen::Matrix3d R;
    for (int i = 0; i < 3; ++i) p[i] = double(lane_get(xpos[3 * b + i], lane));
    for (int i = 0; i < 9; ++i) R(i / 3, i % 3) = double(lane_get(xmat[9 * b + i], lane));
    GeomPose& pose = ws.geom_pose[g];
    pose.pos = p + R * Vector3d(gs.pos[0], gs.pos[1], gs.pos[2]);
    pose.rot = R * cm.geom_local_rot[g];
    if (!pose.pos.allFinite() || !pose.rot.allFinite()) return false;
    if (cm.geom_static[g]) {
      ws.geom_speed[g] = 0;
      continue;
    }
    Vector3d w, v;
    for (int i = 0; i < 3; ++i) w[i] = double(lane_get(cvel[6 * b + i], lane));
    for (int i = 0; i < 3; ++i) v[i] = double(lane_get(cvel[6 * b + 3 + i], lane));
    const double rb = std::isfinite(cm.geom_rbound[g]) ? cm.geom_rbound[g] : 0.0;
    ws.geom_speed[g] = (v + w.cross(pose.pos)).norm() + w.norm() * rb + (m.body_gravity[b] ? gravity_step : 0.0);
    if (!std::isfinite(ws.geom_speed[g])) return false;
  }
  return true;
}

// Bounding-sphere test: can the pair be closer than margin?
bool may_touch(const Model& m, const ContactModel& cm, const GeomPair& pair, const ConstraintWorkspace& ws,
               double margin) {
  const int a = pair.geom[0], b = pair.geom[1];
  const GeomPose &pa = ws.geom_pose[a], &pb = ws.geom_pose[b];
  if (m.geoms[a].type == GeomType::kPlane)
    return pa.rot.col(2).dot(pb.pos - pa.pos) - cm.geom_rbound[b] < margin;
  if ((pb.pos - pa.pos).norm() - cm.geom_rbound[a] - cm.geom_rbound[b] >= margin) return false;
  // a sphere or capsule near an ellipsoid (the egg among the fingers): a tighter bound spares
  // most calls to GJK
  const GeomSpec &ga = m.geoms[a], &gb = m.geoms[b];  // ordered by type: the ellipsoid is b
  if (gb.type == GeomType::kEllipsoid && (ga.type == GeomType::kSphere || ga.type == GeomType::kCapsule)) {
    const double half = ga.type == GeomType::kCapsule ? ga.size[1] : 0.0;
    return ellipsoid_capsule_distance_bound(pb, Vector3d(gb.size[0], gb.size[1], gb.size[2]), pa, ga.size[0], half) <
           margin;
  }
  return true;
}

}  // namespace

template <class T>
void collide(const Model& m, const ContactModel& cm, const Data<T>& d, ContactData& c, ConstraintWorkspace& ws,
             int blk) {
  constexpr int W = lane_width_v<T>;
  for (int lane = 0; lane < W; ++lane) {
    const int env = blk * W + lane;
    if (env >= c.nenv) break;
    Contact* out = c.begin_contacts(env);
    c.dropped[env] = 0;
    if (!geom_poses(m, cm, d, blk, lane, ws)) {
      c.fault[env] = 1;
      continue;
    }
    // narrow phase of every pair that survives culling
    int npoint = 0;
    for (int p = 0; p < static_cast<int>(cm.pairs.size()); ++p) {
      const GeomPair& pair = cm.pairs[p];
      const double margin = pair_margin(m, ws.geom_speed[pair.geom[0]], ws.geom_speed[pair.geom[1]]);
      if (!may_touch(m, cm, pair, ws, margin)) continue;
      const int n = collide_pair(m, cm, pair, ws.geom_pose[pair.geom[0]], ws.geom_pose[pair.geom[1]], margin,
                                 ws.points.data() + npoint);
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
        con.body[s] = m.geoms[pair.geom[s]].body;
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
