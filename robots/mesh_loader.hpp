// Mesh files for collision geometry: Wavefront OBJ (v and f records; polygons fanned into
// triangles) and STL (binary or ASCII). Throws std::runtime_error naming the file and the problem.
#pragma once

#include <string>

#include "engine/model.hpp"

namespace safehands {

MeshData load_mesh(const std::string& path, const Vec3d& scale);

}  // namespace safehands
