// Impacts: momentum and energy in a free collision, and no tunnelling of a fast small ball.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/algorithms.hpp"
#include "support/contact_scenes.hpp"

namespace safehands::testing {
namespace {

// Two balls meet off-centre with friction, so the impact also spins them. Balls, because a
// tumbling asymmetric body gains energy in free flight under semi-implicit Euler (first order in
// dt, covered by the engine's torque-free tests), which would hide what the contact does.
TEST(Impact, FreeBodiesConserveMomentumAndNeverGainEnergy) {
  ModelBuilder b;
  b.options().gravity = {0, 0, 0};
  const double ma = 0.3, mb = 0.8;
  add_free_shape(b, "small", GeomType::kSphere, {0.02, 0, 0}, ma, {0, 0, 0}, 0.7, false);
  add_free_shape(b, "large", GeomType::kSphere, {0.03, 0, 0}, mb, {0.2, 0.025, 0.01}, 0.7, false);
  Sim<double> sim(b.compile());
  sim.data.qvel.set(0, 0, 1.0);   // small ball towards +x
  sim.data.qvel.set(0, 6, -0.5);  // large ball towards -x, off-centre
  sim.data.qvel.set(0, 8, 0.2);   // and sliding across, so friction acts
  auto momentum = [&](int k) { return ma * sim.v(k) + mb * sim.v(6 + k); };
  auto energy = [&] {
    forward_kinematics(sim.model, sim.data, 0);
    double kinetic = 0, potential = 0;
    safehands::energy(sim.model, sim.data, 0, kinetic, potential);
    return kinetic;
  };
  const double p0[3] = {momentum(0), momentum(1), momentum(2)};
  double e_prev = energy();
  const double e0 = e_prev;
  bool touched = false;
  double max_gain = 0;
  for (int i = 0; i < 120; ++i) {
    sim.step();
    touched = touched || !sim.contacts.contacts(0).empty();
    const double e = energy();
    max_gain = std::max(max_gain, e - e_prev);
    EXPECT_LE(e, e_prev + 1e-9 * e0) << "step " << i;
    e_prev = e;
  }
  EXPECT_TRUE(touched);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(momentum(k), p0[k], 1e-6 * std::abs(p0[0])) << "axis " << k;
  EXPECT_LT(e_prev, e0) << "the inelastic impact dissipates";
  std::printf("impact: momentum x %.12f -> %.12f, energy %.6f -> %.6f J, max step gain %.3g J\n", p0[0], momentum(0),
              e0, e_prev, max_gain);
}

// A speculative contact gets solver rows only when the pair's own normal velocity closes its gap
// within two steps: two fast balls flying apart are found within the speed-scaled margin but cost
// no rows; flying towards each other at the same speeds they do.
TEST(Impact, SpeculativeContactsGetRowsOnlyWhenClosing) {
  for (const double direction : {1.0, -1.0}) {
    ModelBuilder b;
    b.options().gravity = {0, 0, 0};
    add_free_shape(b, "a", GeomType::kSphere, {0.02, 0, 0}, 0.3, {0, 0, 0}, 0.7, false);
    add_free_shape(b, "b", GeomType::kSphere, {0.02, 0, 0}, 0.3, {0.05, 0, 0}, 0.7, false);  // 1 cm gap
    Sim<double> sim(b.compile());
    sim.data.qvel.set(0, 0, -direction * 1.0);  // 1 m/s each: margin 2 h 1 m/s = 1.7 cm > gap
    sim.data.qvel.set(0, 6, direction * 1.0);
    sim.step();
    ASSERT_EQ(sim.contacts.contacts(0).size(), 1u) << "within the margin either way";
    if (direction > 0) {
      EXPECT_EQ(sim.contacts.stats[0].rows, 0) << "separating: no rows";
      EXPECT_EQ(sim.contacts.contacts(0)[0].impulse.norm(), 0.0);
    } else {
      EXPECT_EQ(sim.contacts.stats[0].rows, 3) << "closing at 2 m/s over 1 cm: a normal and two friction rows";
    }
  }
}

TEST(Impact, SmallFastBallDoesNotTunnelThroughThinBox) {
  ModelBuilder b;
  GeomSpec slab;
  slab.name = "slab";
  slab.body = 0;
  slab.type = GeomType::kBox;
  slab.size = {0.2, 0.2, 0.005};  // 1 cm thick, top at z = 0.005
  b.add_geom(slab);
  const double r = 0.015;  // a 3 cm ball
  add_free_shape(b, "ball", GeomType::kSphere, {r, 0, 0}, 0.02, {0, 0, 1.0 + 0.005 + r});
  Sim<double> sim(b.compile());
  double lowest = INFINITY, max_speed = 0;
  for (int i = 0; i < 240; ++i) {
    max_speed = std::max(max_speed, std::abs(sim.v(2)));
    sim.step();
    lowest = std::min(lowest, sim.q(2));
  }
  // at impact the ball moves sqrt(2 g h) dt = 3.6 cm per step, more than the slab plus a radius:
  // a test for overlap alone could find the centre past the slab's mid-plane and push it through
  EXPECT_GT(max_speed * sim.model.opt.timestep, 0.01 + r);
  EXPECT_GT(lowest, 0.005 + r - 1e-3) << "the ball stops on the slab";
  EXPECT_NEAR(sim.q(2), 0.005 + r, 1e-3);
  std::printf("tunnel: impact %.2f m/s (%.1f mm/step), lowest centre %.5f m (rest %.5f)\n", max_speed,
              1e3 * max_speed * sim.model.opt.timestep, lowest, 0.005 + r);
}

}  // namespace
}  // namespace safehands::testing
