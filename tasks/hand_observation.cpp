#include "tasks/hand_observation.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "constraint/constraint_solver.hpp"
#include "engine/body_inertia.hpp"
#include "robots/shadow_hand.hpp"

namespace safehands {

namespace sh = shadow_hand;

namespace {
// per-thread scratch of the DoF forces of one env (observations run on the engine's threads)
std::vector<double>& dof_force_scratch() {
  thread_local std::vector<double> qfrc;
  return qfrc;
}
}  // namespace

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

void body_momentum(const Model& m, const Data<PackF>& d, int env, int body, double h[6]) {
  Mat3<double> R;
  for (int i = 0; i < 9; ++i) R.m[i] = d.xmat.get(env, 9 * body + i);
  const Vec3<double> p{d.xpos.get(env, 3 * body), d.xpos.get(env, 3 * body + 1), d.xpos.get(env, 3 * body + 2)};
  const Inertia<double> I = body_world_inertia(m, body, R, body_com_world(m, body, R, p));
  double v[6];
  for (int i = 0; i < 6; ++i) v[i] = d.cvel.get(env, 6 * body + i);
  const Force<double> f = I * motion_from(v);
  const double out[6] = {f.n.x, f.n.y, f.n.z, f.f.x, f.f.y, f.f.z};
  std::copy_n(out, 6, h);
}

void observe_hand(const Scene& s, const Data<PackF>& d, const ContactModel& cm, const ContactData& c,
                  const double* fingertip_momentum_before, int env, int hand, float* out) {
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
  // DoF forces: drive torques as applied, plus the joint rows' forces (limits, J0-J1 bands)
  std::vector<double>& qfrc = dof_force_scratch();
  qfrc.assign(m.nv, 0.0);
  for (int u = 0; u < sh::kActuators; ++u) {
    const int a = s.hand_first_actuator[hand] + u;
    qfrc[m.actuator_dof[a]] += d.actuator_force.get(env, a);
  }
  add_joint_row_forces(m, cm, c, env, qfrc.data());
  for (int j = 0; j < sh::kDofs; ++j) out[k++] = static_cast<float>(10 * qfrc[dof0 + j]);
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
  // fingertip sensors: the net wrench, (h - h_before) / dt, about the body origin, body frame
  const double dt = m.opt.timestep;
  for (int f = 0; f < 5; ++f) {
    const int body = s.hand_mount_body[hand] + sh::kFingertipBodies[f];
    const BodyPose p = body_pose(d, env, body);
    double h[6];
    body_momentum(m, d, env, body, h);
    double T[3], F[3];
    for (int i = 0; i < 3; ++i) {
      T[i] = (h[i] - fingertip_momentum_before[6 * f + i]) / dt;
      F[i] = (h[3 + i] - fingertip_momentum_before[6 * f + 3 + i]) / dt;
    }
    // torque about the body origin p: T_O - p x F
    const double Tp[3] = {T[0] - (p.pos[1] * F[2] - p.pos[2] * F[1]), T[1] - (p.pos[2] * F[0] - p.pos[0] * F[2]),
                          T[2] - (p.pos[0] * F[1] - p.pos[1] * F[0])};
    const double* R = p.rot;  // world -> body: R^T
    for (int i = 0; i < 3; ++i) out[k++] = static_cast<float>(10 * (R[i] * F[0] + R[3 + i] * F[1] + R[6 + i] * F[2]));
    for (int i = 0; i < 3; ++i) out[k++] = static_cast<float>(10 * (R[i] * Tp[0] + R[3 + i] * Tp[1] + R[6 + i] * Tp[2]));
  }
}

}  // namespace safehands
