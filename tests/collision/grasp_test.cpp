// Two capsule fingers on PD-driven slides squeeze a ball and hold it against gravity.
#include <gtest/gtest.h>

#include <cmath>

#include "support/contact_scenes.hpp"

namespace safehands::testing {
namespace {

// Finger on a prismatic slide along x from `x0`, its capsule vertical; the servo's target is the
// slide position (0 = start).
void add_finger(ModelBuilder& b, const std::string& name, double x0, double kp) {
  b.begin_articulation(name);
  BodySpec s;
  s.name = name;
  s.pos = {x0, 0, 0.5};
  s.joint.name = name + "_slide";
  s.joint.type = JointType::kPrismatic;
  s.joint.axis = {1, 0, 0};
  s.joint.armature = 0.001;
  s.mass = 0.02;
  s.inertia = {2e-6, 2e-6, 1e-6, 0, 0, 0};
  s.gravity = false;
  const int body = b.add_body(s);
  GeomSpec g;
  g.name = name + "_capsule";
  g.body = body;
  g.type = GeomType::kCapsule;
  g.size = {0.01, 0.02, 0};
  g.friction = 1.0;
  b.add_geom(g);
  ActuatorSpec a;
  a.name = name + "_servo";
  a.joint = s.joint.name;
  a.kp = kp;
  a.kd = 0.2 * std::sqrt(kp);
  b.add_actuator(a);
}

TEST(Grasp, TwoCapsuleFingersHoldABallAgainstGravity) {
  ModelBuilder b;
  const double r = 0.03, rc = 0.01, gap = 0.001;
  add_finger(b, "left", -(r + rc + gap), 100);
  add_finger(b, "right", r + rc + gap, 100);
  add_free_shape(b, "ball", GeomType::kSphere, {r, 0, 0}, 0.05, {0, 0, 0.5}, 1.0);
  Sim<double> sim(b.compile());
  // squeeze: each target 5 mm inside the ball, about 0.5 N per finger for a 0.49 N ball
  sim.data.ctrl.set(0, 0, 0.005 + gap);
  sim.data.ctrl.set(0, 1, -(0.005 + gap));
  const int ball_z = 2 + 2;  // qpos: left slide, right slide, then the ball's free joint
  double z_start = 0, max_slip = 0;
  const int settle = 60, hold = 240;
  for (int i = 0; i < settle + hold; ++i) {
    sim.step();
    if (i == settle) z_start = sim.q(ball_z);
    if (i > settle) max_slip = std::max(max_slip, std::abs(sim.q(ball_z) - z_start));
  }
  EXPECT_EQ(sim.contacts.contacts(0).size(), 2u);
  EXPECT_LE(max_slip, 5e-3);
  EXPECT_NEAR(sim.q(ball_z), 0.5, 0.01) << "the ball is still between the fingers";
  // the fingers carry the weight through friction: vertical contact force = m g
  double fz = 0;
  for (const Contact& c : sim.contacts.contacts(0)) fz += (c.body[1] == 3 ? 1 : -1) * c.force(sim.model.opt.timestep).z();
  EXPECT_NEAR(fz, 0.05 * 9.81, 0.02 * 0.05 * 9.81);
  std::printf("grasp: slip over 2 s %.3g m, vertical contact force %.4f N (m g = %.4f)\n", max_slip, fz, 0.05 * 9.81);
}

}  // namespace
}  // namespace safehands::testing
