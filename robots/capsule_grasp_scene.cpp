#include "robots/capsule_grasp_scene.hpp"

#include <cmath>
#include <string>

namespace safehands {

namespace {
constexpr int kFingers = 5, kLinks = 3;
constexpr double kLinkLength = 0.032, kLinkRadius = 0.009, kFingerRing = 0.052;
}  // namespace

double capsule_grasp_curl(int finger, int link) { return (link == 0 ? 0.55 : 0.45) + 0.02 * finger; }

Model capsule_grasp_scene() {
  ModelBuilder b;
  b.begin_articulation("hand");
  BodySpec palm;
  palm.name = "palm";
  palm.pos = {0, 0, 0.5};
  palm.joint.type = JointType::kFixed;
  palm.mass = 0.4;
  palm.inertia = {4e-4, 4e-4, 6e-4, 0, 0, 0};
  const int palm_id = b.add_body(palm);
  GeomSpec pg;
  pg.name = "palm_box";
  pg.body = palm_id;
  pg.type = GeomType::kBox;
  pg.pos = {0, 0, -0.01};
  pg.size = {0.065, 0.065, 0.01};
  b.add_geom(pg);
  for (int f = 0; f < kFingers; ++f) {
    const double angle = 2 * M_PI * f / kFingers;
    const double c = std::cos(angle), s = std::sin(angle);
    int parent = palm_id;
    for (int l = 0; l < kLinks; ++l) {
      BodySpec link;
      link.name = "f" + std::to_string(f) + "_l" + std::to_string(l);
      link.parent = parent;
      // the finger base sits on a ring; its hinge axis is tangential, so positive angles curl
      // the finger towards the ball
      link.pos = l == 0 ? Vec3d{kFingerRing * c, kFingerRing * s, 0.0} : Vec3d{0, 0, kLinkLength};
      link.quat = l == 0 ? Quatd{std::cos(angle / 2), 0, 0, std::sin(angle / 2)} : Quatd{1, 0, 0, 0};
      link.joint.name = link.name + "_hinge";
      link.joint.type = JointType::kRevolute;
      link.joint.axis = {0, -1, 0};
      link.joint.limited = true;
      link.joint.lower = -0.2;
      link.joint.upper = 1.6;
      link.joint.damping = 0.02;
      link.joint.armature = 0.001;
      link.mass = 0.02;
      link.com = {0, 0, kLinkLength / 2};
      link.inertia = {2e-6, 2e-6, 8e-7, 0, 0, 0};
      parent = b.add_body(link);
      GeomSpec g;
      g.name = link.name + "_capsule";
      g.body = parent;
      g.type = GeomType::kCapsule;
      g.pos = {0, 0, kLinkLength / 2};
      g.size = {kLinkRadius, kLinkLength / 2, 0};
      g.tag = l == kLinks - 1 ? "fingertip" : "";
      b.add_geom(g);
      b.add_actuator({link.name + "_servo", link.joint.name, 2.0, 0.05, 1.5});
    }
  }
  b.begin_articulation("ball");
  BodySpec ball;
  ball.name = "ball";
  ball.pos = {0, 0, 0.5 + kGraspBallRadius};
  ball.joint.name = "ball_free";
  ball.joint.type = JointType::kFree;
  ball.mass = 0.08;
  const double I = 0.4 * ball.mass * kGraspBallRadius * kGraspBallRadius;
  ball.inertia = {I, I, I, 0, 0, 0};
  const int ball_id = b.add_body(ball);
  GeomSpec bg;
  bg.name = "ball_sphere";
  bg.body = ball_id;
  bg.type = GeomType::kSphere;
  bg.size = {kGraspBallRadius, 0, 0};
  bg.friction = 1.0;
  b.add_geom(bg);
  return b.compile();
}

}  // namespace safehands
