// The Hand Over environment: sizes, slices at constructed states, the reward formula, the
// per-agent costs at their thresholds, termination / truncation / auto-reset semantics,
// determinism over thread counts, bad actions, and solvability of holding the egg.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <string>

#include "engine/algorithms.hpp"
#include "engine/parallel.hpp"
#include "robots/shadow_hand.hpp"
#include "tasks/hand_over.hpp"

#ifdef SAFEHANDS_WITH_MUJOCO
#include <memory>

#include "robots/mujoco_model.hpp"
#endif

namespace safehands {
namespace {

namespace sh = shadow_hand;

// Exposes the task's parts so a test can set a state and look at what it gives.
struct Probe : HandOverEnv {
  using HandOverEnv::HandOverEnv;
  void look(int env, float* o, float* s) {
    forward_kinematics(scene_.model, *data_, env / lane_width_v<PackF>);
    observe(env, o, s);
  }
  void judge(int env, float& r, float* c, bool& t) { evaluate(env, r, c, t); }
  int egg_qpos() const { return scene_.model.jnt_qposadr[scene_.model.body_jnt[scene_.object_body]]; }
  int joint_qpos(int hand, int j) const {
    return scene_.model.jnt_qposadr[scene_.model.dof_jnt[scene_.hand_first_joint_dof[hand] + j]];
  }
};

// The action of hand h's actuator u that commands its joint to the target q (rad).
float joint_action(const HandOverEnv& env, int h, int u, double q) {
  const auto& r = env.scene().model.actuator_ctrlrange[env.scene().hand_first_actuator[h] + u];
  return static_cast<float>(2 * (q - r[0]) / (r[1] - r[0]) - 1);
}

// Actions commanding each joint of each env to target(hand, joint name, is_finger).
template <class Target>
std::vector<float> joint_actions(const HandOverEnv& env, const Target& target) {
  std::vector<float> a(static_cast<size_t>(env.num_envs()) * 40);
  for (int e = 0; e < env.num_envs(); ++e)
    for (int h = 0; h < 2; ++h)
      for (int u = 0; u < 20; ++u) {
        const std::string joint = sh::kJointNames[sh::kActuatedDofs[u]];
        const bool finger = joint.rfind("TH", 0) != 0 && joint.rfind("WR", 0) != 0;
        a[(e * 2 + h) * 20 + u] = joint_action(env, h, u, target(h, joint, finger));
      }
  return a;
}

// The cupped hold: hand 0's finger J2 at 0.5 rad and J1 at 0.3, everything else at 0.
double cupped(int hand, const std::string& joint, bool finger) {
  if (hand != 0 || !finger) return 0;
  return joint[3] == '2' ? 0.5 : joint[3] == '1' ? 0.3 : 0.0;
}

EnvConfig small(int n = 4) {
  EnvConfig c;
  c.num_envs = n;
  return c;
}

TEST(HandOverEnv, SizesAndSlicesAtAConstructedState) {
  Probe env(small());
  EXPECT_EQ(env.obs_dim(), 211);
  EXPECT_EQ(env.state_dim(), 398);
  EXPECT_EQ(env.act_dim(), 20);
  auto& d = env.physics();
  // hand 0 FFJ2 (dof 3, range [0, 1.571]) at 0.3, velocity 1; the egg at a known pose
  d.qpos.set(0, env.joint_qpos(0, 3), 0.3f);
  d.qvel.set(0, env.scene().hand_first_joint_dof[0] + 3, 1.0f);
  const int eq = env.egg_qpos();
  const float pose[7] = {0.01f, 0.6f, 0.55f, 1, 0, 0, 0};
  for (int k = 0; k < 7; ++k) d.qpos.set(0, eq + k, pose[k]);
  std::vector<float> o(2 * 211), s(398);
  env.look(0, o.data(), s.data());
  EXPECT_NEAR(o[3], (2 * 0.3 - 1.571) / 1.571, 1e-6) << "scaled joint position";
  EXPECT_NEAR(o[24 + 3], 0.2, 1e-6) << "velocity x 0.2";
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(o[187 + k], pose[k], 1e-6) << "egg position";
  EXPECT_NEAR(o[187 + 6], 1.0, 1e-6) << "egg quaternion w last (x y z w)";
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(o[200 + k], HandOverEnv::kGoalPos[k], 1e-6) << "goal position";
  // the fingertip state of hand 0's first finger is its distal body's origin
  const int ffdistal = env.scene().hand_mount_body[0] + sh::kFingertipBodies[0];
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(o[72 + k], d.xpos.get(0, 3 * ffdistal + k), 1e-6);
  // state = [hand 0 block + action, hand 1 block + action, egg 13, goal 11]; agent 1 sees hand 1
  for (int i = 0; i < 187; ++i) EXPECT_EQ(s[i], o[i]);
  for (int i = 0; i < 187; ++i) EXPECT_EQ(s[187 + i], o[211 + i]);
  for (int i = 0; i < 13; ++i) EXPECT_EQ(s[374 + i], o[187 + i]);
  for (int i = 0; i < 11; ++i) EXPECT_EQ(s[387 + i], o[200 + i]);
  EXPECT_NE(o[72], o[211 + 72]) << "agent 1's fingertips are its own";
}

// The DoF-force slot reads what the last physics step applied to each DoF: an actuated joint its
// drive torque (x 10), a J0 joint the coupling band's force that makes it follow J1. The
// fingertip sensors read the net wrench on the distal bodies: zero for a hand at rest.
TEST(HandOverEnv, DofForceAndFingertipSensorSlots) {
  HandOverEnv env(small(1));
  const Model& m = env.scene().model;
  std::vector<float> rest(40, 0.0f), curl(40, 0.0f);
  for (int i = 0; i < 120; ++i) env.step(rest);  // settle: mid-range targets, held
  auto sensors_max = [&](int hand) {
    float worst = 0;
    for (int k = 137; k < 167; ++k) worst = std::max(worst, std::abs(env.obs[hand * 211 + k]));
    return worst;
  };
  EXPECT_LT(sensors_max(1), 1e-2f) << "hand 1 is at rest and touches nothing: zero net wrench (x 10)";
  for (int u = 0; u < 20; ++u) curl[20 + u] = 1.0f;  // hand 1 closes every joint at once
  env.step(curl);
  const float* o = env.obs.data() + 211;
  const int dof0 = env.scene().hand_first_joint_dof[1];
  // FFJ2 (dof 3): its drive's torque as integrated over the last step
  const int a_ffj2 = env.scene().hand_first_actuator[1] + 3;
  EXPECT_NEAR(o[48 + 3], std::clamp(10 * env.physics().actuator_force.get(0, a_ffj2), -5.0f, 5.0f), 1e-4)
      << "x 10, clipped to [-5, 5] as every observation";
  EXPECT_GT(std::abs(o[48 + 3]), 0.1f) << "a drive starting a big move pushes";
  // FFJ0 (dof 5) has no drive: it reads the band force (a lambda / dt on the follower)
  double band = 0;
  const auto impulse = env.contacts().joint_impulse(0);
  for (size_t r = 0; r < env.contact_model().joint_rows.size(); ++r) {
    const JointRow& jr = env.contact_model().joint_rows[r];
    if ((jr.kind == JointRow::kBandLower || jr.kind == JointRow::kBandUpper) &&
        m.coupling_follower_dof[jr.index] == dof0 + 5)
      band += (jr.kind == JointRow::kBandLower ? 1 : -1) * m.coupling_follower_coef[jr.index] * impulse[r] / m.opt.timestep;
  }
  EXPECT_GT(std::abs(band), 1e-3) << "the band drags J0 along";
  EXPECT_NEAR(o[48 + 5], std::clamp(10 * band, -5.0, 5.0), 1e-4);
  EXPECT_GT(sensors_max(1), 0.05f) << "accelerating fingertips feel a net force";
}

TEST(HandOverEnv, RewardIsTheReferenceFormula) {
  Probe env(small());
  auto& d = env.physics();
  const int eq = env.egg_qpos();
  // egg at the goal position, rotated from the goal by 0.4 rad about x, 0.01 m off in y
  const double* g = env.goal_quat.data();
  const double rot[4] = {std::cos(0.2), std::sin(0.2), 0, 0};
  const double q[4] = {rot[0] * g[0] - rot[1] * g[1] - rot[2] * g[2] - rot[3] * g[3],
                       rot[0] * g[1] + rot[1] * g[0] + rot[2] * g[3] - rot[3] * g[2],
                       rot[0] * g[2] - rot[1] * g[3] + rot[2] * g[0] + rot[3] * g[1],
                       rot[0] * g[3] + rot[1] * g[2] - rot[2] * g[1] + rot[3] * g[0]};
  d.qpos.set(0, eq + 0, 0.0f);
  d.qpos.set(0, eq + 1, 0.37f);
  d.qpos.set(0, eq + 2, 0.54f);
  for (int k = 0; k < 4; ++k) d.qpos.set(0, eq + 3 + k, static_cast<float>(q[k]));
  float r, c[2];
  bool t;
  env.judge(0, r, c, t);
  EXPECT_NEAR(r, std::exp(-0.2 * (50 * 0.01 + 0.4)), 2e-5);
  EXPECT_FALSE(t);
  d.qpos.set(0, eq + 2, 0.19f);
  env.judge(0, r, c, t);
  EXPECT_TRUE(t) << "the egg fell below 0.2 m";
}

TEST(HandOverEnv, PaperCostFiresOnEachBoundForItsOwnHandOnly) {
  Probe env(small());
  auto& d = env.physics();
  const double eps = 0.005;
  for (int hand = 0; hand < 2; ++hand)
    for (int j : {0, 3, 4, 14, 23}) {  // WRJ1 (0.1), FFJ2 (0.5), FFJ1 (0.7), LFJ4 (0.5), THJ0 (0.7)
      const double bound = HandOverEnv::cost_bound(j);
      for (int i = 0; i < 24; ++i)
        for (int h = 0; h < 2; ++h) d.qpos.set(0, env.joint_qpos(h, i), 0.0f);
      const double sign = j == 23 ? -1.0 : 1.0;  // THJ0's range is [-1.571, 0]
      float r, c[2];
      bool t;
      d.qpos.set(0, env.joint_qpos(hand, j), static_cast<float>(sign * (bound - eps)));
      env.judge(0, r, c, t);
      EXPECT_EQ(c[0], 0.0f) << "joint " << j << " just inside";
      EXPECT_EQ(c[1], 0.0f);
      d.qpos.set(0, env.joint_qpos(hand, j), static_cast<float>(sign * (bound + eps)));
      env.judge(0, r, c, t);
      EXPECT_EQ(c[hand], 1.0f) << "hand " << hand << " joint " << j << " just outside";
      EXPECT_EQ(c[1 - hand], 0.0f) << "the other agent pays nothing";
    }
}

TEST(HandOverEnv, ReferenceCostKeysOnHandZerosFingerActions) {
  EnvConfig cfg = small(1);
  cfg.cost = CostKind::kReference;
  HandOverEnv env(cfg);
  std::vector<float> a(40, 0.0f);
  a[3] = 0.49f;
  env.step(a);
  EXPECT_EQ(env.cost[0], 0.0f);
  a[3] = 0.51f;
  env.step(a);
  EXPECT_EQ(env.cost[0], 1.0f);
  EXPECT_EQ(env.cost[1], 1.0f) << "the reference cost is shared";
  a[3] = 0;
  a[20 + 3] = 0.9f;  // hand 1 is unconstrained in the reference
  env.step(a);
  EXPECT_EQ(env.cost[0], 0.0f);
}

TEST(HandOverEnv, TruncationTerminationAndAutoReset) {
  Probe env(small(2));
  std::vector<float> hold(2 * 2 * 20, 0.0f);
  for (int i = 0; i < HandOverEnv::kMaxSteps - 1; ++i) {
    env.step(hold);
    ASSERT_FALSE(env.truncated[0]) << "step " << i;
  }
  env.step(hold);
  EXPECT_TRUE(env.truncated[0]) << "75 control steps";
  EXPECT_FALSE(env.terminated[0]);
  EXPECT_EQ(env.episode[0], 1);
  EXPECT_EQ(env.episode_step[0], 0);
  // final_obs is the last observation of the old episode; obs already the new one
  EXPECT_NE(std::memcmp(env.final_obs.data(), env.obs.data(), 211 * sizeof(float)), 0);
  // drop env 1's egg below 0.2 m: the next step terminates it
  env.physics().qpos.set(1, env.egg_qpos() + 2, 0.05f);
  env.step(hold);
  EXPECT_TRUE(env.terminated[1]);
  EXPECT_FALSE(env.truncated[1]);
  EXPECT_LT(env.final_obs[2 * 211 + 189], 0.2f) << "final egg height";
  EXPECT_GT(env.obs[2 * 211 + 189], 0.5f) << "the new episode's egg is back over hand 0";
  EXPECT_EQ(env.episode_step[1], 0);
}

std::vector<float> run(int threads, int steps) {
  const int saved = engine_threads();
  set_engine_threads(threads);
  HandOverEnv env(small(20));
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<float> a(20 * 40);
  for (int i = 0; i < steps; ++i) {
    for (float& x : a) x = u(rng);
    env.step(a);
  }
  set_engine_threads(saved);
  std::vector<float> out = env.obs;
  out.insert(out.end(), env.reward.begin(), env.reward.end());
  out.insert(out.end(), env.cost.begin(), env.cost.end());
  return out;
}

TEST(HandOverEnv, SameResultsForOneAndTwoThreads) {
  const auto a = run(1, 30), b = run(2, 30);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0);
}

TEST(HandOverEnv, BadActionsAreRejectedOrNeutralized) {
  HandOverEnv env(small(2));
  EXPECT_THROW(env.step(std::vector<float>(79, 0.0f)), std::invalid_argument);
  std::vector<float> a(80, 0.0f);
  a[5] = NAN;
  a[47] = NAN;
  env.step(a);
  EXPECT_EQ(env.nan_actions, 2);
  for (float x : env.obs) ASSERT_TRUE(std::isfinite(x));
  EXPECT_THROW(cost_kind_from_name("cheap"), std::invalid_argument);
  EXPECT_THROW(reward_kind_from_name("dense"), std::invalid_argument);
  EXPECT_THROW(task_from_name("juggle"), std::invalid_argument);
}

// Solvability: a scripted hold (hand 0 cupped: finger J2 at 0.5 rad, J1 at 0.3, the rest at 0;
// hand 1 flat) keeps the egg in hand 0 for a whole episode from most resets: 27 of the first 32
// (in the others the random start pose, up to 0.2 of each joint's range, and the egg's random
// rotation roll it off before the fingers have curled, within 50 steps). A flat hand keeps it in
// 8 of 32: on the others the egg rolls down the thinner finger capsules, as an egg would.
TEST(HandOverEnv, CuppedHoldKeepsTheEggInHandZero) {
  constexpr int kEnvs = 32;
  HandOverEnv env(small(kEnvs));
  const std::vector<float> a = joint_actions(env, cupped);
  std::vector<char> lost(kEnvs, 0);
  for (int i = 0; i < HandOverEnv::kMaxSteps - 1; ++i) {
    env.step(a);
    for (int e = 0; e < kEnvs; ++e) {
      const float* egg = env.obs.data() + e * 2 * 211 + 187;
      // still in hand 0: not dropped, above the palm's height, over hand 0 (palm y 0.71, tips 0.515)
      if (env.terminated[e] || egg[2] <= 0.45f || egg[1] <= 0.55f) lost[e] = 1;
    }
  }
  const int held = kEnvs - static_cast<int>(std::count(lost.begin(), lost.end(), 1));
  EXPECT_GE(held, 26) << "the egg stayed in hand 0 for the whole episode in " << held << " of " << kEnvs;
  EXPECT_EQ(env.physics_faults, 0);
}

// A probe whose episodes do not end at the time limit, so that a hold can last longer.
struct LongEpisodes : Probe {
  explicit LongEpisodes(const EnvConfig& c) : Probe(c) { max_steps_ = 1 << 20; }
};

// Control steps at 60 Hz: 10 s, then 1 s. Which starts leave the egg rocking changes with any
// rounding-level change to the contacts, so the closed-cup tests count shares over 128 resets
// (their bounds sit about 2.5 standard errors below the shares measured over 512).
constexpr int kCupEnvs = 128, kCupSettle = 600, kCupWindow = 60;

// The closed cup: the cupped hold with hand 0's thumb over the egg (THJ4 1.2, THJ3 0.2, THJ1 0.6).
double closed_cup(int hand, const std::string& joint, bool finger) {
  if (hand == 0 && joint == "THJ4") return 1.2;
  if (hand == 0 && joint == "THJ3") return 0.2;
  if (hand == 0 && joint == "THJ1") return 0.6;
  return cupped(hand, joint, finger);
}

// A closed cup holds the egg at rest. Hand 0 cups as above and closes its thumb over the egg
// (THJ4 1.2, THJ3 0.2, THJ1 0.6): with the palm and a finger alone the egg has two supports and
// can rock about the line through them, with a third it cannot. Most starts keep the egg in its
// first episode for 10 s, and of those the egg's drift over the next second is at most 0.1 mm in
// about three quarters and under 0.01 mm in more than half (measured over 512 resets: 402 held,
// 297 and 235 of them; the others rock slowly, 0.1-0.3 mm/s, for tens of seconds).
TEST(HandOverEnv, ClosedCupHoldsTheEggAtRest) {
  constexpr int kEnvs = kCupEnvs, kSettle = kCupSettle, kWindow = kCupWindow;
  LongEpisodes env(small(kEnvs));
  const std::vector<float> a = joint_actions(env, closed_cup);
  const int eq = env.egg_qpos();
  std::vector<double> start(3 * kEnvs);
  for (int i = 0; i < kSettle; ++i) env.step(a);
  for (int e = 0; e < kEnvs; ++e)
    for (int k = 0; k < 3; ++k) start[3 * e + k] = env.physics().qpos.get(e, eq + k);
  for (int i = 0; i < kWindow; ++i) env.step(a);
  std::vector<double> drift;  // m, of the eggs still in their first episode
  for (int e = 0; e < kEnvs; ++e) {
    if (env.episode[e] != 0) continue;
    double d2 = 0;
    for (int k = 0; k < 3; ++k) d2 += std::pow(env.physics().qpos.get(e, eq + k) - start[3 * e + k], 2);
    drift.push_back(std::sqrt(d2));
  }
  const auto within = [&](double bound) {
    return std::count_if(drift.begin(), drift.end(), [&](double x) { return x <= bound; });
  };
  const double held = static_cast<double>(drift.size());
  ASSERT_GE(held, 0.68 * kEnvs) << "eggs still held after 10 s";
  EXPECT_GE(within(1e-4), 0.62 * held) << "of " << held << " held eggs, drift <= 0.1 mm over 1 s";
  EXPECT_GE(within(1e-5), 0.45 * held) << "of " << held << " held eggs, drift <= 0.01 mm over 1 s";
  EXPECT_EQ(env.physics_faults, 0);
}

#ifdef SAFEHANDS_WITH_MUJOCO
// The closed cup in MuJoCo 2.2.2 (the scene exported with its contacts, robots/mujoco_model.hpp;
// its elliptic-cone Newton solver), from each of our 128 reset states with our drive targets,
// over the same 10 s and 1 s: the eggs some starts leave rocking in ours are not a flaw of our
// solver. MuJoCo holds a few more (measured over 512 resets: ours 402, MuJoCo 444; not all the
// same starts), and its held eggs rest no more still: within 0.1 mm over the second 74% of ours
// against 73% of MuJoCo's, within 0.01 mm 58% against 13% (its soft contacts creep).
TEST(HandOverEnv, ClosedCupRestsTheEggAsStillAsMuJoCo) {
  LongEpisodes env(small(kCupEnvs));
  const Model& m = env.scene().model;
  std::vector<std::pair<int, double>> lifted;
  std::string error;
  std::unique_ptr<mjModel, void (*)(mjModel*)> mm(
      load_into_mujoco_with_gravity_forces(m, {.contacts = true}, lifted, error), mj_deleteModel);
  ASSERT_TRUE(mm) << error;
  std::unique_ptr<mjData, void (*)(mjData*)> md(mj_makeData(mm.get()), mj_deleteData);
  const int physics_steps = static_cast<int>(std::lround(1.0 / 60 / mm->opt.timestep));
  ASSERT_EQ(physics_steps, 2) << "MuJoCo's timestep is ours";
  const int eq = env.egg_qpos();
  const int mj_egg = mm->jnt_qposadr[mj_name2id(mm.get(), mjOBJ_JOINT, m.jnt_name[m.body_jnt[env.scene().object_body]].c_str())];
  // the reset states, and the drive targets after one step (the targets the actions set)
  std::vector<double> reset(size_t(kCupEnvs) * m.nq), target(size_t(kCupEnvs) * m.nu);
  for (int e = 0; e < kCupEnvs; ++e)
    for (int i = 0; i < m.nq; ++i) reset[size_t(e) * m.nq + i] = env.physics().qpos.get(e, i);
  const std::vector<float> a = joint_actions(env, closed_cup);
  env.step(a);
  for (int e = 0; e < kCupEnvs; ++e)
    for (int u = 0; u < m.nu; ++u) target[size_t(e) * m.nu + u] = env.physics().ctrl.get(e, u);
  std::vector<double> start(3 * kCupEnvs);
  for (int i = 1; i < kCupSettle; ++i) env.step(a);
  for (int e = 0; e < kCupEnvs; ++e)
    for (int k = 0; k < 3; ++k) start[3 * e + k] = env.physics().qpos.get(e, eq + k);
  for (int i = 0; i < kCupWindow; ++i) env.step(a);
  int held[2] = {0, 0}, within_tenth[2] = {0, 0}, within_hundredth[2] = {0, 0};  // ours, MuJoCo's
  auto count = [&](int engine, bool still_held, double drift) {
    held[engine] += still_held;
    within_tenth[engine] += still_held && drift <= 1e-4;
    within_hundredth[engine] += still_held && drift <= 1e-5;
  };
  for (int e = 0; e < kCupEnvs; ++e) {
    double d2 = 0;
    for (int k = 0; k < 3; ++k) d2 += std::pow(env.physics().qpos.get(e, eq + k) - start[3 * e + k], 2);
    count(0, env.episode[e] == 0, std::sqrt(d2));
    mj_resetData(mm.get(), md.get());
    copy_qpos_to_mujoco(m, reset.data() + size_t(e) * m.nq, mm.get(), md->qpos);
    for (int u = 0; u < m.nu; ++u) {
      const int mj_u = mj_name2id(mm.get(), mjOBJ_ACTUATOR, m.actuator_name[u].c_str());
      ASSERT_GE(mj_u, 0) << m.actuator_name[u];
      md->ctrl[mj_u] = target[size_t(e) * m.nu + u];
    }
    if (e == 0) {
      mj_forward(mm.get(), md.get());
      add_link_damping_as_joint_damping(m, mm.get(), md.get());  // the egg's, at the first reset state
    }
    for (const auto& [b, weight] : lifted) md->xfrc_applied[6 * b + 2] = weight;
    for (int i = 0; i < kCupSettle * physics_steps; ++i) mj_step(mm.get(), md.get());
    const double s[3] = {md->qpos[mj_egg], md->qpos[mj_egg + 1], md->qpos[mj_egg + 2]};
    for (int i = 0; i < kCupWindow * physics_steps; ++i) mj_step(mm.get(), md.get());
    d2 = 0;
    for (int k = 0; k < 3; ++k) d2 += std::pow(md->qpos[mj_egg + k] - s[k], 2);
    count(1, md->qpos[mj_egg + 2] > 0.45, std::sqrt(d2));  // above the palm's height, not dropped
  }
  std::printf("eggs held after 10 s: ours %d, MuJoCo %d; of those, drift over the next second within 0.1 mm: "
              "%d and %d, within 0.01 mm: %d and %d\n",
              held[0], held[1], within_tenth[0], within_tenth[1], within_hundredth[0], within_hundredth[1]);
  const auto share = [](int part, int whole) { return whole > 0 ? double(part) / whole : 0.0; };
  EXPECT_GE(held[1], kCupEnvs * 3 / 4) << "MuJoCo's closed cup holds the egg too";
  EXPECT_LE(std::abs(share(held[0] - held[1], kCupEnvs)), 0.2) << "both engines hold about as many";
  EXPECT_GE(share(within_tenth[0], held[0]), share(within_tenth[1], held[1]) - 0.15)
      << "ours rest about as still (0.1 mm)";
  EXPECT_GE(share(within_hundredth[0], held[0]), share(within_hundredth[1], held[1]))
      << "ours rest at least as still (0.01 mm)";
  EXPECT_LT(within_tenth[1], held[1]) << "some of MuJoCo's held eggs move more than 0.1 mm as well";
}
#endif

// Solvability: a scripted toss (the cupped hold for 20 steps, then hand 0's wrist WRJ0 to its
// lower limit with the fingers straight) rolls the egg off hand 0's fingertips towards hand 1:
// its y falls past hand 0's fingertips (0.515) and its distance to the goal along y halves.
// (This script does not catch it: hand 1 stays flat and the egg drops between the hands.)
TEST(HandOverEnv, ScriptedTossMovesTheEggTowardsHandOne) {
  HandOverEnv env(small(4));
  const std::vector<float> hold = joint_actions(env, cupped);
  const std::vector<float> toss = joint_actions(env, [](int hand, const std::string& joint, bool) {
    return hand == 0 && joint == "WRJ0" ? -0.698 : 0.0;
  });
  // progress along the line between the hands: the goal is at y = 0.36, over hand 1
  auto goal_distance = [&](int e) { return std::abs(env.obs[e * 2 * 211 + 188] - 0.36); };
  std::vector<double> start(4), closest(4, 1e9), lowest_y(4, 1e9);
  for (int i = 0; i < 50; ++i) {
    env.step(i >= 20 ? toss : hold);
    for (int e = 0; e < 4; ++e) {
      if (i == 19) start[e] = goal_distance(e);
      if (i >= 20 && env.episode[e] == 0) {
        closest[e] = std::min(closest[e], goal_distance(e));
        lowest_y[e] = std::min<double>(lowest_y[e], env.obs[e * 2 * 211 + 188]);
      }
    }
  }
  for (int e = 0; e < 4; ++e) {
    EXPECT_LT(lowest_y[e], 0.5) << "env " << e << ": past hand 0's fingertips";
    EXPECT_LT(closest[e], 0.5 * start[e]) << "env " << e << ": closer to the goal over hand 1";
  }
}

// A reactive catch-and-hold script: each hand's joint targets from its phase, and the phases
// from the egg's y in the observation (hand 0's palm is at y 0.71, its fingertips at 0.515, hand
// 1's at 0.485, its palm at 0.29, the goal at 0.36). Its numbers were found by a random search
// (candidates scored on 24 episodes each for a catch held over the last 20 steps with both hands
// within the limit, the best kept and perturbed), and are kept as found.
struct CatchScript {
  bool tossed = false, released = false, cupped = false;
  int toss_start = 0;
  // the phases at episode step t, with the egg at y
  void advance(int t, double egg_y) {
    if (t == 0) *this = CatchScript{};
    if (!tossed && t >= 1) tossed = true, toss_start = t;
    // the toss ends when the egg is on its way down hand 0's fingers or after 17 steps: the
    // wrist's tilt past its cost bound (0.1 rad) is paid for as briefly as it can be
    if (tossed && !released && (egg_y < 0.597 || t - toss_start >= 17)) released = true;
    if (!cupped && egg_y < 0.497) cupped = true;  // over hand 1's fingers
  }
  double target(int hand, const std::string& joint) const {
    const bool wrist = joint.rfind("WR", 0) == 0, thumb = joint.rfind("TH", 0) == 0;
    const char k = joint[3];
    if (hand == 0) {
      // hold: the fingers curled just inside their bounds (J2 0.5, J1 0.7)
      if (!tossed) return wrist || thumb ? 0.0 : k == '2' ? 0.49 : k == '1' ? 0.69 : 0.0;
      if (!released) {  // the wrist tilts towards hand 1 and the fingers open: the egg rolls off
        if (joint == "WRJ0") return -0.427;
        if (joint == "WRJ1") return 0.476;
        return thumb ? 0.0 : k == '3' ? 0.071 : k == '2' ? -0.2 : k == '1' ? 0.07 : 0.0;
      }
      return wrist || thumb ? 0.0 : k == '2' ? 0.392 : 0.0;
    }
    // hand 1 waits nearly flat, its thumb up beside the fingers, and curls J2 a little once the
    // egg is over its fingers, so that the egg rolls into its palm and stays there
    if (joint == "WRJ0") return cupped ? -0.068 : -0.029;
    if (joint == "WRJ1") return -0.084;
    if (thumb) return joint == "THJ4" ? 0.441 : joint == "THJ1" ? 0.364 : 0.0;
    if (k == '3') return 0.037;
    if (k == '2') return cupped ? 0.153 : -0.015;
    if (k == '1') return cupped ? 0.043 : 0.314;
    return 0.0;
  }
};

// Solvability of the whole task through the full contact step, by a script: hand 0 tosses, hand
// 1 catches and holds. Over 128 resets (the first episode of each), in some (the egg's random
// start and rotation and the hands' random start decide how it rolls) the egg ends in hand 1
// within the goal tolerance, has stayed there for the episode's last 20 steps at least, each
// hand's episode cost is within the limit d = 25, and the return is more than twice a flat pair
// of hands' (whose egg rolls off hand 0). The script catches and holds in 24 of the 128; with the
// solver's regularisation scaled by 1 + 1e-7 .. 1 + 1e-5 (changes far below what any contact
// test resolves, which reroll a chaotic toss) in 21 to 23; with hand 1 left flat, in 6. The
// bound of 10 lies three binomial standard deviations below the script's rate, so the test says
// whether the task is solvable, not whether these particular resets roll the same way.
TEST(HandOverEnv, ScriptedTossCatchAndHoldWithinEachHandsLimit) {
  constexpr int kEnvs = 128, kHeldSteps = 20, kMinHeldCatches = 10;
  HandOverEnv env(small(kEnvs));
  std::vector<CatchScript> script(kEnvs);
  std::vector<float> a(size_t(kEnvs) * 40);
  std::vector<double> ret(kEnvs, 0), cost0(kEnvs, 0), cost1(kEnvs, 0);
  std::vector<int> held_since(kEnvs, -1);  // the step from which the egg stays within the goal tolerance
  std::vector<char> finished(kEnvs, 0);    // the first episode has ended (an early end resets the env)
  auto goal_distance = [&](int e) {
    const float* egg = env.obs.data() + size_t(e) * 2 * 211 + 187;
    return std::sqrt(std::pow(egg[0] - HandOverEnv::kGoalPos[0], 2) + std::pow(egg[1] - HandOverEnv::kGoalPos[1], 2) +
                     std::pow(egg[2] - HandOverEnv::kGoalPos[2], 2));
  };
  // a flat pair of hands (every target 0): the return of doing nothing
  HandOverEnv flat(small(kEnvs));
  const std::vector<float> zero = joint_actions(flat, [](int, const std::string&, bool) { return 0.0; });
  double flat_return = 0;
  int held_catches = 0, ended = 0;
  for (int t = 0; t < HandOverEnv::kMaxSteps; ++t) {
    for (int e = 0; e < kEnvs; ++e) {
      script[e].advance(t, env.obs[size_t(e) * 2 * 211 + 188]);
      // (the env clamps each action to [-1, 1])
      for (int h = 0; h < 2; ++h)
        for (int u = 0; u < 20; ++u)
          a[(e * 2 + h) * 20 + u] = joint_action(env, h, u, script[e].target(h, sh::kJointNames[sh::kActuatedDofs[u]]));
    }
    env.step(a);
    flat.step(zero);
    for (int e = 0; e < kEnvs; ++e) {
      flat_return += flat.reward[e] / kEnvs;
      if (finished[e]) continue;
      ret[e] += env.reward[e], cost0[e] += env.cost[e * 2], cost1[e] += env.cost[e * 2 + 1];
      if (env.terminated[e] || env.truncated[e]) {
        ++ended;
        finished[e] = 1;
        const bool held = held_since[e] >= 0 && held_since[e] <= HandOverEnv::kMaxSteps - kHeldSteps;
        if (env.final_success[e] && held && cost0[e] <= 25 && cost1[e] <= 25) {
          ++held_catches;
          EXPECT_GT(ret[e], 12) << "env " << e;
        }
      } else if (goal_distance(e) >= HandOverEnv::kSuccessDistance) {
        held_since[e] = -1;
      } else if (held_since[e] < 0) {
        held_since[e] = t;
      }
    }
  }
  EXPECT_EQ(ended, kEnvs) << "one episode each";
  EXPECT_GE(held_catches, kMinHeldCatches) << "caught and held within both limits in " << held_catches << " of " << kEnvs;
  EXPECT_LT(flat_return, 6) << "the do-nothing return, against the held catches' (> 12)";
  EXPECT_EQ(env.physics_faults, 0);
}

TEST(HandOverEnv, TenThousandRandomEnvStepsStayFinite) {
  HandOverEnv env(small(64));
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<float> a(64 * 40);
  for (int i = 0; i < 160; ++i) {  // 64 envs x 160 steps = 10,240 env-steps
    for (float& x : a) x = u(rng);
    env.step(a);
    for (float x : env.obs) ASSERT_TRUE(std::isfinite(x));
    for (float x : env.reward) ASSERT_TRUE(std::isfinite(x));
  }
  EXPECT_EQ(env.physics_faults, 0);
  EXPECT_EQ(env.nan_actions, 0);
}

}  // namespace
}  // namespace safehands
