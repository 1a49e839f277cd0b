// Contact forces against MuJoCo 2.2.2 on the same scenes (exported as MJCF with contacts) and
// against statics: at rest, soft contacts in either engine carry the loads that equilibrium
// fixes, whatever their stiffness.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "robots/mjcf_export.hpp"
#include "support/contact_scenes.hpp"
#include "support/mujoco_helpers.hpp"

namespace safehands::testing {
namespace {

// Sorted normal force magnitudes of our contacts and of MuJoCo's after `seconds` of settling;
// `rows`, if given, receives our solver's row count of the last step.
void settle_both(const Model& model, double seconds, std::vector<double>& ours, std::vector<double>& theirs,
                 int* rows = nullptr) {
  Sim<double> sim(model);
  auto mj = compile_mjcf(to_mjcf(model, {.contacts = true}));
  ASSERT_TRUE(mj);
  std::unique_ptr<mjData, MjDeleter> md(mj_makeData(mj.get()));
  const int steps = static_cast<int>(std::lround(seconds / model.opt.timestep));
  for (int i = 0; i < steps; ++i) {
    sim.step();
    mj_step(mj.get(), md.get());
  }
  for (const Contact& c : sim.contacts.contacts(0))
    if (c.impulse[0] > 0) ours.push_back(c.force(model.opt.timestep).dot(c.frame.col(0)));
  if (rows) *rows = sim.contacts.stats[0].rows;
  for (int i = 0; i < md->ncon; ++i) {
    mjtNum f[6];
    mj_contactForce(mj.get(), md.get(), i, f);
    if (f[0] > 0) theirs.push_back(f[0]);
  }
  std::sort(ours.begin(), ours.end());
  std::sort(theirs.begin(), theirs.end());
}

TEST(MujocoContact, BallInFrictionlessGrooveCarriesTheStaticLoads) {
  const double theta = 0.5, r = 0.03, mass = 0.2, g = 9.81;
  ModelBuilder b;
  for (int side = 0; side < 2; ++side) {
    GeomSpec plane;
    plane.name = side ? "left" : "right";
    plane.type = GeomType::kPlane;
    const double a = side ? -theta : theta;  // normals (0, -+sin, cos): a V open upwards
    plane.quat = {std::cos(a / 2), std::sin(a / 2), 0, 0};
    plane.friction = 0;
    b.add_geom(plane);
  }
  add_free_shape(b, "ball", GeomType::kSphere, {r, 0, 0}, mass, {0, 0, r / std::cos(theta)}, 0.0);
  const Model model = b.compile();
  std::vector<double> ours, theirs;
  int rows = 0;
  settle_both(model, 2.0, ours, theirs, &rows);
  EXPECT_EQ(rows, 2) << "a frictionless contact is its normal row alone";
  const double expected = mass * g / (2 * std::cos(theta));
  ASSERT_EQ(ours.size(), 2u);
  ASSERT_EQ(theirs.size(), 2u);
  for (int k = 0; k < 2; ++k) {
    EXPECT_NEAR(ours[k], expected, 1e-6 * expected);
    EXPECT_NEAR(theirs[k], expected, 1e-3 * expected);
    EXPECT_NEAR(ours[k], theirs[k], 1e-3 * expected);
  }
  std::printf("groove: ours %.6f %.6f N, MuJoCo %.6f %.6f N, statics %.6f N\n", ours[0], ours[1], theirs[0],
              theirs[1], expected);
}

TEST(MujocoContact, BoxOnPlaneSharesItsWeightOverFourCorners) {
  const double mass = 0.3, g = 9.81;
  ModelBuilder b;
  add_ground(b);
  add_free_shape(b, "box", GeomType::kBox, {0.05, 0.04, 0.03}, mass, {0, 0, 0.0299});
  const Model model = b.compile();
  std::vector<double> ours, theirs;
  settle_both(model, 2.0, ours, theirs);
  ASSERT_EQ(ours.size(), 4u);
  ASSERT_EQ(theirs.size(), 4u);
  double sum_ours = 0, sum_theirs = 0;
  for (int k = 0; k < 4; ++k) {
    sum_ours += ours[k];
    sum_theirs += theirs[k];
    EXPECT_NEAR(ours[k], mass * g / 4, 1e-6 * mass * g) << "symmetric load, corner " << k;
    EXPECT_NEAR(ours[k], theirs[k], 1e-3 * mass * g) << "corner " << k;
  }
  EXPECT_NEAR(sum_ours, mass * g, 1e-9 * mass * g);
  EXPECT_NEAR(sum_theirs, mass * g, 1e-4 * mass * g);
  std::printf("box: ours %.6f..%.6f N, MuJoCo %.6f..%.6f N, m g / 4 = %.6f N\n", ours[0], ours[3], theirs[0],
              theirs[3], mass * g / 4);
}

TEST(MujocoContact, SlidingBoxStopsWhereCoulombSays) {
  // a box launched at 1 m/s with mu = 0.5 slides about v^2 / (2 mu g) = 0.102 m in both engines
  const double mu = 0.5, v0 = 1.0, g = 9.81;
  ModelBuilder b;
  add_ground(b, 0.0, mu);
  add_free_shape(b, "box", GeomType::kBox, {0.05, 0.04, 0.03}, 0.3, {0, 0, 0.02997}, mu);
  const Model model = b.compile();
  Sim<double> sim(model);
  auto mj = compile_mjcf(to_mjcf(model, {.contacts = true}));
  ASSERT_TRUE(mj);
  std::unique_ptr<mjData, MjDeleter> md(mj_makeData(mj.get()));
  for (int i = 0; i < 12; ++i) {  // settle onto the plane first
    sim.step();
    mj_step(mj.get(), md.get());
  }
  const double x0 = sim.q(0), mx0 = md->qpos[0];
  sim.data.qvel.set(0, 0, v0);
  md->qvel[0] = v0;
  for (int i = 0; i < 60; ++i) {
    sim.step();
    mj_step(mj.get(), md.get());
  }
  // semi-implicit Euler: each step removes mu g h of speed, then moves at the new speed, so the
  // slide is h sum_k (v0 - k mu g h) over the N steps with positive speed: v0^2 / (2 mu g) less
  // about v0 h / 2
  const double h = model.opt.timestep, a = mu * g;
  const double n = std::floor(v0 / (a * h));
  const double expected = h * (n * v0 - a * h * n * (n + 1) / 2);
  const double ours = sim.q(0) - x0, theirs = md->qpos[0] - mx0;
  EXPECT_NEAR(ours, expected, 0.002 * expected);
  EXPECT_NEAR(theirs, expected, 0.002 * expected);
  EXPECT_NEAR(ours, theirs, 0.002 * expected);
  EXPECT_NEAR(sim.v(0), 0, 1e-3) << "stopped";
  std::printf("slide: ours %.6f m, MuJoCo %.6f m, discrete Coulomb %.6f m\n", ours, theirs, expected);
}

}  // namespace
}  // namespace safehands::testing
