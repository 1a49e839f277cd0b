// Link damping follows PhysX's law (engine/external_force.hpp): a lone body's velocity obeys
// v+ = (1 - c dt)(v + dt a_ext) with c capped at 1/dt, and a body pushed against a wall presses
// it with (1 - c dt) of the applied force, not all of it.
#include <gtest/gtest.h>

#include <cmath>

#include "support/contact_scenes.hpp"

namespace safehands::testing {
namespace {

constexpr double kDt = 1.0 / 120;

Model damped_sphere(double c_lin, double c_ang, bool gravity) {
  ModelBuilder b;
  b.options().timestep = kDt;
  BodySpec s;
  s.name = "ball";
  s.pos = {0, 0, 1};
  s.joint.name = "ball_free";
  s.joint.type = JointType::kFree;
  s.mass = 2.0;
  s.inertia = {0.01, 0.01, 0.01, 0, 0, 0};  // a sphere: no gyroscopic torque
  s.gravity = gravity;
  s.linear_damping = c_lin;
  s.angular_damping = c_ang;
  b.add_body(s);
  return b.compile();
}

TEST(LinkDamping, LoneBodyFollowsThePhysXLawStepByStep) {
  const double c_lin = 100, c_ang = 30, m = 2.0, I = 0.01;
  const Model model = damped_sphere(c_lin, c_ang, true);
  Sim<double> sim(model);
  const double F[3] = {833.0, -10.0, 5.0}, tau[3] = {0.2, 0.0, -0.1};
  for (int k = 0; k < 3; ++k) {
    sim.data.xfrc_applied.set(0, 6 + k, F[k]);
    sim.data.xfrc_applied.set(0, 6 + 3 + k, tau[k]);
  }
  sim.data.qvel.set(0, 0, 0.3);
  sim.data.qvel.set(0, 5, 2.0);  // spinning about z (body frame = world frame at the start)
  double v[3] = {0.3, 0, 0}, w[3] = {0, 0, 2.0};
  const double g[3] = {0, 0, -9.81};
  for (int step = 0; step < 60; ++step) {
    // the closed form, gravity and the applied force scaled alike
    for (int k = 0; k < 3; ++k) {
      v[k] = (1 - c_lin * kDt) * (v[k] + kDt * (F[k] / m + g[k]));
      w[k] = (1 - c_ang * kDt) * (w[k] + kDt * tau[k] / I);
    }
    sim.step();
    // qvel: world linear velocity of the origin (= COM here), body-frame angular velocity; the
    // torque is constant in the world and the body turns, so compare |w| and the linear part
    for (int k = 0; k < 3; ++k) ASSERT_NEAR(sim.v(k), v[k], 1e-9 * (1 + std::abs(v[k]))) << "step " << step;
    const double w_norm = std::hypot(sim.v(3), sim.v(4), sim.v(5));
    ASSERT_NEAR(w_norm, std::hypot(w[0], w[1], w[2]), 1e-9) << "step " << step;
  }
  // terminal speed along x: v = (1 - c dt) a / c
  const double terminal = (1 - c_lin * kDt) * (F[0] / m) / c_lin;
  EXPECT_NEAR(sim.v(0), terminal, 1e-6);
  std::printf("terminal speed %.4f m/s (PhysX law %.4f; v /= 1 + c dt would give %.4f)\n", sim.v(0), terminal,
              F[0] / m / c_lin);
}

TEST(LinkDamping, CoefficientIsCappedAtOneOverDt) {
  const Model model = damped_sphere(1e4, 1e4, false);
  Sim<double> sim(model);
  sim.data.qvel.set(0, 1, 5.0);
  sim.data.qvel.set(0, 4, 3.0);
  sim.data.xfrc_applied.set(0, 6, 100.0);
  sim.step();
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(sim.v(i), 0.0, 1e-12) << "(1 - c dt) = 0 at the cap, never negative";
}

// A box in zero gravity pushed against a wall (the ground plane turned to face +x) by a constant
// force F, with the floating hands' damping c = 100: at rest the wall carries (1 - c dt) F.
TEST(LinkDamping, BlockedBodyPressesWithTheScaledForce) {
  const double c = 100, F = 833.0;
  ModelBuilder b;
  b.options().timestep = kDt;
  add_ground(b, -M_PI / 2);  // normal (-1, 0, 0): a wall at x = 0, solid on the +x side
  const int box = add_free_shape(b, "box", GeomType::kBox, {0.05, 0.05, 0.05}, 1.0, {-0.06, 0, 0}, 1.0, false);
  Model model = b.compile();
  model.body_linear_damping[box] = model.body_angular_damping[box] = c;
  model.body_damped[box] = 1;
  Sim<double> sim(std::move(model));
  sim.data.xfrc_applied.set(0, 6 * box, F);  // towards the wall
  for (int i = 0; i < 240; ++i) sim.step();
  double normal = 0;
  for (const Contact& con : sim.contacts.contacts(0)) normal += std::abs(con.force(kDt).dot(con.frame.col(0)));
  EXPECT_NEAR(normal, (1 - c * kDt) * F, 1e-3 * F) << "PhysX scales the external force by (1 - c dt)";
  EXPECT_LT(std::abs(sim.v(0)), 1e-6);
  std::printf("blocked: the wall carries %.2f N of the applied %.1f N ((1 - c dt) F = %.2f)\n", normal, F,
              (1 - c * kDt) * F);
}

}  // namespace
}  // namespace safehands::testing
