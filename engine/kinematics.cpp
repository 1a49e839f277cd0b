#include "engine/algorithms.hpp"
#include "engine/body_inertia.hpp"
#include "engine/prefetch.hpp"
#include "engine/spatial.hpp"

namespace safehands {

namespace {

// Rotation by angle (given as sin, cos) about a unit axis a (Rodrigues: c I + s [a]x + (1-c) a a^T).
template <class T>
Mat3<T> axis_rotation(const Vec3<T>& a, T s, T c) {
  const T one_c = T(1) - c;
  Mat3<T> R;
  R.m[0] = c + one_c * a.x * a.x;       R.m[1] = one_c * a.x * a.y - s * a.z; R.m[2] = one_c * a.x * a.z + s * a.y;
  R.m[3] = one_c * a.y * a.x + s * a.z; R.m[4] = c + one_c * a.y * a.y;       R.m[5] = one_c * a.y * a.z - s * a.x;
  R.m[6] = one_c * a.z * a.x - s * a.y; R.m[7] = one_c * a.z * a.y + s * a.x; R.m[8] = c + one_c * a.z * a.z;
  return R;
}

template <class T>
Mat3<T> quat_matrix(T w, T x, T y, T z) {
  const T two(2);
  Mat3<T> R;
  R.m[0] = T(1) - two * (y * y + z * z); R.m[1] = two * (x * y - w * z); R.m[2] = two * (x * z + w * y);
  R.m[3] = two * (x * y + w * z); R.m[4] = T(1) - two * (x * x + z * z); R.m[5] = two * (y * z - w * x);
  R.m[6] = two * (x * z - w * y); R.m[7] = two * (y * z + w * x); R.m[8] = T(1) - two * (x * x + y * y);
  return R;
}

}  // namespace

template <class T>
void forward_kinematics(const Model& m, Data<T>& d, int blk) {
  const T* qpos = d.qpos.block(blk);
  const T* qvel = d.qvel.block(blk);
  T* xpos = d.xpos.block(blk);
  T* xmat = d.xmat.block(blk);
  T* xipos = d.scratch(d.xipos);
  T* cinert = d.scratch(d.cinert);
  T* cvel = d.cvel.block(blk);
  T* cdof = d.scratch(d.cdof);
  T* sincos = d.scratch(d.jnt_sincos);
  const T zero(0), one(1);

  // The hinges' sines and cosines first: they are independent of each other, while inside the
  // body loop each polynomial is a serial chain the loop waits on.
  for (int j = 0; j < m.njnt; ++j)
    if (m.jnt_type[j] == JointType::kRevolute || m.jnt_type[j] == JointType::kContinuous)
      lane_sincos(qpos[m.jnt_qposadr[j]], sincos[2 * j], sincos[2 * j + 1]);

  // world body: identity pose, at rest, no inertia
  store3(xpos, Vec3<T>{zero, zero, zero});
  store_mat3(xmat, Mat3<T>{{one, zero, zero, zero, one, zero, zero, zero, one}});
  store3(xipos, Vec3<T>{zero, zero, zero});
  for (int i = 0; i < 10; ++i) cinert[i] = zero;
  for (int i = 0; i < 6; ++i) cvel[i] = zero;

  for (int b = 1; b < m.nbody; ++b) {
    if (const int a = b + kPrefetchAhead; a < m.nbody) {
      if (const int j = m.body_jnt[a]; j >= 0)
        prefetch_read(qpos + m.jnt_qposadr[j], m.jnt_type[j] == JointType::kFree ? 7 : 1);
      prefetch_read(qvel + m.body_dofadr[a], m.body_dofnum[a]);
      prefetch_write(xpos + 3 * a, 3);
      prefetch_write(xmat + 9 * a, 9);
      prefetch_write(cvel + 6 * a, 6);
    }
    const int p = m.body_parent[b];
    const Mat3<T> R_WP = load_mat3(xmat + 9 * p);
    const Vec3<T> p_WP = load3(xpos + 3 * p);
    // joint frame in world: X_WJ = X_WP X_PJ
    Mat3<T> R_WB = R_WP * broadcast_mat3<T>(m.body_rot[b]);
    Vec3<T> p_WB = p_WP + R_WP * broadcast3<T>(m.body_pos[b]);
    Motion<T> V = motion_from(cvel + 6 * p);
    const int jid = m.body_jnt[b];
    const int dof = m.body_dofadr[b];

    // joint motion: pose of the child frame, motion subspace, velocity (RBDA Table 4.1)
    if (jid >= 0) {
      const int qa = m.jnt_qposadr[jid];
      switch (m.jnt_type[jid]) {
        case JointType::kRevolute:
        case JointType::kContinuous: {
          const Vec3<T> axis = broadcast3<T>(m.jnt_axis[jid]);
          const Vec3<T> a_W = R_WB * axis;
          R_WB = R_WB * axis_rotation(axis, sincos[2 * jid], sincos[2 * jid + 1]);
          to_array(Motion<T>{a_W, cross(p_WB, a_W)}, cdof + 6 * dof);
          break;
        }
        case JointType::kPrismatic: {
          const Vec3<T> a_W = R_WB * broadcast3<T>(m.jnt_axis[jid]);
          p_WB = p_WB + qpos[qa] * a_W;
          to_array(Motion<T>{{zero, zero, zero}, a_W}, cdof + 6 * dof);
          break;
        }
        case JointType::kFree: {
          p_WB = load3(qpos + qa);
          // normalize a copy: user-set states need not hold unit quaternions
          const T qw = qpos[qa + 3], qx = qpos[qa + 4], qy = qpos[qa + 5], qz = qpos[qa + 6];
          const T inv_norm = one / lane_sqrt(qw * qw + qx * qx + qy * qy + qz * qz);
          R_WB = quat_matrix(qw * inv_norm, qx * inv_norm, qy * inv_norm, qz * inv_norm);
          // linear DoFs along world axes, angular DoFs about body axes through the origin
          for (int k = 0; k < 3; ++k) {
            Vec3<T> e{zero, zero, zero};
            (k == 0 ? e.x : k == 1 ? e.y : e.z) = one;
            to_array(Motion<T>{{zero, zero, zero}, e}, cdof + 6 * (dof + k));
            const Vec3<T> a_W = R_WB.col(k);
            to_array(Motion<T>{a_W, cross(p_WB, a_W)}, cdof + 6 * (dof + 3 + k));
          }
          break;
        }
        case JointType::kFixed:
          break;
      }
      for (int k = 0; k < m.body_dofnum[b]; ++k)
        V = V + qvel[dof + k] * motion_from(cdof + 6 * (dof + k));
    }
    store_mat3(xmat + 9 * b, R_WB);
    store3(xpos + 3 * b, p_WB);
    to_array(V, cvel + 6 * b);

    const Vec3<T> com_W = body_com_world(m, b, R_WB, p_WB);
    store3(xipos + 3 * b, com_W);
    store_inertia(cinert + 10 * b, body_world_inertia(m, b, R_WB, com_W));
  }
}

#define SAFEHANDS_INSTANTIATE(T) template void forward_kinematics(const Model&, Data<T>&, int);
SAFEHANDS_FOR_EACH_LANE_TYPE(SAFEHANDS_INSTANTIATE)
#undef SAFEHANDS_INSTANTIATE

}  // namespace safehands
