// Joint limits and the distal coupling band, enforced by the constraint solver.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "support/contact_scenes.hpp"

namespace safehands::testing {
namespace {

// A 1 kg bob on a 0.5 m rod, hinge about y, limited to [-2, upper]; optional position servo.
Model limited_pendulum(double upper, double kp = 0, double effort = kInf) {
  ModelBuilder b;
  BodySpec s;
  s.name = "rod";
  s.pos = {0, 0, 1};
  s.joint.name = "hinge";
  s.joint.type = JointType::kRevolute;
  s.joint.axis = {0, 1, 0};
  s.joint.limited = true;
  s.joint.lower = -2;
  s.joint.upper = upper;
  s.mass = 1;
  s.com = {0, 0, -0.5};
  s.inertia = {0.01, 0.01, 0.01, 0, 0, 0};
  b.add_body(s);
  if (kp > 0) {
    ActuatorSpec a;
    a.name = "servo";
    a.joint = "hinge";
    a.kp = kp;
    a.kd = 0.1 * kp;
    a.effort_limit = effort;
    b.add_actuator(a);
  }
  return b.compile();
}

TEST(JointLimit, PendulumSwingingIntoItsLimitStopsThere) {
  const double upper = 0.5;
  Sim<double> sim(limited_pendulum(upper));
  sim.data.qpos.set(0, 0, -1.2);  // released from the other side: about 5 rad/s at the limit
  double max_q = -INFINITY, max_speed_at_limit = 0;
  for (int i = 0; i < 360; ++i) {
    sim.step();
    max_q = std::max(max_q, sim.q(0));
    if (sim.q(0) > upper - 0.05) max_speed_at_limit = std::max(max_speed_at_limit, std::abs(sim.v(0)));
  }
  EXPECT_LE(max_q, upper + 0.01);
  EXPECT_GT(max_q, upper - 0.01) << "the swing reaches the limit";
  std::printf("limit: max q %.5f (limit %.2f), overshoot %.2e rad\n", max_q, upper, max_q - upper);
}

TEST(JointLimit, FullEffortDriveCannotPushPastTheLimit) {
  const double upper = 0.5;
  Sim<double> sim(limited_pendulum(upper, 50.0, 20.0));
  sim.data.ctrl.set(0, 0, 1.5);  // target far beyond the limit, drive saturates at 20 N m
  double max_q = -INFINITY;
  for (int i = 0; i < 240; ++i) {
    sim.step();
    max_q = std::max(max_q, sim.q(0));
  }
  EXPECT_LE(max_q, upper + 0.01);
  EXPECT_NEAR(sim.q(0), upper, 0.01) << "it rests against the limit";
  EXPECT_GT(sim.contacts.joint_impulse(0)[1], 0) << "the upper-limit row carries the drive's torque";
  std::printf("limit vs drive: max q %.5f, final %.5f, limit impulse %.4f N m s\n", max_q, sim.q(0),
              sim.contacts.joint_impulse(0)[1]);
}

// Two light links on hinges about y, zero gravity: leader J1 with a position servo, follower J0
// undriven, held only by the Shadow Hand's distal band 0.00705 J0 - 0.00805 J1 in [-1e-3, 1e-3].
Model coupled_pair() {
  ModelBuilder b;
  b.options().gravity = {0, 0, 0};
  BodySpec s;
  s.name = "middle";
  s.pos = {0, 0, 1};
  s.joint.name = "J1";
  s.joint.type = JointType::kRevolute;
  s.joint.axis = {0, 1, 0};
  s.joint.damping = 0.01;
  s.joint.armature = 0.001;
  s.mass = 0.01;
  s.com = {0, 0, 0.012};
  s.inertia = {1e-6, 1e-6, 1e-6, 0, 0, 0};
  const int middle = b.add_body(s);
  s.name = "distal";
  s.parent = middle;
  s.pos = {0, 0, 0.025};
  s.joint.name = "J0";
  s.com = {0, 0, 0.01};
  b.add_body(s);
  b.add_actuator({"J1_servo", "J1", 1.0, 0.1});
  b.add_coupling({"J0", "J1", 0.00705, -0.00805, -0.001, 0.001});
  return b.compile();
}

TEST(CouplingBand, FollowerStaysInsideTheBandWhileLeaderSweeps) {
  Sim<double> sim(coupled_pair());
  const double h = sim.model.opt.timestep;
  double worst = 0;
  for (int i = 0; i < 480; ++i) {
    const double t = i * h;
    sim.data.ctrl.set(0, 0, 1.5 * 0.5 * (1 - std::cos(M_PI * t / 2)));  // 0 -> 1.5 -> 0 over 4 s
    sim.step();
    const double band = 0.00705 * sim.q(1) - 0.00805 * sim.q(0);
    worst = std::max(worst, std::abs(band) - 0.001);
  }
  // the band is soft like a contact; it may be exceeded by a small fraction of its width
  EXPECT_LE(worst, 2e-5) << "band violation in tendon units (band half-width 1e-3)";
  std::printf("band: worst violation %.3g (half-width 1e-3), final J1 %.4f J0 %.4f\n", worst, sim.q(0), sim.q(1));
}

TEST(CouplingBand, FollowerTracksTheLeaderAtTheUpperEdge) {
  // J1 held at 1.10: the band puts J0 within 1.14184 J1 +- 0.14184 (the reference MJCF's tendon band)
  Sim<double> sim(coupled_pair());
  sim.data.ctrl.set(0, 0, 1.10);
  for (int i = 0; i < 360; ++i) sim.step();
  const double j1 = sim.q(0), j0 = sim.q(1);
  EXPECT_NEAR(j1, 1.10, 0.01);
  EXPECT_GE(j0, 1.14184 * j1 - 0.14184 - 3e-3);
  EXPECT_LE(j0, 1.14184 * j1 + 0.14184 + 3e-3);
  std::printf("band at J1 = %.4f: J0 = %.4f in [%.4f, %.4f]\n", j1, j0, 1.14184 * j1 - 0.14184, 1.14184 * j1 + 0.14184);
}

}  // namespace
}  // namespace safehands::testing
