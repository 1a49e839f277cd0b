// Small models for tests, built in code (random trees) or from inline URDF strings.
#pragma once

#include <cmath>
#include <random>
#include <string>

#include "engine/model.hpp"

namespace safehands::testing {

// A point-like bob of `mass` at distance L below a revolute joint about y, gravity along -z.
inline Model pendulum(double L = 1.0, double mass = 1.0, double bob_inertia = 0.0, double dt = 1.0 / 120) {
  ModelBuilder b;
  b.options().timestep = dt;
  BodySpec s;
  s.name = "bob";
  s.pos = {0, 0, 2};
  s.joint.name = "hinge";
  s.joint.type = JointType::kRevolute;
  s.joint.axis = {0, 1, 0};
  s.mass = mass;
  s.com = {0, 0, -L};
  s.inertia = {bob_inertia, bob_inertia, bob_inertia, 0, 0, 0};
  b.add_body(s);
  return b.compile();
}

// n uniform rods (length len, mass mass) in a vertical plane, hinged about y, hanging along -z.
inline Model chain(int n, double len = 0.3, double mass = 0.5, double dt = 1.0 / 120) {
  ModelBuilder b;
  b.options().timestep = dt;
  int parent = 0;
  for (int i = 0; i < n; ++i) {
    BodySpec s;
    s.name = "link" + std::to_string(i);
    s.parent = parent;
    s.pos = i == 0 ? Vec3d{0, 0, 3} : Vec3d{0, 0, -len};
    s.joint.name = "j" + std::to_string(i);
    s.joint.type = JointType::kRevolute;
    s.joint.axis = {0, 1, 0};
    s.mass = mass;
    s.com = {0, 0, -len / 2};
    const double I = mass * len * len / 12;
    s.inertia = {I, I, 1e-4 * I, 0, 0, 0};
    parent = b.add_body(s);
  }
  return b.compile();
}

// A random forest: `nbody` bodies, random parents, joint types, axes, offsets, masses and full
// inertias; roots may be free. Every body gets gravity, every DoF some armature or none.
inline Model random_tree(unsigned seed, int nbody, bool with_free = true, bool with_fixed = true) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1), pos(0.05, 1.0);
  ModelBuilder b;
  for (int i = 1; i <= nbody; ++i) {
    BodySpec s;
    s.name = "b" + std::to_string(i);
    s.parent = (i == 1 || rng() % 5 == 0) ? 0 : static_cast<int>(1 + rng() % (i - 1));
    s.pos = {0.3 * u(rng), 0.3 * u(rng), 0.3 * u(rng)};
    Quatd q{u(rng), u(rng), u(rng), u(rng)};
    s.quat = q;
    s.joint.name = "j" + std::to_string(i);
    const int kind = rng() % 10;
    if (s.parent == 0 && with_free && kind < 5) {
      s.joint.type = JointType::kFree;
    } else if (with_fixed && kind == 9 && i > 1) {
      s.joint.type = JointType::kFixed;
    } else if (kind < 3) {
      s.joint.type = JointType::kPrismatic;
    } else {
      s.joint.type = kind % 2 ? JointType::kRevolute : JointType::kContinuous;
    }
    s.joint.axis = {u(rng), u(rng), u(rng)};
    s.joint.armature = rng() % 2 ? 0.0 : 0.01 * pos(rng);
    s.mass = pos(rng);
    s.com = {0.2 * u(rng), 0.2 * u(rng), 0.2 * u(rng)};
    // random SPD inertia satisfying the triangle inequality: from a random point-mass cloud
    double I[6] = {0, 0, 0, 0, 0, 0};
    for (int k = 0; k < 4; ++k) {
      const double x = 0.1 * u(rng), y = 0.1 * u(rng), z = 0.1 * u(rng), w = s.mass / 4;
      I[0] += w * (y * y + z * z); I[1] += w * (x * x + z * z); I[2] += w * (x * x + y * y);
      I[3] -= w * x * y; I[4] -= w * x * z; I[5] -= w * y * z;
    }
    for (int k = 0; k < 3; ++k) I[k] += 1e-3 * s.mass;
    s.inertia = {I[0], I[1], I[2], I[3], I[4], I[5]};
    b.add_body(s);
  }
  return b.compile();
}

}  // namespace safehands::testing
