// Fuzz target: the OBJ mesh reader and the engine's collision-hull validation. A mesh the
// reader accepts goes through validate_convex_mesh; errors are std::runtime_error from the
// reader and ModelError from the validation, never anything else.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "robots/mesh_loader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace safehands;
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  MeshData mesh;
  try {
    mesh = parse_mesh(bytes, "fuzz.obj", {1, 1, 1});
  } catch (const std::runtime_error&) {
    return 0;
  }
  try {
    validate_convex_mesh("fuzz.obj", mesh);
  } catch (const ModelError&) {
  }
  return 0;
}
