// Small contact scenes for the collision and solver tests, built in code: a ground plane (or an
// incline) and free primitives with uniform density.
#pragma once

#include <cmath>
#include <string>

#include "collision/contact_data.hpp"
#include "constraint/step.hpp"
#include "engine/data.hpp"
#include "engine/model.hpp"

namespace safehands::testing {

// Adds a static plane through the origin whose normal is the world z axis rotated by `tilt`
// about world y.
inline void add_ground(ModelBuilder& b, double tilt = 0.0, double friction = 1.0) {
  GeomSpec g;
  g.name = "ground";
  g.body = 0;
  g.type = GeomType::kPlane;
  g.quat = {std::cos(tilt / 2), 0, std::sin(tilt / 2), 0};
  g.friction = friction;
  b.add_geom(g);
}

// Adds a free body carrying one primitive geom of `mass` at `pos`; inertia of the solid shape.
inline int add_free_shape(ModelBuilder& b, const std::string& name, GeomType type, Vec3d size, double mass, Vec3d pos,
                          double friction = 1.0, bool gravity = true, Quatd quat = {1, 0, 0, 0}) {
  b.begin_articulation(name);
  BodySpec s;
  s.name = name;
  s.pos = pos;
  s.quat = quat;
  s.joint.name = name + "_free";
  s.joint.type = JointType::kFree;
  s.mass = mass;
  s.gravity = gravity;
  double I[3];
  if (type == GeomType::kBox) {
    const double x = 2 * size[0], y = 2 * size[1], z = 2 * size[2];
    I[0] = mass * (y * y + z * z) / 12, I[1] = mass * (x * x + z * z) / 12, I[2] = mass * (x * x + y * y) / 12;
  } else if (type == GeomType::kSphere) {
    I[0] = I[1] = I[2] = 0.4 * mass * size[0] * size[0];
  } else if (type == GeomType::kEllipsoid) {
    const double a = size[0], c = size[1], e = size[2];
    I[0] = mass * (c * c + e * e) / 5, I[1] = mass * (a * a + e * e) / 5, I[2] = mass * (a * a + c * c) / 5;
  } else {  // capsule / cylinder as a solid cylinder of length 2 h + 2 r (close enough for tests)
    const double r = size[0], L = 2 * (size[1] + size[0]);
    I[0] = I[1] = mass * (3 * r * r + L * L) / 12, I[2] = mass * r * r / 2;
  }
  s.inertia = {I[0], I[1], I[2], 0, 0, 0};
  const int body = b.add_body(s);
  GeomSpec g;
  g.name = name + "_geom";
  g.body = body;
  g.type = type;
  g.size = size;
  g.friction = friction;
  b.add_geom(g);
  return body;
}

// A box, a ball and a limited, driven finger over a plane: contacts, friction, a limit and a
// drive in one scene.
inline Model busy_scene() {
  ModelBuilder b;
  add_ground(b);
  add_free_shape(b, "box", GeomType::kBox, {0.03, 0.02, 0.015}, 0.2, {0, 0, 0.05});
  add_free_shape(b, "ball", GeomType::kSphere, {0.02, 0, 0}, 0.05, {0.01, 0.005, 0.12});
  b.begin_articulation("finger");
  BodySpec s;
  s.name = "finger";
  s.pos = {0.06, 0, 0.08};
  s.joint.name = "finger_hinge";
  s.joint.type = JointType::kRevolute;
  s.joint.axis = {0, 1, 0};
  s.joint.limited = true;
  s.joint.lower = -0.6;
  s.joint.upper = 0.8;
  s.joint.armature = 0.001;
  s.mass = 0.03;
  s.com = {0, 0, -0.03};
  s.inertia = {1e-5, 1e-5, 1e-5, 0, 0, 0};
  s.gravity = false;
  const int finger = b.add_body(s);
  GeomSpec g;
  g.name = "finger_capsule";
  g.body = finger;
  g.type = GeomType::kCapsule;
  g.pos = {0, 0, -0.03};
  g.size = {0.008, 0.025, 0};
  b.add_geom(g);
  b.add_actuator({"finger_servo", "finger_hinge", 1.0, 0.1, 2.0});
  return b.compile();
}

// A model, its contact model and batched data for nenv envs, stepped together.
template <class T = double>
struct Sim {
  Model model;
  ContactModel contact_model;
  Data<T> data;
  ContactData contacts;
  explicit Sim(Model m, int nenv = 1)
      : model(std::move(m)), contact_model(model), data(model, nenv), contacts(model, contact_model, nenv) {}
  void step() { safehands::step(model, contact_model, data, contacts); }
  double q(int i, int env = 0) const { return data.qpos.get(env, i); }
  double v(int i, int env = 0) const { return data.qvel.get(env, i); }
};

}  // namespace safehands::testing
