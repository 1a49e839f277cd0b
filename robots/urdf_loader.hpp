// URDF loading: a URDF file (or string) becomes one articulation in a ModelBuilder.
//
// Standard URDF is read through urdfdom: links, inertials, joints of every type (revolute,
// continuous, prismatic, fixed, floating, planar), limits, dynamics (damping, friction), mimic,
// collision geometry (box, sphere, cylinder, mesh: OBJ or STL). Bodies are added depth-first from
// the root link, children in the order their joints appear in the file, so a file written in
// tree order keeps its joint order. A root link named "world" is the builder's world body.
//
// URDF has no capsules, armature, actuators or coupling bands; safehands reads these extension
// elements (prefix "safehands:"; urdfdom ignores them; an unknown safehands: element is an error):
//   in <link>:   <safehands:capsule radius="r" length="l" [xyz rpy name tag]/>
//                  (l = distance between the hemisphere centres, along the local z axis)
//                <safehands:ellipsoid radii="a b c" [xyz rpy name tag]/>
//   in <collision>: attribute safehands:tag="handle" (a label kept on contacts)
//   in <joint>:  <safehands:armature value="kg m^2"/>
//   in <robot>:  <safehands:actuator name="" joint="" kp="" kd="" [effort ctrl_lower ctrl_upper]/>
//                  (position servo; effort defaults to the joint's limit effort, ctrl range to
//                   the joint limits)
//                <safehands:coupling follower="" leader="" follower_coef="" leader_coef=""
//                   lower="" upper=""/>   (lower <= a q_follower + b q_leader <= upper)
// A <mimic joint="l" multiplier="k" offset="c"/> becomes the coupling q - k q_l = c.
//
// Every error is a UrdfError whose message starts with "file:line:" and names the element.
#pragma once

#include <string>

#include "engine/model.hpp"

namespace safehands {

class UrdfError : public ModelError {
 public:
  using ModelError::ModelError;
};

struct UrdfOptions {
  std::string prefix;            // prepended to every link, joint and actuator name
  bool floating_base = false;    // root link on a free joint (else welded to the world)
  Vec3d base_pos{0, 0, 0};       // root link pose in the world
  Quatd base_quat{1, 0, 0, 0};
  bool gravity = true;           // whether the articulation's bodies feel gravity
  // link damping of every body of the file, 1/s (engine/external_force.hpp), as Isaac Gym's
  // AssetOptions set it for every rigid body of an asset
  double linear_damping = 0;
  double angular_damping = 0;
};

// Adds the URDF's tree as a new articulation; returns the root body's index.
int add_urdf_file(ModelBuilder& builder, const std::string& path, const UrdfOptions& options = {});
// As above from XML text; `source_name` is used in messages, `base_dir` resolves mesh paths.
int add_urdf_string(ModelBuilder& builder, const std::string& xml, const std::string& source_name,
                    const std::string& base_dir, const UrdfOptions& options = {});
// One URDF as a whole model.
Model load_urdf(const std::string& path, const UrdfOptions& options = {});

}  // namespace safehands
