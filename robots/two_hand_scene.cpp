#include "robots/two_hand_scene.hpp"

#include <numbers>

#include "robots/urdf_loader.hpp"

namespace safehands {

std::string models_dir() { return SAFEHANDS_MODELS_DIR; }

Model two_hand_scene(const std::string& hand_urdf, bool hand_gravity) {
  ModelBuilder b;
  for (int h = 0; h < 2; ++h) {
    UrdfOptions o;
    o.prefix = "h" + std::to_string(h) + ":";
    o.gravity = hand_gravity;
    // forearms horizontal along +-y, palms up, 0.6 m apart
    o.base_pos = {0, h == 0 ? -0.6 : 0.6, 0.5};
    o.base_quat = h == 0 ? rpy_to_quat(-std::numbers::pi / 2, 0, 0) : rpy_to_quat(std::numbers::pi / 2, 0, std::numbers::pi);
    add_urdf_file(b, hand_urdf, o);
  }
  BodySpec egg;
  egg.name = "egg";
  egg.pos = {0, 0, 0.7};
  egg.joint.name = "egg_free";
  egg.joint.type = JointType::kFree;
  // ellipsoid 0.03 x 0.03 x 0.04 m semi-axes, density 500 kg/m^3
  const double a = 0.03, c = 0.04, mass = 500 * 4.0 / 3.0 * std::numbers::pi * a * a * c;
  egg.mass = mass;
  egg.inertia = {mass * (a * a + c * c) / 5, mass * (a * a + c * c) / 5, mass * 2 * a * a / 5, 0, 0, 0};
  b.add_body(egg);
  return b.compile();
}

}  // namespace safehands
