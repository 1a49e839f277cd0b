// A Model in MuJoCo 2.2.2, for cross-checks and benchmarks: the exported MJCF (and, with
// contacts, its mesh files) compiled from a virtual file system, no disk I/O. Header-only;
// include it only where MuJoCo is linked.
#pragma once

#include <mujoco/mujoco.h>

#include <algorithm>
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

// Writes our qpos (one env's, [nq]) into MuJoCo's (joints matched by name: MuJoCo numbers bodies
// depth-first); a joint MuJoCo does not have (a fixed joint, welded) is skipped, and MuJoCo's
// entries no joint of ours maps to are left as they are.
inline void copy_qpos_to_mujoco(const Model& model, const double* qpos, const mjModel* mm, double* mj_qpos) {
  for (int j = 0; j < model.njnt; ++j) {
    const int mj_j = mj_name2id(mm, mjOBJ_JOINT, model.jnt_name[j].c_str());
    if (mj_j < 0) continue;
    for (int k = 0; k < joint_nq(model.jnt_type[j]); ++k) mj_qpos[mm->jnt_qposadr[mj_j] + k] = qpos[model.jnt_qposadr[j] + k];
  }
}

// MuJoCo 2.2.2 has no per-body gravity switch: the model loaded with gravity on for every body,
// and for each body that has it off, (its MuJoCo body, m g): the upward force at its centre of
// mass (xfrc_applied[6 b + 2]) that cancels gravity there.
inline mjModel* load_into_mujoco_with_gravity_forces(const Model& model, const MjcfOptions& options,
                                                     std::vector<std::pair<int, double>>& lifted,
                                                     std::string& error) {
  Model m = model;
  std::vector<int> off;
  for (int b = 0; b < m.nbody; ++b)
    if (!m.body_gravity[b]) off.push_back(b), m.body_gravity[b] = 1;
  lifted.clear();
  mjModel* mm = load_into_mujoco(m, options, error);
  if (!mm) return nullptr;
  for (int b : off) {
    const int mj_b = mj_name2id(mm, mjOBJ_BODY, m.body_name[b].c_str());
    if (mj_b >= 0) lifted.emplace_back(mj_b, mm->body_mass[mj_b] * -m.opt.gravity[2]);
  }
  return mm;
}

// Nor link damping: PhysX's link damping c (1/s) of each body becomes joint damping c M_ii on each
// of the body's DoFs, M_ii the mass matrix's diagonal at md's state (after mj_forward): exact for a
// single free body, the same order for a finger link.
inline void add_link_damping_as_joint_damping(const Model& model, mjModel* mm, const mjData* md) {
  for (int b = 0; b < model.nbody; ++b) {
    const double c = std::max(model.body_linear_damping[b], model.body_angular_damping[b]);
    const int mj_b = mj_name2id(mm, mjOBJ_BODY, model.body_name[b].c_str());
    if (c == 0 || mj_b < 0) continue;
    for (int i = 0; i < mm->nv; ++i)
      if (mm->dof_bodyid[i] == mj_b) mm->dof_damping[i] += c * md->qM[mm->dof_Madr[i]];
  }
}

}  // namespace safehands
