// Contacts active: SIMD lanes equal the scalar path bit for bit and the thread count changes no
// bit; a broken env is flagged and counted without touching the others.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "engine/parallel.hpp"
#include "support/contact_scenes.hpp"

namespace safehands::testing {
namespace {

template <class T>
std::vector<double> run(const Model& m, int nenv, int steps, unsigned seed) {
  ContactModel cm(m);
  Data<T> d(m, nenv);
  ContactData c(m, cm, nenv);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int e = 0; e < nenv; ++e) {
    EnvState s = get_state(m, d, e);
    s.qpos[0] += 0.01 * u(rng);
    s.qpos[8] += 0.01 * u(rng);
    s.qvel[2] = 0.5 * u(rng);
    s.ctrl[0] = u(rng);
    set_state(m, d, e, s);
  }
  for (int i = 0; i < steps; ++i) step(m, cm, d, c);
  std::vector<double> out;
  for (int e = 0; e < nenv; ++e) {
    const EnvState s = get_state(m, d, e);
    out.insert(out.end(), s.qpos.begin(), s.qpos.end());
    out.insert(out.end(), s.qvel.begin(), s.qvel.end());
    EXPECT_EQ(c.fault[e], 0);
  }
  return out;
}

bool bit_equal(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

TEST(ContactDeterminism, SimdLanesEqualScalarPathBitForBit) {
  const Model m = busy_scene();
  const int nenv = 2 * lane_width_v<PackF> + 3;  // a partial last block too
  const auto simd = run<PackF>(m, nenv, 120, 7);
  const auto scalar = run<float>(m, nenv, 120, 7);
  EXPECT_TRUE(bit_equal(simd, scalar));
  EXPECT_TRUE(bit_equal(run<PackD>(m, nenv, 120, 7), run<double>(m, nenv, 120, 7)));
}

TEST(ContactDeterminism, ThreadCountDoesNotChangeABit) {
  const Model m = busy_scene();
  const int saved = engine_threads();
  set_engine_threads(1);
  const auto one = run<PackF>(m, 4 * lane_width_v<PackF>, 120, 11);
  set_engine_threads(2);
  const auto two = run<PackF>(m, 4 * lane_width_v<PackF>, 120, 11);
  set_engine_threads(saved);
  EXPECT_TRUE(bit_equal(one, two));
  EXPECT_TRUE(bit_equal(one, run<PackF>(m, 4 * lane_width_v<PackF>, 120, 11))) << "reruns agree";
}

TEST(Faults, NaNOrRunawayEnvIsFlaggedCountedAndIsolated) {
  const Model m = busy_scene();
  ContactModel cm(m);
  const int nenv = lane_width_v<PackF>;  // all in one SIMD block: the broken lanes share it
  Data<PackF> d(m, nenv), ref(m, nenv);
  ContactData c(m, cm, nenv), cref(m, cm, nenv);
  for (int i = 0; i < 30; ++i) {
    step(m, cm, d, c);
    step(m, cm, ref, cref);
  }
  d.qvel.set(3, 2, NAN);    // env 3: a NaN velocity
  d.qvel.set(5, 7, 5e3);    // env 5: a runaway spin beyond max_speed
  step(m, cm, d, c);
  step(m, cm, ref, cref);
  for (int e = 0; e < nenv; ++e) {
    const bool broken = e == 3 || e == 5;
    EXPECT_EQ(c.fault[e], broken ? 1 : 0) << "env " << e;
    EXPECT_EQ(c.fault_count[e], broken ? 1 : 0) << "env " << e;
    if (broken) continue;
    const EnvState a = get_state(m, d, e), b = get_state(m, ref, e);
    EXPECT_EQ(a.qpos, b.qpos) << "env " << e << " was touched";
    EXPECT_EQ(a.qvel, b.qvel) << "env " << e << " was touched";
  }
  EXPECT_EQ(c.total_faults(), 2);
  // the caller resets the flagged envs and the run goes on
  const int broken[] = {3, 5};
  reset_envs(m, d, broken);
  c.reset_envs(broken);
  for (int i = 0; i < 30; ++i) step(m, cm, d, c);
  for (int e = 0; e < nenv; ++e) EXPECT_EQ(c.fault[e], 0) << "env " << e;
  EXPECT_EQ(c.total_faults(), 2);
}

// Float lanes lose a small body's inertia to rounding far from the world origin (spatial
// quantities are expressed there): a free body with a 1 cm radius of gyration falling from 1 m
// goes non-finite near 30 m. The workspace bound flags the env as a fault before that, at 10 m.
TEST(Faults, ABodyLeavingTheWorkspaceIsAFaultBeforeFloatPrecisionRunsOut) {
  ModelBuilder b;
  BodySpec s;
  s.name = "bead";
  s.pos = {0, 0, 1};
  s.joint.name = "bead_free";
  s.joint.type = JointType::kFree;
  s.mass = 0.01;
  s.inertia = {1e-6, 1e-6, 1e-6, 0, 0, 0};
  GeomSpec g;
  g.body = b.add_body(s);
  g.type = GeomType::kSphere;
  g.size = {0.005, 0, 0};
  b.add_geom(g);
  const Model m = b.compile();
  ContactModel cm(m);
  const int nenv = lane_width_v<PackF>;
  Data<PackF> d(m, nenv);
  ContactData c(m, cm, nenv);
  int flagged_at = -1;
  double lowest = 0;
  for (int i = 0; i < 1000 && flagged_at < 0; ++i) {
    step(m, cm, d, c);
    for (int k = 0; k < m.nq; ++k) ASSERT_TRUE(std::isfinite(d.qpos.get(0, k))) << "step " << i;
    lowest = d.qpos.get(0, 2);
    if (c.fault[0]) flagged_at = i;
  }
  ASSERT_GE(flagged_at, 0) << "the bead fell to " << lowest << " m without a fault";
  EXPECT_LT(lowest, -m.opt.contact.workspace_radius + 1) << "flagged as it crossed the bound";
  EXPECT_GT(lowest, -m.opt.contact.workspace_radius - 1);
  for (int e = 0; e < nenv; ++e) EXPECT_EQ(c.fault[e], 1) << "every env fell alike";
}

}  // namespace
}  // namespace safehands::testing
