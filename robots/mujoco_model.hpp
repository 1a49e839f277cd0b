// A Model in MuJoCo 2.2.2, for cross-checks and benchmarks: the exported MJCF (and, with
// contacts, its mesh files) compiled from a virtual file system, no disk I/O. Header-only;
// include it only where MuJoCo is linked.
#pragma once

#include <mujoco/mujoco.h>

#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "robots/mjcf_export.hpp"

namespace safehands {

// Compiles MJCF text plus named files beside it; null with MuJoCo's message in `error`.
using MjcfFiles = std::vector<std::pair<std::string, std::string>>;  // (name, bytes)

inline mjModel* compile_mjcf_in_memory(const std::string& xml, const MjcfFiles& files, std::string& error) {
  mjVFS vfs;
  mj_defaultVFS(&vfs);
  auto add = [&vfs](const std::string& name, const std::string& bytes) {
    mj_makeEmptyFileVFS(&vfs, name.c_str(), static_cast<int>(bytes.size()));
    std::memcpy(vfs.filedata[vfs.nfile - 1], bytes.data(), bytes.size());
  };
  add("model.xml", xml);
  for (const auto& [name, bytes] : files) add(name, bytes);
  char err[1000] = "";
  mjModel* m = mj_loadXML("model.xml", &vfs, err, sizeof(err));
  mj_deleteVFS(&vfs);
  error = err;
  return m;
}

// The model as MuJoCo sees it (to_mjcf with `options`); null with the reason in `error`.
inline mjModel* load_into_mujoco(const Model& model, const MjcfOptions& options, std::string& error) {
  return compile_mjcf_in_memory(to_mjcf(model, options), options.contacts ? mjcf_mesh_files(model) : MjcfFiles{}, error);
}

}  // namespace safehands
