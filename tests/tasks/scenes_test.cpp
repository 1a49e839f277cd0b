// The four task scenes at their reference poses: sizes and indices, where the palms, fingertips,
// handles and pen points land (against the world coordinates the reference's poses give), and a
// second of the full step at the reset state without faults.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "constraint/step.hpp"
#include "engine/algorithms.hpp"
#include "robots/shadow_hand.hpp"
#include "tasks/scenes.hpp"

namespace safehands {
namespace {

namespace sh = shadow_hand;
using Eigen::Vector3d;

struct Posed {
  Data<double> d;
  const Model& m;
  explicit Posed(const Scene& s) : d(s.model, 1), m(s.model) {
    for (int i = 0; i < m.nq; ++i) d.qpos.set(0, i, s.qpos_initial[i]);
    forward_kinematics(m, d, 0);
  }
  Vector3d pos(int body) const { return {d.xpos.get(0, 3 * body), d.xpos.get(0, 3 * body + 1), d.xpos.get(0, 3 * body + 2)}; }
  Eigen::Matrix3d rot(int body) const {
    Eigen::Matrix3d R;
    for (int i = 0; i < 9; ++i) R(i / 3, i % 3) = d.xmat.get(0, 9 * body + i);
    return R;
  }
  Vector3d point(int body, const Vector3d& local) const { return pos(body) + rot(body) * local; }
  int body(const std::string& name) const { return m.body_id(name); }
};

void expect_near(const Vector3d& a, const Vector3d& b, double tol, const std::string& what) {
  EXPECT_LT((a - b).norm(), tol) << what << ": (" << a.transpose() << ") vs reference (" << b.transpose() << ")";
}

TEST(Scenes, SizesAndIndices) {
  for (Task t : {Task::kHandOver, Task::kCloseDoor, Task::kOpenPenCap, Task::kClosePenCap}) {
    const Scene s = build_scene(t);
    const Model& m = s.model;
    const bool floating = t != Task::kHandOver;
    EXPECT_EQ(m.nu, 2 * sh::kActuators) << task_name(t);
    for (int h = 0; h < 2; ++h) {
      EXPECT_EQ(s.hand_first_actuator[h], h * sh::kActuators);
      EXPECT_EQ(s.hand_base_dof[h] >= 0, floating);
      for (int u = 0; u < sh::kActuators; ++u)
        EXPECT_EQ(m.actuator_dof[s.hand_first_actuator[h] + u], s.hand_first_joint_dof[h] + sh::kActuatedDofs[u]);
      for (int i = 0; i < sh::kBodies; ++i)
        EXPECT_EQ(m.body_name[s.hand_mount_body[h] + i], "hand" + std::to_string(h) + ":" + sh::kBodyNames[i]);
      EXPECT_FALSE(m.body_gravity[s.hand_mount_body[h] + 5]) << "hands feel no gravity";
      if (floating) {
        EXPECT_DOUBLE_EQ(m.body_linear_damping[s.hand_mount_body[h]], 100);
        EXPECT_DOUBLE_EQ(m.body_angular_damping[s.hand_mount_body[h]], 100);
      }
    }
    const int hand_dofs = 2 * (sh::kDofs + (floating ? 6 : 0));
    const int object_dofs = t == Task::kHandOver ? 6 : t == Task::kCloseDoor ? 2 : 7;
    EXPECT_EQ(m.nv, hand_dofs + object_dofs) << task_name(t);
    EXPECT_EQ(static_cast<int>(s.object_dofs.size()), object_dofs);
  }
}

TEST(Scenes, HandOverPalmsFaceEachOtherWithTheEggOverHandZero) {
  const Scene s = build_scene(Task::kHandOver);
  const Posed p(s);
  // MSH layout: palms at y ~ 0.71 and 0.29, z ~ 0.49; middle fingertips meet at y ~ 0.5
  expect_near(p.pos(s.hand_mount_body[0] + sh::kPalmBody), {0, 0.71, 0.49}, 0.01, "hand 0 palm");
  expect_near(p.pos(s.hand_mount_body[1] + sh::kPalmBody), {0, 0.29, 0.49}, 0.01, "hand 1 palm");
  for (int h = 0; h < 2; ++h) {
    const Vector3d tip = p.point(s.hand_mount_body[h] + sh::kFingertipBodies[1], {0, 0, 0.026});
    EXPECT_NEAR(tip.y(), h == 0 ? 0.515 : 0.485, 0.012) << "hand " << h << " middle tip";
    EXPECT_NEAR(tip.z(), 0.49, 0.01);
  }
  // palms up: the palm normal (local -y) points to +z
  EXPECT_GT(-p.rot(s.hand_mount_body[0] + sh::kPalmBody).col(1).z(), 0.99);
  expect_near(p.pos(s.object_body), {0, 0.61, 0.54}, 1e-12, "egg");
}

TEST(Scenes, DoorHandlesWhereTheReferencePutsThem) {
  const Scene s = build_scene(Task::kCloseDoor);
  Posed open(s);
  const int leaf1 = open.body("door:leaf_1"), leaf2 = open.body("door:leaf_2");
  expect_near(open.point(leaf1, {0.39, -0.5, 0.04}), {0.398, 0.466, 0.717}, 0.005, "h_R open");
  expect_near(open.point(leaf2, {-0.39, -0.5, 0.04}), {0.396, -0.460, 0.717}, 0.005, "h_L open");
  Scene closed = s;
  for (int d : s.object_dofs) closed.qpos_initial[s.model.jnt_qposadr[s.model.dof_jnt[d]]] = 0;
  const Posed shut(closed);
  expect_near(shut.point(leaf1, {0.39, -0.5, 0.04}), {0.048, 0.037, 0.717}, 0.005, "h_R closed");
  expect_near(shut.point(leaf2, {-0.39, -0.5, 0.04}), {0.046, -0.030, 0.717}, 0.005, "h_L closed");
  // the hands' fingers point at the door: fingertips near x = 0.415
  for (int h = 0; h < 2; ++h) {
    const Vector3d tip = open.point(s.hand_mount_body[h] + sh::kFingertipBodies[1], {0, 0, 0.026});
    EXPECT_NEAR(tip.x(), 0.415, 0.02) << "hand " << h;
  }
}

TEST(Scenes, PenPointsAndFingertips) {
  for (Task t : {Task::kOpenPenCap, Task::kClosePenCap}) {
    const Scene s = build_scene(t);
    const Posed p(s);
    const Vector3d cap = p.point(p.body("pen:cap"), {0, -0.1, 0});
    const Vector3d body = p.point(p.body("pen:body"), {0, 0.07, 0});
    EXPECT_NEAR((cap - body).norm(), t == Task::kOpenPenCap ? 0.17 : 0.42, 1e-9) << task_name(t);
    if (t == Task::kClosePenCap) {
      expect_near(cap, {0, -0.75, 0.612}, 0.01, "p_cap");
      expect_near(body, {0, -1.17, 0.612}, 0.01, "p_body");
    }
    const double y0 = t == Task::kOpenPenCap ? 0.0 : -1.0;
    for (int h = 0; h < 2; ++h) {
      const Vector3d tip = p.point(s.hand_mount_body[h] + sh::kFingertipBodies[1], {0, 0, 0.026});
      expect_near(tip, {0.065, y0 + (h == 0 ? 0.2 : -0.2), 0.81}, 0.03, std::string(task_name(t)) + " middle tip");
      EXPECT_LT(-p.rot(s.hand_mount_body[h] + sh::kPalmBody).col(1).z(), -0.99) << "palms face down";
    }
  }
}

// One second of the full step from the reset state with the drives holding it: no fault, the
// egg lands in hand 0, the pen stays on the table, the door stays open against its limits.
TEST(Scenes, OneSecondAtRestWithoutFaults) {
  for (Task t : {Task::kHandOver, Task::kCloseDoor, Task::kOpenPenCap, Task::kClosePenCap}) {
    const Scene s = build_scene(t);
    const Model& m = s.model;
    const ContactModel cm(m);
    Data<double> d(m, 1);
    ContactData c(m, cm, 1);
    set_initial_state(s, d, 0);
    const int obj_q = m.jnt_qposadr[m.body_jnt[s.object_body] >= 0 ? m.body_jnt[s.object_body] : m.dof_jnt[s.object_dofs[0]]];
    // the height of a floating object (the door's leaves are hinges: no height coordinate)
    const bool floating = t != Task::kCloseDoor;
    const double z0 = floating ? s.qpos_initial.at(obj_q + 2) : 0.0;
    size_t max_contacts = 0;
    for (int i = 0; i < 120; ++i) {
      step(m, cm, d, c);
      max_contacts = std::max(max_contacts, c.contacts(0).size());
    }
    EXPECT_EQ(c.total_faults(), 0) << task_name(t);
    if (t == Task::kHandOver) {
      EXPECT_NEAR(d.qpos.get(0, obj_q + 2), 0.5, 0.05) << "egg resting in hand 0";
    } else if (t == Task::kCloseDoor) {
      for (int dof : s.object_dofs) EXPECT_NEAR(d.qpos.get(0, m.jnt_qposadr[m.dof_jnt[dof]]), 1.57, 0.01);
    } else {
      EXPECT_NEAR(d.qpos.get(0, obj_q + 2), z0, 0.002) << task_name(t) << ": pen on the table";
    }
    std::printf("%s: nbody %d nv %d ngeom %d, %zu candidate pairs, up to %zu contacts, %d rows in the last step\n",
                task_name(t), m.nbody, m.nv, m.ngeom, cm.pairs.size(), max_contacts, c.stats[0].rows);
  }
}

}  // namespace
}  // namespace safehands
