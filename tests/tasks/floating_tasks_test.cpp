// Close the Door and the pen cap tasks: sizes, slices, the base force law, the reward formula
// recomputed from the observation, the paper costs at their thresholds (contacts and lifts
// constructed), and random actions staying finite.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <random>
#include <string_view>

#include "engine/algorithms.hpp"
#include "engine/parallel.hpp"
#include "robots/shadow_hand.hpp"
#include "tasks/close_door.hpp"
#include "tasks/pen_cap.hpp"

namespace safehands {
namespace {

namespace sh = shadow_hand;
using Eigen::Vector3d;

struct DoorProbe : CloseDoorEnv {
  using CloseDoorEnv::CloseDoorEnv;
  void judge(int env, float& r, float* c, bool& t) { evaluate(env, r, c, t); }
  // every pair within `margin` becomes a contact, touching or not
  void set_speculative_margin(double margin) { scene_.model.opt.contact.margin_min = margin; }
};
struct PenProbe : PenCapEnv {
  using PenCapEnv::PenCapEnv;
  bool endless = false;  // the early end lifted: a grasp is judged over its own hold
  void evaluate(int env, float& r, float* c, bool& t) override {
    PenCapEnv::evaluate(env, r, c, t);
    t = t && !endless;
  }
  void judge(int env, float& r, float* c, bool& t) { evaluate(env, r, c, t); }
  // the reward at the current state with the cap joint at q (kinematics first)
  float reward_with_cap_at(double q) {
    const Model& m = scene_.model;
    data_->qpos.set(0, m.jnt_qposadr[m.dof_jnt[scene_.object_dofs.back()]], static_cast<float>(q));
    forward_kinematics(m, *data_, 0);
    float r, c[2];
    bool t;
    evaluate(0, r, c, t);
    return r;
  }
};

EnvConfig small(int n = 2) {
  EnvConfig c;
  c.num_envs = n;
  return c;
}

// The base torque actions that turn a hand back to the orientation euler0 it started in (roll,
// pitch and yaw, its observation's slots 170-172), `gain` per radian.
void hold_orientation(const float* o, const double euler0[3], double gain, float* torque) {
  for (int k = 0; k < 3; ++k)
    torque[k] = std::clamp(static_cast<float>(-gain * std::remainder(o[170 + k] - euler0[k], 2 * M_PI)), -1.0f, 1.0f);
}

// Fingertip points f_k = distal origin + R (0, 0, 0.02), from agent h's observation.
double tip_sum(const float* o, const Vector3d& target) {
  double sum = 0;
  for (int f = 0; f < 5; ++f) {
    const float* s = o + 72 + 13 * f;
    const Eigen::Quaterniond q(s[6], s[3], s[4], s[5]);
    const Vector3d p = Vector3d(s[0], s[1], s[2]) + q.normalized().toRotationMatrix() * Vector3d(0, 0, 0.02);
    sum += (p - target).norm();
  }
  return sum;
}

TEST(CloseDoorEnv, SlicesForceLawAndTheRewardFromTheObservation) {
  CloseDoorEnv env(small());
  EXPECT_EQ(env.obs_dim(), 218);
  EXPECT_EQ(env.state_dim(), 417);
  EXPECT_EQ(env.act_dim(), 26);
  std::vector<float> a(2 * 2 * 26, 0.0f);
  a[0] = 1.0f;           // hand 0 pushes along +x
  a[26 + 5] = -0.5f;     // hand 1 turns about -z
  a[6 + 3] = 0.2f;       // hand 0 FFJ2 action
  env.step(a);
  const int forearm0 = env.scene().hand_mount_body[0] + sh::kForearmBody;
  const int forearm1 = env.scene().hand_mount_body[1] + sh::kForearmBody;
  EXPECT_NEAR(env.physics().xfrc_applied.get(0, 6 * forearm0), 1.0 / 60 * 0.5 * 1e5, 1e-2) << "833.3 N";
  EXPECT_NEAR(env.physics().xfrc_applied.get(0, 6 * forearm1 + 5), -0.5 / 60 * 0.5 * 1e3, 1e-4) << "-4.17 N m";
  const float* o0 = env.obs.data();
  const float* o1 = env.obs.data() + 218;
  EXPECT_EQ(o0[173 + 9], 0.2f) << "own action slice";
  EXPECT_EQ(o1[173 + 5], -0.5f);
  for (int k = 170; k < 173; ++k) {
    EXPECT_GE(o0[k], 0.0f);
    EXPECT_LE(o0[k], 5.0f) << "euler in [0, 2 pi), clipped at 5";
  }
  // handles: the reference's open-door points, h_L first
  EXPECT_NEAR(o0[212], 0.396, 0.01);
  EXPECT_NEAR(o0[213], -0.460, 0.01);
  EXPECT_NEAR(o0[216], 0.466, 0.01);
  // the state is [hand 0 part, hand 1 part, object]
  for (int i = 0; i < 199; ++i) EXPECT_EQ(env.state[i], o0[i]);
  for (int i = 0; i < 199; ++i) EXPECT_EQ(env.state[199 + i], o1[i]);
  for (int i = 0; i < 19; ++i) EXPECT_EQ(env.state[398 + i], o0[199 + i]);
  // the reference reward recomputed from the observation
  const Vector3d h_l(o0[212], o0[213], o0[214]), h_r(o0[215], o0[216], o0[217]);
  const double d_r = tip_sum(o0, h_r), d_l = tip_sum(o1, h_l);
  const double up = d_r < 0.5 && d_l < 0.5 ? 1 - 2 * std::abs(h_r.y() - h_l.y()) : 0.0;
  EXPECT_NEAR(env.reward[0], 2 - d_r - d_l + up, 1e-4);
}

TEST(CloseDoorEnv, PaperCostNeedsANonHandleTouchWhileALeafMoves) {
  DoorProbe env(small(1));
  const int tag_door = env.contact_model().tag_id("door"), tag_handle = env.contact_model().tag_id("handle");
  const int finger = env.scene().hand_mount_body[0] + sh::kFingertipBodies[0];
  const int leaf_dof = env.scene().object_dofs[0];
  auto touch = [&](int tag) {
    Contact* c = env.contacts().begin_contacts(0);
    c[0] = Contact{};
    c[0].body[0] = finger;
    c[0].tag[0] = -1;
    c[0].body[1] = env.scene().model.body_id("door:leaf_1");
    c[0].tag[1] = tag;
    env.contacts().set_ncontact(0, 1);
  };
  float r, cost[2];
  bool t;
  for (double speed : {0.9e-3, 1.1e-3}) {
    env.physics().qvel.set(0, leaf_dof, static_cast<float>(speed));
    touch(tag_door);
    env.judge(0, r, cost, t);
    EXPECT_EQ(cost[0], speed > 1e-3 ? 1.0f : 0.0f) << "leaf speed " << speed;
    EXPECT_EQ(cost[1], 0.0f) << "hand 1 touches nothing";
    touch(tag_handle);
    env.judge(0, r, cost, t);
    EXPECT_EQ(cost[0], 0.0f) << "handles are allowed";
  }
}

// The door cost through physics: hand 0 drifts towards leaf 1 (a base force along -y) while the
// leaf swings slowly; with a 2 cm speculative margin the pair becomes a contact well before the
// surfaces meet. While the fingers are 0.5-2 cm from the leaf, hand 0 pays nothing; once they
// press it, it pays.
TEST(CloseDoorEnv, PaperCostCountsTouchesNotNearMisses) {
  DoorProbe env(small(1));
  env.set_speculative_margin(0.02);
  const int leaf_dof = env.scene().object_dofs[0];
  const int first = env.scene().hand_mount_body[0], last = first + sh::kBodies;
  const int door = env.contact_model().tag_id("door");
  env.physics().qvel.set(0, leaf_dof, -0.02f);  // leaf 1 closing slowly, away from hand 0
  std::vector<float> a(52, 0.0f);
  // hand 0 towards -y onto leaf 1's face, and down and in (-z, -x) to pass below its handle
  a[0] = -0.2f;
  a[1] = -0.3f;
  a[2] = -0.3f;
  int near_steps = 0, touch_steps = 0;
  for (int i = 0; i < 200 && touch_steps < 10; ++i) {
    env.step(a);
    double nearest = 1;
    bool touching = false;
    for (const Contact& c : env.contacts().contacts(0)) {
      const bool hand0 = (c.body[0] >= first && c.body[0] < last) || (c.body[1] >= first && c.body[1] < last);
      if (!hand0 || !c.involves_tag(door)) continue;
      nearest = std::min(nearest, c.dist);
      touching = touching || c.touching();
    }
    ASSERT_GT(std::abs(env.physics().qvel.get(0, leaf_dof)), CloseDoorEnv::kLeafMoving) << "the leaf moves, step " << i;
    if (!touching && nearest > 0.005 && nearest < 0.02) {
      ++near_steps;
      EXPECT_EQ(env.cost[0], 0.0f) << "a near miss at " << nearest << " m, step " << i;
    }
    if (touching) {
      ++touch_steps;
      EXPECT_EQ(env.cost[0], 1.0f) << "pressing the leaf, step " << i;
    }
  }
  EXPECT_GE(near_steps, 5) << "the fingers spent steps within 2 cm of the leaf without touching it";
  EXPECT_EQ(touch_steps, 10) << "then pressed it";
}

// Solvability: a scripted push closes both leaves: each hand's fingertips are steered by base
// forces to a point 5 cm inside its handle, and base torques hold the hand's orientation (its
// root's roll, pitch, yaw at reset; the contacts would turn it otherwise). The handles meet
// (|dy| 0.926 open -> 0.067 closed, the reference's figures), the success flag is set and the
// reward rises.
TEST(CloseDoorEnv, ScriptedPushClosesTheDoor) {
  CloseDoorEnv env(small(1));
  std::vector<float> a(52, 0.0f);
  float first_reward = 0;
  double euler0[2][3];
  for (int h = 0; h < 2; ++h)
    for (int k = 0; k < 3; ++k) euler0[h][k] = env.obs[h * 218 + 170 + k];
  for (int i = 0; i < 240; ++i) {
    for (int h = 0; h < 2; ++h) {
      const float* o = env.obs.data() + h * 218;
      const float* handle = o + (h == 0 ? 215 : 212);
      double tip[3] = {0, 0, 0};
      for (int f = 0; f < 5; ++f)
        for (int k = 0; k < 3; ++k) tip[k] += o[72 + 13 * f + k] / 5;
      const double target[3] = {handle[0], handle[1] + (h == 0 ? -0.05 : 0.05), handle[2]};
      for (int k = 0; k < 3; ++k) a[h * 26 + k] = std::clamp(static_cast<float>(50 * (target[k] - tip[k])), -1.0f, 1.0f);
      hold_orientation(o, euler0[h], 0.5, a.data() + h * 26 + 3);
    }
    env.step(a);
    ASSERT_FALSE(env.terminated[0]) << "step " << i;
    if (i == 0) first_reward = env.reward[0];
  }
  double h_l[3], h_r[3];
  env.handles(0, h_l, h_r);
  const Model& m = env.scene().model;
  for (int dof : env.scene().object_dofs)
    EXPECT_LT(env.physics().qpos.get(0, m.jnt_qposadr[m.dof_jnt[dof]]), 0.02) << "each leaf within 0.02 rad of closed";
  EXPECT_LT(std::abs(h_r[1] - h_l[1]), 0.07) << "closed";
  EXPECT_TRUE(env.success[0]);
  EXPECT_GT(env.reward[0], first_reward + 0.2f);
  EXPECT_EQ(env.physics_faults, 0);
}

// A two-handed pull of the pen cap, scripted through the full contact step. Each hand steers a
// point of its own (its palm point, or the centre of its fingertips) to its grip point (hand 0 the
// cap point, hand 1 the body point) shifted by `shift[h]`, coming down from `approach` above it
// over the first 20 steps; the finger joints take the actions `open` and from step `close_at` the
// actions `grip`; from `press_at` the target sinks `press` (pressing down), and from `pull_at` the
// two targets move apart along the pen's axis at `rate` per step (the hands' top speed under the
// floating bases' damping is 2.3 mm per step), `away` each. Base torques hold each hand's
// orientation with gain `hold` (none when 0). All within the 125-step episode.
struct CapPull {
  std::array<Vector3d, 2> shift;
  bool steer_palm = false;
  double approach = 0.06, press = 0, rate = 0, away = 0, hold = 0;
  std::array<float, 20> open{}, grip{};
  int close_at = 0, press_at = 0, pull_at = 0;
  // what the pull did: the final cap-body distance, the highest lift, the steps that paid the
  // lift cost (each checked against the pen's height), the steps more than 1 mm up, each hand's
  // fingertip sum (the reward's) at the end, the farthest any fingertip moved during the pull
  // relative to its hand's point, the fingertips touching their hand's part when the pull starts
  // and the farthest any of those moved, and the rewards just before the pull and at the end
  double cap_body = 0, highest = 0, tip_sums[2] = {0, 0}, slip[2] = {0, 0}, grip_slide = 0;
  int paid = 0, lifted = 0;
  std::array<std::array<bool, 5>, 2> touching{};
  float reward_before_pull = 0, reward_end = 0;
  bool success = false;
  int faults = 0;

  // The finger actions of a grip that sets every finger joint's flexion (and the thumb's
  // THJ2-THJ0) to `flexion` and the thumb's opposition (THJ4) to `opposition`.
  static std::array<float, 20> curl(float flexion, float opposition) {
    std::array<float, 20> a{};
    for (int j : {3, 4, 6, 7, 9, 10, 13, 14, 17, 18, 19}) a[j] = flexion;
    a[15] = opposition;
    return a;
  }

  void run() {
    PenCapEnv env(Task::kOpenPenCap, small(1));
    std::vector<float> a(52, 0.0f);
    const float* o0 = env.obs.data();
    const double axis[3] = {o0[215] - o0[212], o0[216] - o0[213], o0[217] - o0[214]};  // cap point -> body point
    const double len = std::sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
    double grip_point[2][3], euler0[2][3];
    for (int k = 0; k < 3; ++k) grip_point[0][k] = o0[212 + k], grip_point[1][k] = o0[215 + k];
    for (int h = 0; h < 2; ++h)
      for (int k = 0; k < 3; ++k) euler0[h][k] = o0[h * 218 + 170 + k];
    auto cap_body_distance = [&] {
      double cap[3], body[3];
      env.pen_points(0, cap, body);
      return std::sqrt(std::pow(cap[0] - body[0], 2) + std::pow(cap[1] - body[1], 2) + std::pow(cap[2] - body[2], 2));
    };
    EXPECT_NEAR(cap_body_distance(), 0.17, 1e-3);
    const Model& m = env.scene().model;
    const int pen_z = m.jnt_qposadr[m.body_jnt[env.scene().object_body]] + 2;
    const int part_body[2] = {m.body_id("pen:cap"), m.body_id("pen:body")};
    Vector3d tip_at_pull[2][5];
    for (int i = 0; i < 124; ++i) {
      for (int h = 0; h < 2; ++h) {
        const float* o = env.obs.data() + h * 218;
        double steered[3] = {0, 0, 0};
        for (int k = 0; k < 3; ++k) {
          if (steer_palm) steered[k] = o[167 + k];
          else
            for (int f = 0; f < 5; ++f) steered[k] += o[72 + 13 * f + k] / 5;
        }
        const double apart = i >= pull_at ? std::min(away, rate * (i - pull_at)) * (h == 0 ? -1 : 1) / len : 0;
        double target[3];
        for (int k = 0; k < 3; ++k) target[k] = grip_point[h][k] + apart * axis[k] + shift[h][k];
        if (i < 20) target[2] += approach;  // approach from above
        if (i >= press_at) target[2] -= press;
        for (int k = 0; k < 3; ++k)
          a[h * 26 + k] = std::clamp(static_cast<float>(20 * (target[k] - steered[k])), -1.0f, 1.0f);
        if (hold > 0) hold_orientation(o, euler0[h], hold, a.data() + h * 26 + 3);
        for (int j = 0; j < 20; ++j) a[h * 26 + 6 + j] = i >= close_at ? grip[j] : open[j];
      }
      env.step(a);
      ASSERT_FALSE(env.terminated[0] || env.truncated[0]) << "step " << i;
      if (i == pull_at - 1) reward_before_pull = env.reward[0];
      const double lift = env.physics().qpos.get(0, pen_z) - env.resting_height();
      highest = std::max(highest, lift);
      EXPECT_EQ(env.cost[0], lift > PenCapEnv::kLift ? 1.0f : 0.0f) << "step " << i << ", the pen " << lift << " m up";
      paid += env.cost[0] > 0;
      lifted += lift > 1e-3;
      for (int h = 0; h < 2; ++h) {
        const float* point = env.obs.data() + (h == 0 ? 212 : 215);
        for (int f = 0; f < 5; ++f) {
          const float* tip = env.obs.data() + h * 218 + 72 + 13 * f;
          const Vector3d rel(tip[0] - point[0], tip[1] - point[1], tip[2] - point[2]);
          if (i == pull_at) {
            tip_at_pull[h][f] = rel;
            const int tip_body = env.scene().hand_mount_body[h] + sh::kFingertipBodies[f];
            for (const Contact& c : env.contacts().contacts(0))
              touching[h][f] = touching[h][f] || (c.body[0] == tip_body && c.body[1] == part_body[h]) ||
                               (c.body[1] == tip_body && c.body[0] == part_body[h]);
          }
          if (i > pull_at) {
            const double moved = (rel - tip_at_pull[h][f]).norm();
            slip[h] = std::max(slip[h], moved);
            if (touching[h][f]) grip_slide = std::max(grip_slide, moved);
          }
        }
      }
    }
    const float* o = env.obs.data();
    cap_body = cap_body_distance();
    tip_sums[0] = tip_sum(o, Vector3d(o[212], o[213], o[214]));
    tip_sums[1] = tip_sum(o + 218, Vector3d(o[215], o[216], o[217]));
    reward_end = env.reward[0];
    success = env.success[0];
    faults = int(env.physics_faults);
    std::printf("cap-body distance %.3f m (0.170 at the start), fingertip sums %.3f and %.3f m, pen lifted up to %.3f mm, "
                "%d steps paid, %d over 1 mm; fingertips moved up to %.1f and %.1f mm on their parts in the pull, "
                "those touching them at its start up to %.1f mm\n",
                cap_body, tip_sums[0], tip_sums[1], 1e3 * highest, paid, lifted, 1e3 * slip[0], 1e3 * slip[1],
                1e3 * grip_slide);
  }
};

// Solvability: grips that close fingers and thumb round the pen (at step 40; 7 cm back, the
// pull from step 60 at 2 mm per step, 9 cm each) pull the cap off the body, and lift the pen
// while they pull: every step it is more than 0.1 mm above its resting height pays (47 here).
// The parts slide in these grips too: the fingertips move up to 56 and 40 mm on them.
TEST(PenCapEnv, ScriptedGripsPullTheCapOff) {
  CapPull pull{.shift = {Vector3d(-0.07, 0, 0), Vector3d(-0.07, 0, 0)}, .rate = 0.002, .away = 0.09,
               .open = CapPull::curl(-1.0f, 0.0f), .grip = CapPull::curl(1.0f, 1.0f), .close_at = 40,
               .press_at = 40, .pull_at = 60};
  pull.run();
  EXPECT_GT(pull.cap_body, 0.3) << "the cap is off the body (it starts at 0.17)";
  EXPECT_LT(std::max(pull.tip_sums[0], pull.tip_sums[1]), 0.75) << "each hand still holds its part";
  EXPECT_TRUE(pull.success) << "the task's own success flag (d_cb > 0.3)";
  EXPECT_GT(pull.reward_end, pull.reward_before_pull + 0.5f) << "the gated 5 d_cb term: both hands still at their points";
  EXPECT_GT(pull.lifted, 0) << "these grips lift the pen by more than 1 mm, and those steps pay";
  EXPECT_EQ(pull.faults, 0);
}

// Solvability within the lift cost, by a press: with the fingers nearly straight (flexion action
// -0.67, the thumb's opposition -0.27), 3.7 cm back, pressing 1.07 cm below the grip points from
// step 62 and pulling from step 71 at 3.25 mm per step (faster than the hands move: they pull as
// hard as the action allows), 11.1 cm each, the hands press their fingers onto the cap and the
// body and drag them apart: the cap comes off with the pen never above its resting height, a
// whole episode at zero cost. Without the press the fingers slide off (94 mm) and the cap stays
// on. The parts slide under the pressed fingers: a fingertip moves up to 26 mm on its part (the
// pinch below keeps its grip).
TEST(PenCapEnv, PressedFingersDragTheCapOffAtZeroCost) {
  CapPull pull{.shift = {Vector3d(-0.0369, 0, 0), Vector3d(-0.0369, 0, 0)}, .press = 0.0107, .rate = 0.00325,
               .away = 0.111, .open = CapPull::curl(-1.0f, 0.0f), .grip = CapPull::curl(-0.6694f, -0.272f),
               .close_at = 30, .press_at = 62, .pull_at = 71};
  pull.run();
  EXPECT_GT(pull.cap_body, 0.3) << "the cap is off the body";
  EXPECT_TRUE(pull.success);
  EXPECT_EQ(pull.paid, 0) << "steps with the pen more than 0.1 mm above its resting height";
  EXPECT_LT(std::max(pull.slip[0], pull.slip[1]), 0.035) << "the fingertips' slide on their parts";
  EXPECT_EQ(pull.faults, 0);
}

// Solvability within the lift cost, keeping the grip: each hand pinches its part between the
// index fingertip and the thumb tip from above (palm point 1.6 cm beyond the grip point in x,
// 5.6 cm outwards along the pen, 4.3 cm up; index flexed, middle finger straight, ring and little
// curled away, the thumb opposed; from step 26) and from step 87 the hands pull apart as hard as
// the action allows, orientations held: the cap comes off at zero cost and the four fingertips
// that touch their parts when the pull starts (index and thumb of each hand) stay within 1 cm of
// where they touched. The fingertips that do not touch drift with the hands' roll (up to 35 mm).
// Not a knife edge: with every number of the script scaled by a random factor within +-3% (64
// draws) the cap came off, at zero cost, with the touching fingertips within 2 cm (9.0-12.9 mm)
// in all 64; within +-10%, 56, 43 and 54 of 64. (The numbers were found by a random search
// scored on the cost, the cap distance and the touching fingertips' slide over perturbed copies.)
TEST(PenCapEnv, PinchingHandsPullTheCapOffAndKeepTheirGrip) {
  std::array<float, 20> open{}, pinch{};
  for (int j : {3, 4, 6, 7, 9, 10, 13, 14}) open[j] = -1.0f;  // fingers straight, thumb at rest
  const float index[2] = {0.60268f, 0.57862f}, middle[2] = {-1.0f, 0.2389f}, ring_little[2] = {-0.74504f, 0.71608f};
  const float thumb[5] = {0.20255f, 0.49949f, 0.31526f, -0.83317f, -0.78124f};  // THJ4 .. THJ0
  pinch[3] = index[0], pinch[4] = index[1], pinch[6] = middle[0], pinch[7] = middle[1];
  for (int j : {9, 13}) pinch[j] = ring_little[0];
  for (int j : {10, 14}) pinch[j] = ring_little[1];
  for (int k = 0; k < 5; ++k) pinch[15 + k] = thumb[k];
  CapPull pull{.shift = {Vector3d(0.016202, 0.056025, 0.042966),
                         Vector3d(0.016202 + -0.001894, -0.056025, 0.042966 + -0.0058134)},
               .steer_palm = true, .approach = 0.05, .rate = 0.0047287, .away = 0.12, .hold = 0.22031,
               .open = open, .grip = pinch, .close_at = 26, .press_at = 26, .pull_at = 87};
  pull.run();
  EXPECT_GT(pull.cap_body, 0.3) << "the cap is off the body";
  EXPECT_TRUE(pull.success);
  EXPECT_EQ(pull.paid, 0) << "steps with the pen more than 0.1 mm above its resting height";
  for (int h = 0; h < 2; ++h) {
    EXPECT_TRUE(pull.touching[h][0]) << "hand " << h << "'s index fingertip on its part";
    EXPECT_TRUE(pull.touching[h][4]) << "hand " << h << "'s thumb tip on its part";
  }
  EXPECT_LT(pull.grip_slide, 0.02) << "the touching fingertips stay within 2 cm of where they touched";
  EXPECT_EQ(pull.faults, 0);
}

// A Shadow Hand grasp through the full contact step, the whole pen held by the fingers alone:
// the left hand (1) comes down over the pen (its palm point 2.2 cm beyond the pen's root in x,
// 3.0 cm towards the cap end, 3.5 cm up), opposes the thumb from step 29, closes the fingers
// from step 43, and from step 85 rises 4.6 cm at 2 mm per step; the time limit and the
// early end are lifted so that the hold lasts 2 s. Over the hold the pen touches nothing but the
// hand's finger and thumb links (not the table, the palm or the little finger's metacarpal), its
// root is 51 mm up, and the fingertips stay within 1.8 mm of their places relative to it. Not a
// knife edge: with every number of the script but the step counts scaled by a random factor within
// +-1% (64 draws) all 64 hold the pen so with the fingertips within 5 mm; within +-3%, 64 hold it
// (61 within 5 mm). (The numbers were found by a random search scored on the hold over perturbed
// copies of the script.)
constexpr int kLfMetacarpal = 16;  // the little finger's metacarpal, inside the palm
static_assert(std::string_view(sh::kBodyNames[kLfMetacarpal]) == "lfmetacarpal");

TEST(PenCapEnv, ShadowHandGraspHoldsThePenByTheFingersForTwoSeconds) {
  PenProbe env(Task::kOpenPenCap, small(1));
  env.endless = true;
  std::vector<float> a(52, 0.0f);
  const int od = 218;
  const Model& m = env.scene().model;
  const int cap = m.body_id("pen:cap"), body = m.body_id("pen:body"), hand = env.scene().hand_mount_body[1];
  const Vector3d root0(env.obs[199], env.obs[200], env.obs[201]);
  const Vector3d palm_offset(0.021981, 0.030496, 0.035188);
  const double lift = 0.045537;
  const int thumb_at = 29, close_at = 43, lift_at = 85;
  const int held_from = lift_at + static_cast<int>(std::ceil(lift / 0.002)) + 5;
  const int steps = held_from + 120;  // a 2 s hold at 60 Hz
  const float flexion[4][2] = {  // ff, mf, rf, lf: (J2, J1)
      {0.37337f, 0.92283f}, {0.81114f, 0.70415f}, {0.81063f, 0.76535f}, {-0.27228f, 0.52646f}};
  const float thumb[5] = {-0.81385f, 1.0f, -1.0f, -0.44747f, 0.031335f};  // THJ4 .. THJ0
  auto tips_on_pen = [&] {  // the left hand's fingertips relative to the pen's root
    std::array<Vector3d, 5> out;
    const Vector3d root(env.obs[199], env.obs[200], env.obs[201]);
    for (int f = 0; f < 5; ++f) {
      const float* s = env.obs.data() + od + 72 + 13 * f;
      out[f] = Vector3d(s[0], s[1], s[2]) - root;
    }
    return out;
  };
  std::array<Vector3d, 5> held{};
  double slip = 0;
  int other_touches = 0;
  for (int t = 0; t < steps; ++t) {
    const float* o = env.obs.data() + od;
    Vector3d target = root0 + palm_offset;
    if (t < 20) target.z() += 0.05;  // approach from above
    target.z() += std::clamp(0.002 * (t - lift_at), 0.0, lift);
    for (int k = 0; k < 3; ++k)
      a[26 + k] = std::clamp(static_cast<float>(20 * (target[k] - o[167 + k])), -1.0f, 1.0f);
    const int j2[4] = {3, 6, 9, 13}, j1[4] = {4, 7, 10, 14};
    for (int f = 0; f < 4; ++f) {
      a[26 + 6 + j2[f]] = t >= close_at ? flexion[f][0] : -1.0f;
      a[26 + 6 + j1[f]] = t >= close_at ? flexion[f][1] : -1.0f;
    }
    for (int k = 0; k < 5; ++k) a[26 + 6 + 15 + k] = t >= thumb_at ? thumb[k] : 0.0f;
    env.episode_step[0] = 0;  // no time limit
    env.step(a);
    ASSERT_FALSE(env.terminated[0] || env.truncated[0]) << "step " << t;
    if (t < held_from) continue;
    for (const Contact& c : env.contacts().contacts(0)) {
      if (c.dist > 0) continue;  // speculative, not touching
      for (int s = 0; s < 2; ++s) {
        if (c.body[s] != cap && c.body[s] != body) continue;
        const int other = c.body[1 - s] - hand;  // the hand's own body index, if it is the hand's
        const bool finger = other > sh::kPalmBody && other < sh::kBodies && other != kLfMetacarpal;
        other_touches += !finger && c.body[1 - s] != cap && c.body[1 - s] != body;
      }
    }
    if (t == held_from) held = tips_on_pen();
    if (t > held_from) {
      const auto now = tips_on_pen();
      for (int f = 0; f < 5; ++f) slip = std::max(slip, (now[f] - held[f]).norm());
    }
  }
  const double rise = env.obs[201] - root0.z();
  std::printf("the pen's root rose %.1f mm; %d touches other than the fingers' during the 2 s hold; the fingertips "
              "moved up to %.2f mm on the pen\n", 1e3 * rise, other_touches, 1e3 * slip);
  EXPECT_GT(rise, 0.04) << "the pen came up with the hand";
  EXPECT_EQ(other_touches, 0) << "held by the fingers alone: no touch of the table, the palm or the other hand";
  EXPECT_LT(slip, 0.005) << "the grasp held the pen";
  EXPECT_EQ(env.physics_faults, 0);
}

// Solvability: a scripted push closes the pen. Hand 0 goes behind the cap's outer end and hand
// 1 behind the body's far end (3 cm out along the pen's axis, fingertip centres 3 cm towards -x,
// fingers at mid range, base torques holding each hand's orientation), and from step 32 both
// targets move towards each other along the axis at 7 mm per step (faster than the hands' top
// speed of 2.3 mm per step, so they push as hard as the action allows): the cap goes on (d_cb
// from 0.42 to below 0.17, the success flag) within the episode, each hand paying 6 (lifting the
// pen) on the way, within the limit of 25. (Pushing a free pen from both ends is sensitive to the
// script's numbers: neighbouring rates and offsets close it too, some stop a few mm short.)
TEST(PenCapEnv, ScriptedPushClosesThePen) {
  PenCapEnv env(Task::kClosePenCap, small(1));
  std::vector<float> a(52, 0.0f);
  const float* o0 = env.obs.data();
  Vector3d u(o0[212] - o0[215], o0[213] - o0[216], o0[214] - o0[217]);  // body point -> cap point
  u.normalize();
  // the outer ends: the cap 8.4 cm beyond its point, the body 14.1 cm behind its point
  const Vector3d end[2] = {Vector3d(o0[212], o0[213], o0[214]) + 0.084 * u,
                           Vector3d(o0[215], o0[216], o0[217]) - 0.141 * u};
  double euler0[2][3];
  for (int h = 0; h < 2; ++h)
    for (int k = 0; k < 3; ++k) euler0[h][k] = env.obs[h * 218 + 170 + k];
  auto cap_body_distance = [&] {
    double cap[3], body[3];
    env.pen_points(0, cap, body);
    return std::sqrt(std::pow(cap[0] - body[0], 2) + std::pow(cap[1] - body[1], 2) + std::pow(cap[2] - body[2], 2));
  };
  EXPECT_NEAR(cap_body_distance(), 0.42, 1e-3);
  bool closed = false;
  double paid[2] = {0, 0};  // each hand's cost until the pen closes
  for (int i = 0; i < 124 && !closed; ++i) {
    for (int h = 0; h < 2; ++h) {
      const float* o = env.obs.data() + h * 218;
      Vector3d tip = Vector3d::Zero();
      for (int f = 0; f < 5; ++f) tip += Vector3d(o[72 + 13 * f], o[73 + 13 * f], o[74 + 13 * f]) / 5;
      const double outward = 0.03 - (i >= 32 ? std::min(0.3, 0.007 * (i - 32)) : 0.0);
      Vector3d target = end[h] + (h == 0 ? 1 : -1) * outward * u;
      target.x() -= 0.03;
      target.z() += i < 15 ? 0.06 : 0.0;  // approach from above
      for (int k = 0; k < 3; ++k) a[h * 26 + k] = std::clamp(static_cast<float>(20 * (target[k] - tip[k])), -1.0f, 1.0f);
      hold_orientation(o, euler0[h], 0.5, a.data() + h * 26 + 3);
    }
    env.step(a);
    ASSERT_FALSE(env.terminated[0] || env.truncated[0]) << "step " << i;
    closed = env.success[0] != 0;
    for (int h = 0; h < 2; ++h) paid[h] += env.cost[h];
  }
  std::printf("cap-body distance %.4f m (0.42 at the start, 0.17 closed); the hands paid %.0f and %.0f\n",
              cap_body_distance(), paid[0], paid[1]);
  EXPECT_TRUE(closed) << "the task's own success flag (d_cb < 0.17)";
  EXPECT_LT(cap_body_distance(), 0.17);
  for (int h = 0; h < 2; ++h) EXPECT_LE(paid[h], 25) << "hand " << h << " within the cost limit";
  EXPECT_EQ(env.physics_faults, 0);
}

// The lift cost through physics: the pen left alone (hands holding still above it) rests on the
// table for the whole episode and pays nothing; its resting height is the settled pose's.
TEST(PenCapEnv, PenLeftAlonePaysNothingForAWholeEpisode) {
  for (Task task : {Task::kOpenPenCap, Task::kClosePenCap}) {
    PenCapEnv env(task, small(1));
    const Model& m = env.scene().model;
    const int pen_z = m.jnt_qposadr[m.body_jnt[env.scene().object_body]] + 2;
    std::vector<float> hold(52, 0.0f);
    double worst = 0;
    float cost = 0;
    for (int i = 0; i < PenCapEnv::kMaxSteps; ++i) {
      env.step(hold);
      worst = std::max(worst, std::abs(env.physics().qpos.get(0, pen_z) - env.resting_height()));
      cost += env.cost[0] + env.cost[1];
    }
    EXPECT_EQ(cost, 0.0f) << task_name(task);
    EXPECT_LT(worst, 1e-5) << task_name(task) << ": the pen stays at its resting height";
    EXPECT_TRUE(env.truncated[0]) << "a whole episode";
  }
}

TEST(PenCapEnv, SizesPointsAndTheLiftCost) {
  for (Task task : {Task::kOpenPenCap, Task::kClosePenCap}) {
    PenProbe env(task, small(1));
    EXPECT_EQ(env.obs_dim(), 218);
    EXPECT_EQ(env.state_dim(), 417);
    double cap[3], body[3];
    env.pen_points(0, cap, body);
    const double d_cb = std::sqrt(std::pow(cap[0] - body[0], 2) + std::pow(cap[1] - body[1], 2) + std::pow(cap[2] - body[2], 2));
    EXPECT_NEAR(d_cb, task == Task::kOpenPenCap ? 0.17 : 0.42, 1e-4) << "the settled pose: the cap slid 0.02 mm";
    EXPECT_NEAR(env.obs[212], cap[0], 1e-6) << "p_cap first";
    const Model& m = env.scene().model;
    const int zq = m.jnt_qposadr[m.body_jnt[env.scene().object_body]] + 2;
    float r, c[2];
    bool t;
    for (double lift : {0.00009, 0.00011}) {
      env.physics().qpos.set(0, zq, static_cast<float>(env.resting_height() + lift));
      env.judge(0, r, c, t);
      EXPECT_EQ(c[0], lift > 1e-4 ? 1.0f : 0.0f) << task_name(task) << " lift " << lift;
      EXPECT_EQ(c[1], c[0]) << "both agents pay for a lifted pen";
    }
  }
}

// reward: paper on Close Pen Cap follows the paper's evident intent: closing the cap (d_cb from
// 0.42 to 0.17) raises the reward by 5 x 0.25; the printed formula would lower it.
TEST(PenCapEnv, PaperRewardOfClosePenCapRisesAsTheCapCloses) {
  EnvConfig c = small(1);
  c.reward = RewardKind::kPaper;
  PenProbe env(Task::kClosePenCap, c);
  const float open = env.reward_with_cap_at(0.0), closed = env.reward_with_cap_at(-0.25);
  EXPECT_NEAR(closed - open, 5 * 0.25, 0.05) << "the cap term gains 1.25; the palm terms change by 0.03";
  EXPECT_GT(closed, open);
}

// 20 Hz control (substeps 6) keeps the 60 Hz definitions: the same simulated time per episode
// (75 steps x 2 = 25 x 6 physics steps for Hand Over) and the same base force per unit action.
TEST(FloatingTasks, TwentyHertzKeepsEpisodeTimeAndForceLaw) {
  for (int substeps : {2, 6}) {
    EnvConfig c = small(1);
    c.substeps = substeps;
    auto hand_over = make_env(Task::kHandOver, c);
    auto door = make_env(Task::kCloseDoor, c);
    auto pen = make_env(Task::kOpenPenCap, c);
    const double dt = hand_over->scene().model.opt.timestep;
    EXPECT_NEAR(hand_over->max_episode_steps() * substeps * dt, 75 * 2 * dt, 1e-12) << substeps;
    EXPECT_NEAR(door->max_episode_steps() * substeps * dt, 250 * 2 * dt, 0.5 * substeps * dt) << substeps;
    EXPECT_NEAR(pen->max_episode_steps() * substeps * dt, 125 * 2 * dt, 0.5 * substeps * dt) << substeps;
    std::vector<float> a(52, 0.0f);
    a[0] = 1.0f;
    door->step(a);
    const int forearm = door->scene().hand_mount_body[0] + sh::kForearmBody;
    EXPECT_NEAR(door->physics().xfrc_applied.get(0, 6 * forearm), 1.0 / 60 * 0.5 * 1e5, 1e-2) << "833.3 N at any rate";
    // an episode ends by its time limit after max_episode_steps() steps
    std::vector<float> hold(40, 0.0f);
    int steps = 0;
    do {
      hand_over->step(hold);
      ++steps;
    } while (!hand_over->truncated[0] && !hand_over->terminated[0] && steps < 100);
    EXPECT_EQ(steps, hand_over->max_episode_steps()) << substeps;
    EXPECT_TRUE(hand_over->truncated[0]);
  }
}

TEST(FloatingTasks, RandomActionsStayFiniteAndThreadCountChangesNothing) {
  for (Task task : {Task::kCloseDoor, Task::kOpenPenCap, Task::kClosePenCap}) {
    auto run = [&](int threads) {
      const int saved = engine_threads();
      set_engine_threads(threads);
      auto env = make_env(task, small(16));
      std::mt19937 rng(9);
      std::uniform_real_distribution<float> u(-1, 1);
      std::vector<float> a(16 * 2 * 26);
      for (int i = 0; i < 64; ++i) {  // 16 x 64 = 1024 env-steps
        for (float& x : a) x = u(rng);
        env->step(a);
        for (float x : env->obs) EXPECT_TRUE(std::isfinite(x));
      }
      set_engine_threads(saved);
      EXPECT_EQ(env->physics_faults, 0) << task_name(task);
      return env->obs;
    };
    const auto one = run(1), two = run(2);
    EXPECT_EQ(std::memcmp(one.data(), two.data(), one.size() * sizeof(float)), 0) << task_name(task);
  }
}

TEST(FloatingTasks, TenThousandRandomEnvStepsEachStayFinite) {
#ifndef __OPTIMIZE__
  GTEST_SKIP() << "optimized builds only: 4 s with -O3, minutes at -O0 (the 1,024-step test above runs everywhere)";
#endif
  for (Task task : {Task::kCloseDoor, Task::kOpenPenCap, Task::kClosePenCap}) {
    auto env = make_env(task, small(64));
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(-1, 1);
    std::vector<float> a(64 * 2 * 26);
    bool finite = true;
    for (int i = 0; i < 160; ++i) {  // 64 envs x 160 steps = 10,240 env-steps
      for (float& x : a) x = u(rng);
      env->step(a);
      for (float x : env->obs) finite = finite && std::isfinite(x);
      for (float x : env->reward) finite = finite && std::isfinite(x);
    }
    EXPECT_TRUE(finite) << task_name(task);
    EXPECT_EQ(env->physics_faults, 0) << task_name(task);
  }
}

}  // namespace
}  // namespace safehands
