// Writes a Model as MuJoCo MJCF so MuJoCo can simulate exactly the same system (tests and
// benchmarks cross-check against it). Bodies, joints (hinge, slide, free; fixed joints weld),
// explicit inertials, armature, damping, gravity, timestep, and actuators as MuJoCo position
// servos with damping (gain kp, bias -kp q - kd qdot, force range = effort limit). By default
// contacts and all constraints are disabled (smooth dynamics only). With contacts = true the
// geoms (friction, contype/conaffinity), joint limits (a locked joint, range of zero width, as
// an equality at its position), explicit pairs and excludes are written too, with excludes for
// every body pair inside one articulation (our filter), an elliptic cone (ours is circular) and
// MuJoCo's default solver: the same scene for benchmarks.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "engine/model.hpp"

namespace safehands {

// Throws ModelError for what MJCF cannot express here (a body without gravity, since MuJoCo
// 2.2.2 has no per-body gravity switch).
struct MjcfOptions {
  bool contacts = false;
};
std::string to_mjcf(const Model& model, const MjcfOptions& options = {});

// With contacts, mesh geoms refer to files "mesh<k>.stl": these, as binary STL (name, bytes), for
// the caller to put beside the XML (a MuJoCo VFS).
std::vector<std::pair<std::string, std::string>> mjcf_mesh_files(const Model& model);

}  // namespace safehands
