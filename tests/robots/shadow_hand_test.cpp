// The generated Shadow Hand URDFs against the reference facts (the OpenAI gym-robotics MJCF, docs/design.md §4):
// names, order and counts, actuators, couplings, masses, collision shapes and pairs, the
// zero-pose fingertip positions, the left hand's mirror edits, and a settled drive test.
#include <gtest/gtest.h>

#include <cmath>

#include "constraint/step.hpp"
#include "engine/algorithms.hpp"
#include "robots/shadow_hand.hpp"
#include "robots/urdf_loader.hpp"

namespace safehands {
namespace {

namespace sh = shadow_hand;

Model load_hand(sh::Side side, bool locked = false, const std::string& prefix = "") {
  ModelBuilder b;
  UrdfOptions opt;
  opt.prefix = prefix;
  add_urdf_file(b, sh::urdf_path(side, locked), opt);
  return b.compile();
}

TEST(ShadowHand, BodiesJointsAndActuatorsInReferenceOrder) {
  for (sh::Side side : {sh::Side::kRight, sh::Side::kLeft}) {
    const Model m = load_hand(side);
    ASSERT_EQ(m.nbody, 1 + sh::kBodies);
    for (int i = 0; i < sh::kBodies; ++i) EXPECT_EQ(m.body_name[1 + i], sh::kBodyNames[i]) << "body " << i;
    ASSERT_EQ(m.njnt, sh::kDofs);
    ASSERT_EQ(m.nv, sh::kDofs);
    for (int j = 0; j < sh::kDofs; ++j) {
      EXPECT_EQ(m.jnt_name[j], sh::kJointNames[j]);
      EXPECT_EQ(m.jnt_dofadr[j], j);
      EXPECT_EQ(m.jnt_type[j], JointType::kRevolute);
      EXPECT_TRUE(m.jnt_limited[j]);
      const bool wrist = j < 2;
      EXPECT_DOUBLE_EQ(m.dof_damping[j], wrist ? 0.5 : 0.1);
      EXPECT_DOUBLE_EQ(m.dof_armature[j], wrist ? 0.005 : 0.001);
      EXPECT_DOUBLE_EQ(m.dof_friction[j], 0.001);
    }
    ASSERT_EQ(m.nu, sh::kActuators);
    const double kp[20] = {5, 5, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1};
    const double effort[20] = {4.785, 2.175, 0.9, 0.9, 0.7245, 0.9, 0.9, 0.7245, 0.9, 0.9,
                               0.7245, 0.9, 0.9, 0.9, 0.7245, 2.3722, 1.45, 0.99, 0.99, 0.81};
    for (int u = 0; u < sh::kActuators; ++u) {
      EXPECT_EQ(m.actuator_dof[u], sh::kActuatedDofs[u]) << "actuator " << u;
      EXPECT_EQ(m.actuator_name[u], std::string("A_") + sh::kJointNames[sh::kActuatedDofs[u]]);
      EXPECT_DOUBLE_EQ(m.actuator_kp[u], kp[u]);
      EXPECT_DOUBLE_EQ(m.actuator_kd[u], 0.0) << "damping is the joint's, as in the reference";
      EXPECT_DOUBLE_EQ(m.actuator_effort_limit[u], effort[u]);
      // the ctrl range is the joint range
      const int j = m.actuator_jnt[u];
      EXPECT_DOUBLE_EQ(m.actuator_ctrlrange[u][0], m.jnt_range[j][0]);
      EXPECT_DOUBLE_EQ(m.actuator_ctrlrange[u][1], m.jnt_range[j][1]);
    }
    ASSERT_EQ(m.ncoupling, 4);
    for (int c = 0; c < 4; ++c) {
      EXPECT_EQ(m.coupling_follower_dof[c], 5 + 4 * c + (c == 3 ? 1 : 0));
      EXPECT_EQ(m.coupling_leader_dof[c], m.coupling_follower_dof[c] - 1);
      EXPECT_DOUBLE_EQ(m.coupling_follower_coef[c], 0.00705);
      EXPECT_DOUBLE_EQ(m.coupling_leader_coef[c], -0.00805);
    }
  }
}

TEST(ShadowHand, MassesAndCollisionShapes) {
  const Model m = load_hand(sh::Side::kRight);
  double total = 0, below_wrist = 0;
  for (int b = 1; b < m.nbody; ++b) {
    total += m.body_mass[b];
    if (b >= 3) below_wrist += m.body_mass[b];
  }
  EXPECT_NEAR(total, 5.011, 1e-12);
  EXPECT_NEAR(below_wrist, 0.911, 1e-12) << "moving mass below the wrist joint (reference 5)";
  // 16 capsules, 3 boxes + 2 one-millimetre boxes, 1 convex forearm hull
  int capsules = 0, boxes = 0, meshes = 0, fingertips = 0;
  for (int gi = 0; gi < m.ngeom; ++gi) {
    const GeomSpec g = m.geom_spec(gi);
    capsules += g.type == GeomType::kCapsule;
    boxes += g.type == GeomType::kBox;
    meshes += g.type == GeomType::kMesh;
    fingertips += g.tag == "fingertip";
    EXPECT_EQ(g.contype, 1u);
    EXPECT_EQ(g.conaffinity, 0u) << g.name << ": hands collide with objects only, and through the listed pairs";
  }
  EXPECT_EQ(capsules, 16);
  EXPECT_EQ(boxes, 5);
  EXPECT_EQ(meshes, 1);
  EXPECT_EQ(fingertips, 5);
  const GeomSpec distal = m.geom_spec(m.geom_id("C_ffdistal"));
  EXPECT_DOUBLE_EQ(distal.size[0], 0.00705);
  EXPECT_DOUBLE_EQ(distal.size[1], 0.012);
  // the hand's internal pairs: 18, frictionless; the only candidate pairs of a lone hand
  ASSERT_EQ(m.contact_pairs.size(), 18u);
  const ContactModel cm(m);
  EXPECT_EQ(cm.pairs.size(), 18u);
  for (const GeomPair& p : cm.pairs) EXPECT_EQ(p.friction, 0.0);
  // two hands never touch each other outside those pairs
  ModelBuilder b;
  UrdfOptions o0, o1;
  o0.prefix = "h0:";
  o1.prefix = "h1:";
  o1.base_pos = {0, -1, 0};
  add_urdf_file(b, sh::urdf_path(sh::Side::kRight), o0);
  add_urdf_file(b, sh::urdf_path(sh::Side::kRight), o1);
  const Model two = b.compile();
  EXPECT_EQ(ContactModel(two).pairs.size(), 36u);
}

// Zero-pose tip points in the forearm frame (reference 4, from MuJoCo's FK of the reference file).
TEST(ShadowHand, ZeroPoseFingertipsMatchTheReference) {
  const Model m = load_hand(sh::Side::kRight);
  Data<double> d(m, 1);
  forward_kinematics(m, d, 0);
  const double forearm_y = 0.01;  // the forearm frame sits at (0, 0.01, 0) in the mount
  const double expected[4][3] = {{0.033, 0, 0.481}, {0.011, 0, 0.485}, {-0.011, 0, 0.481}, {-0.034, 0, 0.474}};
  for (int f = 0; f < 4; ++f) {
    const int b = 1 + sh::kFingertipBodies[f];
    for (int k = 0; k < 3; ++k) {
      const double tip = d.xpos.get(0, 3 * b + k) + (k == 2 ? sh::kTipOffsets[f][2] : 0.0);
      EXPECT_NEAR(tip - (k == 1 ? forearm_y : 0.0), expected[f][k], 1e-9) << "finger " << f << " axis " << k;
    }
  }
  EXPECT_NEAR(d.xpos.get(0, 3 * (1 + sh::kPalmBody) + 2), 0.29, 1e-12);
}

TEST(ShadowHand, LeftHandCarriesTheReferenceMirrorEdits) {
  const Model r = load_hand(sh::Side::kRight), l = load_hand(sh::Side::kLeft);
  for (const char* k : {"ffknuckle", "mfknuckle", "rfknuckle"}) {
    const int br = r.body_id(k), bl = l.body_id(k);
    EXPECT_DOUBLE_EQ(l.body_pos[bl][0], -r.body_pos[br][0]) << k;
  }
  EXPECT_DOUBLE_EQ(l.body_pos[l.body_id("lfmetacarpal")][0], 0.047);
  const Vec3d thbase = l.body_pos[l.body_id("thbase")];
  EXPECT_DOUBLE_EQ(thbase[0], -0.036);
  EXPECT_DOUBLE_EQ(thbase[1], -0.009);
  EXPECT_DOUBLE_EQ(thbase[2], 0.029);
  for (const char* j : {"THJ2", "THJ1", "THJ0"})
    for (int k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(l.jnt_axis[l.joint_id(j)][k], -r.jnt_axis[r.joint_id(j)][k]) << j;
  const Model locked = load_hand(sh::Side::kLeft, true);
  const int lfj4 = locked.joint_id("LFJ4");
  EXPECT_DOUBLE_EQ(locked.jnt_range[lfj4][0], 0.0);
  EXPECT_DOUBLE_EQ(locked.jnt_range[lfj4][1], 0.0);
  EXPECT_DOUBLE_EQ(load_hand(sh::Side::kRight).jnt_range[r.joint_id("LFJ4")][1], 0.785);
}

// Fixed base, no gravity (the tasks' hands), targets inside the ranges: after 2 s the drives
// hold their targets within the friction-loss deadband, every J0 is inside its band, no fault.
TEST(ShadowHand, DrivesSettleOnTargetsWithTheFullStep) {
  ModelBuilder b;
  UrdfOptions opt;
  opt.gravity = false;
  add_urdf_file(b, sh::urdf_path(sh::Side::kRight), opt);
  const Model m = b.compile();
  const ContactModel cm(m);
  Data<double> d(m, 1);
  ContactData c(m, cm, 1);
  const double fraction[20] = {0.5, 0.5, 0.5, 0.4, 0.6, 0.5, 0.3, 0.5, 0.5, 0.2, 0.4,
                               0.3, 0.5, 0.4, 0.5, 0.5, 0.3, 0.5, 0.5, 0.5};
  for (int u = 0; u < m.nu; ++u) {
    const auto& r = m.actuator_ctrlrange[u];
    d.ctrl.set(0, u, r[0] + fraction[u] * (r[1] - r[0]));
  }
  for (int i = 0; i < 240; ++i) step(m, cm, d, c);
  EXPECT_EQ(c.total_faults(), 0);
  for (int u = 0; u < m.nu; ++u) {
    const int dof = m.actuator_dof[u];
    // a drive's static error is its friction loss over its gain, 1 mrad here; allow settling
    EXPECT_NEAR(d.qpos.get(0, dof), d.ctrl.get(0, u), 0.01) << m.actuator_name[u];
  }
  for (int k = 0; k < m.ncoupling; ++k) {
    const double band = 0.00705 * d.qpos.get(0, m.coupling_follower_dof[k]) - 0.00805 * d.qpos.get(0, m.coupling_leader_dof[k]);
    EXPECT_LE(std::abs(band), 0.001 + 2e-5) << "coupling " << k;
  }
}

}  // namespace
}  // namespace safehands
