#include "robots/mesh_loader.hpp"

#include "common/archive.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace safehands {

namespace {

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw std::runtime_error("mesh '" + path + "': " + what);
}

void load_obj(std::istream& in, const std::string& path, MeshData& mesh) {
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    std::istringstream ls(line);
    std::string tag;
    ls >> tag;
    if (tag == "v") {
      Vec3d v;
      if (!(ls >> v[0] >> v[1] >> v[2])) fail(path, "line " + std::to_string(line_no) + ": bad vertex");
      mesh.vertices.push_back(v);
    } else if (tag == "f") {
      std::vector<int> idx;
      std::string tok;
      while (ls >> tok) {
        // "i", "i/t", "i/t/n" or "i//n"; negative indices count from the end
        const int i = std::atoi(tok.c_str());
        const int n = static_cast<int>(mesh.vertices.size());
        const int k = i > 0 ? i - 1 : n + i;
        if (i == 0 || k < 0 || k >= n)
          fail(path, "line " + std::to_string(line_no) + ": face index " + tok + " out of range");
        idx.push_back(k);
      }
      if (idx.size() < 3) fail(path, "line " + std::to_string(line_no) + ": face with fewer than 3 vertices");
      for (size_t t = 1; t + 1 < idx.size(); ++t) mesh.faces.push_back({idx[0], idx[t], idx[t + 1]});
    }
  }
}

void load_stl(const std::string& bytes, const std::string& path, MeshData& mesh) {
  auto add_triangle = [&](const float* p) {
    const int base = static_cast<int>(mesh.vertices.size());
    for (int k = 0; k < 3; ++k) mesh.vertices.push_back({p[3 * k], p[3 * k + 1], p[3 * k + 2]});
    mesh.faces.push_back({base, base + 1, base + 2});
  };
  // binary STL: 80-byte header, uint32 count, 50 bytes per triangle; its size is exact
  if (bytes.size() >= 84) {
    std::uint32_t n;
    std::memcpy(&n, bytes.data() + 80, 4);
    if (bytes.size() == 84 + 50ull * n) {
      for (std::uint32_t t = 0; t < n; ++t) {
        float p[9];
        std::memcpy(p, bytes.data() + 84 + 50ull * t + 12, 36);
        add_triangle(p);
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
      add_triangle(p);
      k = 0;
    }
  }
}

}  // namespace

MeshData load_mesh(const std::string& path, const Vec3d& scale) {
  constexpr std::uintmax_t kMaxMeshBytes = 1ull << 30;
  std::string bytes;
  try {
    bytes = read_regular_file(path, kMaxMeshBytes, "a mesh file");
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(std::string("mesh ") + e.what());
  }
  MeshData mesh;
  mesh.file = path;
  std::string ext = path.substr(path.find_last_of('.') + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == "obj") {
    std::istringstream in(bytes);
    load_obj(in, path, mesh);
  } else if (ext == "stl") {
    load_stl(bytes, path, mesh);
  } else {
    fail(path, "unsupported mesh format '." + ext + "' (OBJ and STL are supported)");
  }
  if (mesh.vertices.size() < 4) fail(path, "fewer than 4 vertices");
  for (Vec3d& v : mesh.vertices)
    for (int k = 0; k < 3; ++k) v[k] *= scale[k];
  return mesh;
}

}  // namespace safehands
