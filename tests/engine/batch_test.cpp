// The batched data path: SIMD lanes equal the scalar path bit for bit, thread count does not
// change a bit, resetting some envs leaves the others untouched, float tracks double.
#include <gtest/gtest.h>

#include <cstring>

#include "engine/parallel.hpp"
#include "constraint/step.hpp"
#include "support/test_helpers.hpp"
#include "support/test_models.hpp"

namespace safehands {
namespace {

// A tree with every joint type and actuators, so each code path runs.
Model actuated_tree() {
  ModelBuilder b;
  Model base = testing::random_tree(3, 14);
  // rebuild with actuators on the 1-DoF joints
  for (int i = 1; i < base.nbody; ++i) {
    BodySpec s;
    s.name = base.body_name[i];
    s.parent = base.body_parent[i];
    s.pos = base.body_pos[i];
    s.quat = base.body_quat[i];
    s.mass = base.body_mass[i];
    s.com = base.body_com[i];
    s.inertia = base.body_inertia[i];
    s.gravity = i % 3 != 0;
    const int j = base.body_jnt[i];
    if (j >= 0) {
      s.joint.name = base.jnt_name[j];
      s.joint.type = base.jnt_type[j];
      s.joint.axis = base.jnt_axis[j];
      s.joint.damping = 0.05;
      s.joint.armature = 0.001;
      if (s.joint.type == JointType::kFree) {
        const int qa = base.jnt_qposadr[j];
        s.pos = {base.qpos0[qa], base.qpos0[qa + 1], base.qpos0[qa + 2]};
        s.linear_damping = 2;
        s.angular_damping = 1;
      }
    }
    b.add_body(s);
  }
  Model tmp = b.compile();
  for (int j = 0; j < tmp.njnt; ++j)
    if (joint_nv(tmp.jnt_type[j]) == 1)
      b.add_actuator({"act_" + tmp.jnt_name[j], tmp.jnt_name[j], 2.0, 0.2, j % 2 ? 0.5 : kInf});
  return b.compile();
}

template <class T>
void fill_random(const Model& m, Data<T>& d, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int e = 0; e < d.nenv; ++e) {
    EnvState s = testing::random_state(m, rng);
    for (double& c : s.ctrl) c = u(rng);
    set_state(m, d, e, s);
    for (int i = 0; i < m.nv; ++i) d.qfrc_applied.set(e, i, static_cast<lane_scalar_t<T>>(0.1 * u(rng)));
  }
}

template <class A, class B>
void expect_bitwise_equal(const Model& m, const Data<A>& a, const Data<B>& b, int nenv) {
  for (int e = 0; e < nenv; ++e) {
    const EnvState sa = get_state(m, a, e), sb = get_state(m, b, e);
    for (int i = 0; i < m.nq; ++i)
      ASSERT_EQ(std::memcmp(&sa.qpos[i], &sb.qpos[i], sizeof(double)), 0) << "env " << e << " qpos " << i;
    for (int i = 0; i < m.nv; ++i)
      ASSERT_EQ(std::memcmp(&sa.qvel[i], &sb.qvel[i], sizeof(double)), 0) << "env " << e << " qvel " << i;
  }
}

TEST(Batch, SimdLanesEqualScalarPathBitwise) {
  const Model m = actuated_tree();
  const int nenv = 2 * lane_width_v<PackF> + 3;  // a partial last block
  Data<float> scalar_f(m, nenv);
  Data<PackF> simd_f(m, nenv);
  Data<double> scalar_d(m, nenv);
  Data<PackD> simd_d(m, nenv);
  fill_random(m, scalar_f, 1);
  fill_random(m, simd_f, 1);
  fill_random(m, scalar_d, 1);
  fill_random(m, simd_d, 1);
  for (int k = 0; k < 50; ++k) {
    step(m, scalar_f);
    step(m, simd_f);
    step(m, scalar_d);
    step(m, simd_d);
  }
  expect_bitwise_equal(m, scalar_f, simd_f, nenv);
  expect_bitwise_equal(m, scalar_d, simd_d, nenv);
}

TEST(Batch, OneAndTwoThreadsBitwiseIdentical) {
  const Model m = actuated_tree();
  const int nenv = 8 * lane_width_v<PackF>;
  Data<PackF> a(m, nenv), b(m, nenv);
  fill_random(m, a, 2);
  fill_random(m, b, 2);
  const int saved = engine_threads();
  set_engine_threads(1);
  for (int k = 0; k < 40; ++k) step(m, a);
  set_engine_threads(2);
  for (int k = 0; k < 40; ++k) step(m, b);
  set_engine_threads(saved);
  expect_bitwise_equal(m, a, b, nenv);
}

TEST(Batch, ResetSubsetLeavesOthersBitwiseIdentical) {
  const Model m = actuated_tree();
  const int nenv = 3 * lane_width_v<PackF>;
  Data<PackF> a(m, nenv), b(m, nenv);
  fill_random(m, a, 3);
  fill_random(m, b, 3);
  for (int k = 0; k < 10; ++k) {
    step(m, a);
    step(m, b);
  }
  const std::vector<int> reset{1, 5, nenv - 1};
  reset_envs(m, b, reset);
  for (int k = 0; k < 10; ++k) {
    step(m, a);
    step(m, b);
  }
  for (int e = 0; e < nenv; ++e) {
    const bool was_reset = std::find(reset.begin(), reset.end(), e) != reset.end();
    const EnvState sa = get_state(m, a, e), sb = get_state(m, b, e);
    if (!was_reset) {
      EXPECT_EQ(sa.qpos, sb.qpos) << "env " << e;
      EXPECT_EQ(sa.qvel, sb.qvel) << "env " << e;
    } else {
      EXPECT_NE(sa.qpos, sb.qpos) << "env " << e;
    }
  }
  // a freshly reset env equals the reference state
  Data<PackF> c(m, nenv);
  fill_random(m, c, 4);
  reset_envs(m, c, std::vector<int>{2});
  const EnvState s = get_state(m, c, 2);
  for (int i = 0; i < m.nq; ++i) EXPECT_EQ(s.qpos[i], static_cast<float>(m.qpos0[i]));
  for (double v : s.qvel) EXPECT_EQ(v, 0.0);
}

// float vs double over 1 s (120 steps) of actuated motion from the same state: relative state
// error stays below 1e-3 (float epsilon 6e-8 amplified by ~1e4 over 120 steps of a system whose
// fastest modes are stiff drives; measured ~1e-5).
TEST(Batch, FloatTracksDouble) {
  const Model m = actuated_tree();
  const int nenv = lane_width_v<PackF>;
  Data<PackF> f(m, nenv);
  Data<PackD> d(m, nenv);
  fill_random(m, f, 5);
  fill_random(m, d, 5);
  // start from the float-rounded state in both
  for (int e = 0; e < nenv; ++e) set_state(m, d, e, get_state(m, f, e));
  for (int i = 0; i < m.nv; ++i)
    for (int e = 0; e < nenv; ++e) d.qfrc_applied.set(e, i, f.qfrc_applied.get(e, i));
  for (int k = 0; k < 120; ++k) {
    step(m, f);
    step(m, d);
  }
  double worst = 0;
  for (int e = 0; e < nenv; ++e) {
    const EnvState sf = get_state(m, f, e), sd = get_state(m, d, e);
    for (int i = 0; i < m.nq; ++i) worst = std::max(worst, std::abs(sf.qpos[i] - sd.qpos[i]) / (1 + std::abs(sd.qpos[i])));
    for (int i = 0; i < m.nv; ++i) worst = std::max(worst, std::abs(sf.qvel[i] - sd.qvel[i]) / (1 + std::abs(sd.qvel[i])));
  }
  RecordProperty("float_vs_double", std::to_string(worst));
  EXPECT_LT(worst, 1e-3);
}

// Scratch is per thread, not per env: its size does not grow with the batch, and a Data made
// while one thread was set gets a slot for the second thread when a step first runs on two.
TEST(Batch, ScratchIsPerThreadAndGrowsWithTheThreadCount) {
  const Model m = actuated_tree();
  const int saved = engine_threads();
  set_engine_threads(1);
  const int nenv = 8 * lane_width_v<PackF>;
  Data<PackF> small(m, lane_width_v<PackF>), a(m, nenv), b(m, nenv);
  EXPECT_EQ(small.scratch_bytes_per_thread(), a.scratch_bytes_per_thread());
  EXPECT_EQ(small.bytes_per_env(), a.bytes_per_env());
  EXPECT_EQ(a.nscratch, 1);
  fill_random(m, a, 5);
  fill_random(m, b, 5);
  for (int k = 0; k < 20; ++k) step(m, a);
  set_engine_threads(2);
  for (int k = 0; k < 20; ++k) step(m, b);
  EXPECT_EQ(b.nscratch, 2);
  set_engine_threads(saved);
  expect_bitwise_equal(m, a, b, nenv);
  // threads' slots of every work array lie at least 64 KB apart (Data::reserve_scratch: adjacent
  // slots let the prefetchers of one core pull in lines the other core is writing)
  for (const LaneArray<PackF>* f : b.scratch_fields()) {
    const auto* slot0 = reinterpret_cast<const char*>(f->block(0));
    const auto* slot1 = reinterpret_cast<const char*>(f->block(1));
    EXPECT_GE(slot1 - (slot0 + sizeof(PackF) * f->count()), 65536);
  }
}

TEST(Batch, StateRoundTripAndErrors) {
  const Model m = actuated_tree();
  Data<PackF> d(m, 5);
  EXPECT_THROW(get_state(m, d, 5), std::out_of_range);
  EXPECT_THROW(set_state(m, d, 0, EnvState{{1.0}, {}, {}, 0}), std::invalid_argument);
  EXPECT_THROW(Data<PackF>(m, 0), std::invalid_argument);
  EXPECT_GT(d.bytes_per_env(), 0u);
}

}  // namespace
}  // namespace safehands
