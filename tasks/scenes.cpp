#include "tasks/scenes.hpp"

#include <cmath>

#include "robots/shadow_hand.hpp"
#include "robots/urdf_loader.hpp"

namespace safehands {

namespace {

namespace sh = shadow_hand;

Quatd axis_angle(double x, double y, double z, double angle) {
  const double s = std::sin(angle / 2);
  return {std::cos(angle / 2), x * s, y * s, z * s};
}
// Isaac Gym's Quat.from_euler_zyx(roll, pitch, yaw) = Rz(yaw) Ry(pitch) Rx(roll)
Quatd from_euler_zyx(double roll, double pitch, double yaw) {
  return quat_multiply(axis_angle(0, 0, 1, yaw), quat_multiply(axis_angle(0, 1, 0, pitch), axis_angle(1, 0, 0, roll)));
}
// The MJCF mount's own rotation, kept by Isaac Gym (euler xyz (1.5708, 0, 3.14159) intrinsic)
const Quatd kMountRotation = quat_multiply(axis_angle(1, 0, 0, 1.5708), axis_angle(0, 0, 1, 3.14159));

std::string object_path(const std::string& file) { return models_dir() + "/objects/" + file; }

// Every object (egg, pen, door, table) keeps Isaac Gym's AssetOptions defaults, which the task
// code does not change for them: angular damping 0.5 and linear damping 0 on each of its bodies.
UrdfOptions object_options() {
  UrdfOptions o;
  o.angular_damping = 0.5;
  return o;
}

void add_ground(ModelBuilder& b) {
  GeomSpec g;
  g.name = "ground";
  g.type = GeomType::kPlane;
  g.tag = "ground";
  b.add_geom(g);
}

struct HandPlacement {
  sh::Side side;
  bool lfj4_locked;
  Vec3d pos;
  Quatd actor;
  bool floating;
};

void add_hand(ModelBuilder& b, Scene& s, int index, const HandPlacement& p) {
  UrdfOptions opt;
  opt.prefix = "hand" + std::to_string(index) + ":";
  opt.base_pos = p.pos;
  opt.base_quat = quat_multiply(p.actor, kMountRotation);
  opt.gravity = false;
  opt.floating_base = p.floating;
  // the reference's hand asset options: floating hands linear and angular damping 100, fixed
  // hands (Hand Over) angular damping 0.01, on every link
  if (p.floating) opt.linear_damping = opt.angular_damping = 100;
  else opt.angular_damping = 0.01;
  s.hand_mount_body[index] = add_urdf_file(b, sh::urdf_path(p.side, p.lfj4_locked), opt);
}

// Indices that need the compiled model.
void index_scene(Scene& s, const std::string& object_root) {
  const Model& m = s.model;
  for (int h = 0; h < 2; ++h) {
    const std::string P = "hand" + std::to_string(h) + ":";
    s.hand_first_joint_dof[h] = m.jnt_dofadr[m.joint_id(P + "WRJ1")];
    s.hand_first_actuator[h] = m.actuator_id(P + "A_WRJ1");
    const int root_jnt = m.body_jnt[s.hand_mount_body[h]];
    s.hand_base_dof[h] = root_jnt >= 0 ? m.jnt_dofadr[root_jnt] : -1;
  }
  s.object_body = m.body_id(object_root);
  for (int d = 0; d < m.nv; ++d)
    if (m.body_articulation[m.dof_body[d]] == m.body_articulation[s.object_body]) s.object_dofs.push_back(d);
  s.qpos_initial = m.qpos0;
}

}  // namespace

const char* task_name(Task task) {
  switch (task) {
    case Task::kHandOver: return "hand_over";
    case Task::kCloseDoor: return "close_door";
    case Task::kOpenPenCap: return "open_pen_cap";
    case Task::kClosePenCap: return "close_pen_cap";
  }
  return "?";
}

Scene build_scene(Task task) {
  Scene s;
  s.task = task;
  ModelBuilder b;
  // The hands' joint friction loss (0.001 N m, 48 box rows, half of all rows) is left out of
  // the task scenes: Isaac Gym's PhysX articulations are not known to apply the MJCF
  // frictionloss (docs/design.md §3.4), and it is 1/1000 of a finger drive's torque.
  b.options().contact.joint_friction_loss = false;
  add_ground(b);
  std::string object_root;
  switch (task) {
    case Task::kHandOver: {
      // MSH layout: thrower at (0, 1, 0.5), catcher at (0, 0, 0.5) turned by pi, egg over hand 0
      add_hand(b, s, 0, {sh::Side::kRight, false, {0, 1, 0.5}, {1, 0, 0, 0}, false});
      add_hand(b, s, 1, {sh::Side::kRight, false, {0, 0, 0.5}, from_euler_zyx(0, 0, M_PI), false});
      UrdfOptions egg = object_options();
      egg.floating_base = true;
      egg.base_pos = {0, 0.61, 0.54};
      add_urdf_file(b, object_path("egg.urdf"), egg);
      object_root = "egg";
      break;
    }
    case Task::kCloseDoor: {
      add_hand(b, s, 0, {sh::Side::kRight, true, {0.9, 0.5, 0.6}, from_euler_zyx(3.14159, 1.57, 1.57), true});
      add_hand(b, s, 1, {sh::Side::kLeft, true, {0.9, -0.5, 0.6}, from_euler_zyx(3.14159, -1.57, 1.57), true});
      UrdfOptions door = object_options();
      door.base_pos = {0, 0, 0.7};
      door.base_quat = from_euler_zyx(0, 3.14159265358979, 0);
      door.gravity = false;
      door.prefix = "door:";
      add_urdf_file(b, object_path("double_door.urdf"), door);
      object_root = "door:base";
      break;
    }
    case Task::kOpenPenCap:
    case Task::kClosePenCap: {
      const bool open = task == Task::kOpenPenCap;
      const double y0 = open ? 0.0 : -1.0;  // ClosePenCap's scene sits 1 m along -y
      const Quatd down = from_euler_zyx(3.14159, 0, 1.57);
      add_hand(b, s, 0, {sh::Side::kRight, true, {0.55, y0 + 0.2, 0.8}, down, true});
      add_hand(b, s, 1, {sh::Side::kLeft, true, {0.55, y0 - 0.2, 0.8}, down, true});
      UrdfOptions table = object_options();
      table.base_pos = {0, y0, 0.3};
      table.prefix = "table:";
      add_urdf_file(b, object_path("table.urdf"), table);
      UrdfOptions pen = object_options();
      pen.floating_base = true;
      // the reference spawns the pen's axis at the table top (half embedded); we lift it by the
      // cap's radius so it starts resting on the table
      pen.base_pos = {0, open ? 0.0 : -1.1, 0.6 + 0.012};
      pen.base_quat = from_euler_zyx(1.57, 1.57, 0);
      pen.prefix = "pen:";
      add_urdf_file(b, object_path(open ? "pen_open.urdf" : "pen_close.urdf"), pen);
      object_root = "pen:base";
      break;
    }
  }
  s.model = b.compile();
  index_scene(s, object_root);
  if (task == Task::kCloseDoor) {  // the door starts open (both leaves at 1.57)
    for (const char* j : {"door:joint_1", "door:joint_2"}) s.qpos_initial[s.model.jnt_qposadr[s.model.joint_id(j)]] = 1.57;
  }
  return s;
}

}  // namespace safehands
