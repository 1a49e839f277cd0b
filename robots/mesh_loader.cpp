#include "robots/mesh_loader.hpp"

#include "common/archive.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <sstream>
#include <stdexcept>

namespace safehands {

namespace {

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw std::runtime_error("mesh '" + path + "': " + what);
}

void add_vertex(MeshData& mesh, const Vec3d& v, const std::string& path, const std::string& where) {
  if (!(std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]))) fail(path, where + "vertex not finite");
  if (mesh.vertices.size() >= size_t(kMaxMeshVertices))
    fail(path, where + "more than " + std::to_string(kMaxMeshVertices) + " vertices (a collision mesh is a convex hull; "
               "simplify it)");
  mesh.vertices.push_back(v);
}

void add_face(MeshData& mesh, const std::array<int, 3>& f, const std::string& path, const std::string& where) {
  if (mesh.faces.size() >= size_t(kMaxMeshFaces))
    fail(path, where + "more than " + std::to_string(kMaxMeshFaces) + " triangles (a collision mesh is a convex hull; "
               "simplify it)");
  mesh.faces.push_back(f);
}

// An OBJ face corner, "i", "i/t", "i/t/n" or "i//n": the vertex index i, 1-based, negative
// counting back from the last vertex read. Anything but an integer before the first '/' is refused.
int obj_vertex_index(const std::string& token, int vertices, const std::string& path, const std::string& where) {
  const std::string index = token.substr(0, token.find('/'));
  long i = 0;
  const auto [end, ec] = std::from_chars(index.data(), index.data() + index.size(), i);
  if (ec != std::errc() || end != index.data() + index.size())
    fail(path, where + "face corner '" + token + "' does not start with a vertex index");
  const long k = i > 0 ? i - 1 : vertices + i;
  if (i == 0 || k < 0 || k >= vertices)
    fail(path, where + "face index " + index + " out of range (" + std::to_string(vertices) + " vertices so far)");
  return int(k);
}

void parse_obj(const std::string& bytes, const std::string& path, MeshData& mesh) {
  std::istringstream in(bytes);
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string where = "line " + std::to_string(line_no) + ": ";
    std::istringstream ls(line);
    std::string tag;
    ls >> tag;
    if (tag == "v") {
      Vec3d v;
      if (!(ls >> v[0] >> v[1] >> v[2])) fail(path, where + "bad vertex");
      add_vertex(mesh, v, path, where);
    } else if (tag == "f") {
      std::vector<int> corners;
      std::string token;
      while (ls >> token) {
        if (corners.size() >= size_t(kMaxMeshVertices)) fail(path, where + "face with too many corners");
        corners.push_back(obj_vertex_index(token, int(mesh.vertices.size()), path, where));
      }
      if (corners.size() < 3) fail(path, where + "face with fewer than 3 vertices");
      for (size_t t = 1; t + 1 < corners.size(); ++t) add_face(mesh, {corners[0], corners[t], corners[t + 1]}, path, where);
    }
  }
}

// STL lists three vertices per triangle; identical ones (bit for bit) become one vertex, so the
// triangles share edges as the surface does.
class StlBuilder {
 public:
  StlBuilder(MeshData& mesh, const std::string& path) : mesh_(mesh), path_(path) {}
  void triangle(const float* p) {
    std::array<int, 3> f;
    for (int k = 0; k < 3; ++k) f[k] = vertex(p + 3 * k);
    add_face(mesh_, f, path_, "");
  }

 private:
  int vertex(const float* p) {
    std::array<std::uint32_t, 3> key;
    std::memcpy(key.data(), p, sizeof(key));
    const auto [it, inserted] = index_.try_emplace(key, int(mesh_.vertices.size()));
    if (inserted) add_vertex(mesh_, {p[0], p[1], p[2]}, path_, "");
    return it->second;
  }
  MeshData& mesh_;
  const std::string& path_;
  std::map<std::array<std::uint32_t, 3>, int> index_;
};

void parse_stl(const std::string& bytes, const std::string& path, MeshData& mesh) {
  StlBuilder stl(mesh, path);
  // binary STL: 80-byte header, uint32 count, 50 bytes per triangle; its size is exact
  if (bytes.size() >= 84) {
    std::uint32_t n;
    std::memcpy(&n, bytes.data() + 80, 4);
    if (bytes.size() == 84 + 50ull * n) {
      for (std::uint32_t t = 0; t < n; ++t) {
        float p[9];
        std::memcpy(p, bytes.data() + 84 + 50ull * t + 12, 36);
        stl.triangle(p);
      }
      return;
    }
  }
  if (bytes.rfind("solid", 0) != 0) fail(path, "neither binary STL (size mismatch) nor ASCII STL");
  std::istringstream in(bytes);
  std::string tok;
  float p[9];
  int k = 0;
  while (in >> tok) {
    if (tok != "vertex") continue;
    if (!(in >> p[3 * k] >> p[3 * k + 1] >> p[3 * k + 2])) fail(path, "bad ASCII STL vertex");
    if (++k == 3) {
      stl.triangle(p);
      k = 0;
    }
  }
}

}  // namespace

MeshData parse_mesh(const std::string& bytes, const std::string& path, const Vec3d& scale) {
  MeshData mesh;
  mesh.file = path;
  std::string ext = path.substr(path.find_last_of('.') + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == "obj")
    parse_obj(bytes, path, mesh);
  else if (ext == "stl")
    parse_stl(bytes, path, mesh);
  else
    fail(path, "unsupported mesh format '." + ext + "' (OBJ and STL are supported)");
  if (mesh.vertices.size() < 4) fail(path, "fewer than 4 vertices");
  for (Vec3d& v : mesh.vertices)
    for (int k = 0; k < 3; ++k) v[k] *= scale[k];
  return mesh;
}

MeshData load_mesh(const std::string& path, const Vec3d& scale) {
  constexpr std::uintmax_t kMaxMeshBytes = 1ull << 30;
  std::string bytes;
  try {
    bytes = read_regular_file(path, kMaxMeshBytes, "a mesh file");
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(std::string("mesh ") + e.what());
  }
  return parse_mesh(bytes, path, scale);
}

}  // namespace safehands
