// Coulomb friction: stick and slip on an incline, and a sliding ball that starts to roll.
#include <gtest/gtest.h>

#include <cmath>

#include "support/contact_scenes.hpp"

namespace safehands::testing {
namespace {

constexpr double kG = 9.81;

// A box resting on a plane tilted by `angle` about y; friction mu on both geoms (or mu on the
// plane and mu_box on the box). Returns the box's displacement along the slope (downhill
// positive) at the sample times.
std::vector<double> slide_on_incline(double angle, double mu, const std::vector<double>& times, double mu_box = -1,
                                     FrictionCombine combine = FrictionCombine::kAverage) {
  ModelBuilder b;
  b.options().contact.friction_combine = combine;
  add_ground(b, angle, mu);
  const double hz = 0.02;
  // the plane normal is R_y(angle) z = (sin, 0, cos); the box sits on it, rotated alike
  const Vec3d pos{hz * std::sin(angle), 0, hz * std::cos(angle)};
  add_free_shape(b, "box", GeomType::kBox, {0.04, 0.04, hz}, 0.2, pos, mu_box >= 0 ? mu_box : mu, true,
                 {std::cos(angle / 2), 0, std::sin(angle / 2), 0});
  Sim<double> sim(b.compile());
  // downhill direction: the slope's x axis R_y(angle) x = (cos, 0, -sin) points down for angle > 0
  const double dx = std::cos(angle), dz = -std::sin(angle);
  std::vector<double> s;
  const double h = sim.model.opt.timestep;
  for (int step = 0, k = 0; k < static_cast<int>(times.size()); ++step) {
    if (std::abs(step * h - times[k]) < 0.5 * h) {
      s.push_back((sim.q(0) - pos[0]) * dx + (sim.q(2) - pos[2]) * dz);
      ++k;
    }
    sim.step();
  }
  return s;
}

TEST(Friction, BlockOnInclineBelowFrictionAngleSticks) {
  const double mu = 0.5, angle = 0.4;  // tan 0.4 = 0.42 < mu
  const std::vector<double> s = slide_on_incline(angle, mu, {0.0, 0.5, 1.0, 1.5, 2.0});
  for (double x : s) EXPECT_LE(std::abs(x), 1e-3);
  std::printf("stick: creep over 2 s %.3g m\n", s.back());
}

TEST(Friction, BlockOnInclineAboveFrictionAngleSlidesAtCoulombRate) {
  const double mu = 0.5, angle = 0.6;  // tan 0.6 = 0.68 > mu
  const double t0 = 0.25, t1 = 0.75, t2 = 1.25;
  const std::vector<double> s = slide_on_incline(angle, mu, {t0, t1, t2});
  // constant acceleration: s(t) = s0 + v0 t + a t^2 / 2, equally spaced samples
  const double dt = t1 - t0;
  const double a = (s[2] - 2 * s[1] + s[0]) / (dt * dt);
  const double expected = kG * (std::sin(angle) - mu * std::cos(angle));
  EXPECT_NEAR(a, expected, 0.02 * expected);
  std::printf("slip: a = %.5f m/s^2, Coulomb %.5f (%.2f%%)\n", a, expected, 100 * (a / expected - 1));
}

// A pair's coefficient is the mean of its geoms' (PhysX's default combine mode): a box of 0.2 on
// a plane of 1.0 slides at the Coulomb rate of 0.6 on a slope of tan 0.6 = 0.68; with the larger
// (MuJoCo's rule, 1.0) it sticks.
TEST(Friction, PairFrictionIsTheMeanOfItsGeoms) {
  const double angle = 0.6, t0 = 0.25, t1 = 0.75, t2 = 1.25, dt = t1 - t0;
  const std::vector<double> s = slide_on_incline(angle, 1.0, {t0, t1, t2}, 0.2);
  const double a = (s[2] - 2 * s[1] + s[0]) / (dt * dt);
  const double expected = kG * (std::sin(angle) - 0.6 * std::cos(angle));
  EXPECT_NEAR(a, expected, 0.02 * expected) << "mu = (1.0 + 0.2) / 2";
  const std::vector<double> stuck = slide_on_incline(angle, 1.0, {t0, t1, t2}, 0.2, FrictionCombine::kMax);
  EXPECT_LT(std::abs(stuck[2] - stuck[0]), 1e-3) << "the larger coefficient holds the box";
  std::printf("combine: average slides at %.4f m/s^2 (Coulomb at 0.6: %.4f); max moves %.2g m in 1 s\n", a,
              expected, stuck[2] - stuck[0]);
}

TEST(Friction, SlidingBallStartsRollingAtFiveSevenths) {
  ModelBuilder b;
  add_ground(b, 0.0, 0.5);
  const double r = 0.03;
  add_free_shape(b, "ball", GeomType::kSphere, {r, 0, 0}, 0.1, {0, 0, r - 2.7e-5}, 0.5);
  Sim<double> sim(b.compile());
  const double v0 = 1.0;
  sim.data.qvel.set(0, 0, v0);  // sliding, not spinning
  for (int i = 0; i < 120; ++i) sim.step();
  const double v = sim.v(0);
  const double w = std::sqrt(sim.v(3) * sim.v(3) + sim.v(4) * sim.v(4) + sim.v(5) * sim.v(5));
  EXPECT_NEAR(v, w * r, 0.01 * v) << "rolling without slip: v = omega r";
  // angular momentum about the contact point is conserved: v = 5/7 v0 for a solid ball
  EXPECT_NEAR(v, 5.0 / 7.0 * v0, 0.01 * v);
  std::printf("rolling: v %.5f, omega r %.5f, 5/7 v0 %.5f\n", v, w * r, 5.0 / 7.0 * v0);
}

}  // namespace
}  // namespace safehands::testing
