// Resting contact: bodies left on a plane or on each other for 10 s must settle and stay put
// (issue #3: penetration <= 1 mm, drift <= 0.1 mm, speed <= 1e-3 m/s).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "support/contact_scenes.hpp"

namespace safehands::testing {
namespace {

struct RestingReport {
  double max_penetration = 0;   // m, over the whole run
  double max_drift = 0;         // m, of the position after the first second
  double max_speed_late = 0;    // m/s, after the first second
};

// Runs a scene for `seconds`; body origin positions are read from qpos of each free joint.
template <class T>
RestingReport run_resting(Sim<T>& sim, double seconds, int nfree) {
  RestingReport r;
  const int steps = static_cast<int>(std::lround(seconds / sim.model.opt.timestep));
  const int settle = static_cast<int>(std::lround(1.0 / sim.model.opt.timestep));
  std::vector<double> ref(3 * nfree);
  for (int s = 0; s < steps; ++s) {
    sim.step();
    for (const Contact& c : sim.contacts.contacts(0)) r.max_penetration = std::max(r.max_penetration, -c.dist);
    for (int f = 0; f < nfree; ++f) {
      for (int k = 0; k < 3; ++k) {
        const double x = sim.q(7 * f + k);
        if (s == settle) ref[3 * f + k] = x;
        if (s > settle) r.max_drift = std::max(r.max_drift, std::abs(x - ref[3 * f + k]));
      }
      if (s > settle) {
        double v2 = 0;
        for (int k = 0; k < 3; ++k) v2 += sim.v(6 * f + k) * sim.v(6 * f + k);
        r.max_speed_late = std::max(r.max_speed_late, std::sqrt(v2));
      }
    }
    EXPECT_EQ(sim.contacts.fault[0], 0);
  }
  return r;
}

TEST(Resting, BoxOnPlaneTenSeconds) {
  ModelBuilder b;
  add_ground(b);
  add_free_shape(b, "box", GeomType::kBox, {0.05, 0.04, 0.03}, 0.3, {0, 0, 0.031});
  Sim<double> sim(b.compile());
  const RestingReport r = run_resting(sim, 10.0, 1);
  EXPECT_EQ(sim.contacts.contacts(0).size(), 4u) << "a box on a plane rests on a 4-point manifold";
  EXPECT_LE(r.max_penetration, 1e-3);
  EXPECT_LE(r.max_drift, 1e-4);
  EXPECT_LE(r.max_speed_late, 1e-3);
  std::printf("box: penetration %.3g m, drift %.3g m, late speed %.3g m/s, sweeps %d\n", r.max_penetration,
              r.max_drift, r.max_speed_late, sim.contacts.stats[0].sweeps);
}

TEST(Resting, SphereOnPlaneTenSeconds) {
  ModelBuilder b;
  add_ground(b);
  add_free_shape(b, "ball", GeomType::kSphere, {0.03, 0, 0}, 0.1, {0, 0, 0.0305});
  Sim<double> sim(b.compile());
  const RestingReport r = run_resting(sim, 10.0, 1);
  EXPECT_LE(r.max_penetration, 1e-3);
  EXPECT_LE(r.max_drift, 1e-4);
  EXPECT_LE(r.max_speed_late, 1e-3);
  // one soft contact rests where d v_ref = -d h k d phi balances (1 - d) g h, k = 1 / (d tc)^2:
  // phi = -(1 - d) g tc^2 with tc = 2h (MuJoCo's impedance in impulse form, docs/design.md §3.1)
  const double h = sim.model.opt.timestep, d = sim.model.opt.contact.impedance;
  const double depth = -sim.contacts.contacts(0)[0].dist;
  EXPECT_NEAR(depth, (1 - d) * 9.81 * 4 * h * h, 1e-6 * depth);
  std::printf("sphere: penetration %.3g m, drift %.3g m, late speed %.3g m/s\n", r.max_penetration, r.max_drift,
              r.max_speed_late);
}

TEST(Resting, ThreeStackedBoxesStayStacked) {
  ModelBuilder b;
  add_ground(b);
  const double hz = 0.025;
  for (int i = 0; i < 3; ++i)
    add_free_shape(b, "box" + std::to_string(i), GeomType::kBox, {0.05, 0.05, hz}, 0.5, {0, 0, hz + 2 * hz * i + 0.0005 * (i + 1)});
  Sim<double> sim(b.compile());
  const RestingReport r = run_resting(sim, 10.0, 3);
  EXPECT_LE(r.max_penetration, 1e-3);
  EXPECT_LE(r.max_drift, 1e-4);
  EXPECT_LE(r.max_speed_late, 1e-3);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(sim.q(7 * i + 0), 0, 1e-3) << "box " << i;
    EXPECT_NEAR(sim.q(7 * i + 1), 0, 1e-3) << "box " << i;
    EXPECT_NEAR(sim.q(7 * i + 2), hz + 2 * hz * i, 1e-3) << "box " << i;
  }
  std::printf("stack: penetration %.3g m, drift %.3g m, late speed %.3g m/s, contacts %zu, sweeps %d\n",
              r.max_penetration, r.max_drift, r.max_speed_late, sim.contacts.contacts(0).size(),
              sim.contacts.stats[0].sweeps);
}

// The solver's residual (SolverStats::residual, the largest row velocity error at its final
// impulses) is what it says: at the optimum of a resting stack it vanishes, and one sweep from a
// cold start leaves the stack's coupled rows far from it.
TEST(Resting, SolverResidualVanishesAtTheOptimumAndNotBefore) {
  ModelBuilder b;
  add_ground(b);
  const double hz = 0.025;
  for (int i = 0; i < 3; ++i)
    add_free_shape(b, "box" + std::to_string(i), GeomType::kBox, {0.05, 0.05, hz}, 0.5, {0, 0, hz + 2 * hz * i});
  Model model = b.compile();
  model.opt.contact.solver_iterations = 1;
  Sim<double> one_sweep(model);
  one_sweep.step();
  model.opt.contact.solver_iterations = 5000;
  model.opt.contact.solver_tolerance = 0;  // sweep until a sweep no longer lowers the cost
  Sim<double> converged(model);
  for (int i = 0; i < 60; ++i) converged.step();
  const SolverStats& loose = one_sweep.contacts.stats[0];
  const SolverStats& tight = converged.contacts.stats[0];
  ASSERT_GT(loose.rows, 12);
  ASSERT_EQ(tight.rows, loose.rows);
  EXPECT_GT(loose.residual, 1e-3) << "m/s";
  EXPECT_LT(tight.residual, 1e-9) << "m/s";
  std::printf("stack: residual after one sweep %.3g m/s, at the optimum %.3g m/s (%d sweeps)\n", loose.residual,
              tight.residual, tight.sweeps);
}

}  // namespace
}  // namespace safehands::testing
