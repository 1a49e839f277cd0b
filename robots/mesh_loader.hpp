// Mesh files for collision geometry: Wavefront OBJ (v and f records; polygons fanned into
// triangles) and STL (binary or ASCII; STL repeats each vertex per triangle, so identical
// vertices are merged into one). Throws std::runtime_error naming the file and the problem.
// Reading stops with an error as soon as a file holds more than the engine's limits for a
// collision hull (kMaxMeshVertices, kMaxMeshFaces in engine/model.hpp).
#pragma once

#include <string>

#include "engine/model_limits.hpp"

namespace safehands {

MeshData load_mesh(const std::string& path, const Vec3d& scale);
// The same from the file's bytes; the format comes from `path`'s extension, which also names
// the mesh in messages.
MeshData parse_mesh(const std::string& bytes, const std::string& path, const Vec3d& scale);

}  // namespace safehands
