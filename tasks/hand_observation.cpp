#include "tasks/hand_observation.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "robots/shadow_hand.hpp"

namespace safehands {

namespace sh = shadow_hand;

BodyPose body_pose(const Data<PackF>& d, int env, int body) {
  BodyPose p;
  for (int i = 0; i < 3; ++i) p.pos[i] = d.xpos.get(env, 3 * body + i);
  for (int i = 0; i < 9; ++i) p.rot[i] = d.xmat.get(env, 9 * body + i);
  // rotation matrix to quaternion (Eigen), with w >= 0: one sign for a rotation
  Eigen::Quaterniond q(Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(p.rot));
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  p.quat_xyzw[0] = q.x(), p.quat_xyzw[1] = q.y(), p.quat_xyzw[2] = q.z(), p.quat_xyzw[3] = q.w();
  return p;
}

void body_velocity(const Data<PackF>& d, int env, int body, double lin[3], double ang[3]) {
  double v0[3], p[3];
  for (int i = 0; i < 3; ++i) {
    ang[i] = d.cvel.get(env, 6 * body + i);
    v0[i] = d.cvel.get(env, 6 * body + 3 + i);
    p[i] = d.xpos.get(env, 3 * body + i);
  }
  // cvel is the spatial velocity at the world origin: v(p) = v0 + w x p
  lin[0] = v0[0] + ang[1] * p[2] - ang[2] * p[1];
  lin[1] = v0[1] + ang[2] * p[0] - ang[0] * p[2];
  lin[2] = v0[2] + ang[0] * p[1] - ang[1] * p[0];
}

void observe_hand(const Scene& s, const Data<PackF>& d, const ContactData& c, int env, int hand, float* out) {
  const Model& m = s.model;
  const int dof0 = s.hand_first_joint_dof[hand];
  int k = 0;
  // joint positions scaled by the limits; a locked joint (zero range) reads 0, never NaN
  for (int j = 0; j < sh::kDofs; ++j) {
    const int jnt = m.dof_jnt[dof0 + j];
    const double lo = m.jnt_range[jnt][0], hi = m.jnt_range[jnt][1];
    const double q = d.qpos.get(env, m.jnt_qposadr[jnt]);
    out[k++] = hi > lo ? static_cast<float>((2 * q - hi - lo) / (hi - lo)) : 0.0f;
  }
  for (int j = 0; j < sh::kDofs; ++j) out[k++] = static_cast<float>(0.2 * d.qvel.get(env, dof0 + j));
  // joint forces: the drive law at the current state (unactuated joints carry none)
  float* force = out + k;
  for (int j = 0; j < sh::kDofs; ++j) force[j] = 0;
  for (int u = 0; u < sh::kActuators; ++u) {
    const int a = s.hand_first_actuator[hand] + u, dof = m.actuator_dof[a];
    const double q = d.qpos.get(env, m.jnt_qposadr[m.actuator_jnt[a]]), v = d.qvel.get(env, dof);
    const double e = m.actuator_effort_limit[a];
    const double tau = std::clamp(m.actuator_kp[a] * (d.ctrl.get(env, a) - q) - m.actuator_kd[a] * v, -e, e);
    force[dof - dof0] = static_cast<float>(10 * tau);
  }
  k += sh::kDofs;
  // fingertip states
  for (int f = 0; f < 5; ++f) {
    const int body = s.hand_mount_body[hand] + sh::kFingertipBodies[f];
    const BodyPose p = body_pose(d, env, body);
    double lin[3], ang[3];
    body_velocity(d, env, body, lin, ang);
    for (double x : p.pos) out[k++] = static_cast<float>(x);
    for (double x : p.quat_xyzw) out[k++] = static_cast<float>(x);
    for (double x : lin) out[k++] = static_cast<float>(x);
    for (double x : ang) out[k++] = static_cast<float>(x);
  }
  // fingertip wrenches from the contacts on the distal bodies, about the body origin, body frame
  const double dt = m.opt.timestep;
  for (int f = 0; f < 5; ++f) {
    const int body = s.hand_mount_body[hand] + sh::kFingertipBodies[f];
    const BodyPose p = body_pose(d, env, body);
    double F[3] = {0, 0, 0}, T[3] = {0, 0, 0};
    for (const Contact& con : c.contacts(env)) {
      const double sign = con.body[1] == body ? 1.0 : con.body[0] == body ? -1.0 : 0.0;
      if (sign == 0) continue;
      const Eigen::Vector3d fw = sign * con.force(dt);
      const double r[3] = {con.pos[0] - p.pos[0], con.pos[1] - p.pos[1], con.pos[2] - p.pos[2]};
      F[0] += fw[0], F[1] += fw[1], F[2] += fw[2];
      T[0] += r[1] * fw[2] - r[2] * fw[1];
      T[1] += r[2] * fw[0] - r[0] * fw[2];
      T[2] += r[0] * fw[1] - r[1] * fw[0];
    }
    const double* R = p.rot;  // world -> body: R^T
    for (int i = 0; i < 3; ++i) out[k++] = static_cast<float>(10 * (R[i] * F[0] + R[3 + i] * F[1] + R[6 + i] * F[2]));
    for (int i = 0; i < 3; ++i) out[k++] = static_cast<float>(10 * (R[i] * T[0] + R[3 + i] * T[1] + R[6 + i] * T[2]));
  }
}

}  // namespace safehands
