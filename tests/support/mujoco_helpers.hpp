// Loading our models into MuJoCo 2.2.2 for cross-checks (through the MJCF exporter).
#pragma once

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <memory>
#include <string>

#include "robots/mujoco_model.hpp"

namespace safehands::testing {

struct MjDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
  void operator()(mjData* d) const { mj_deleteData(d); }
};

inline std::unique_ptr<mjModel, MjDeleter> compile_mjcf(const std::string& xml) {
  std::string error;
  mjModel* m = compile_mjcf_in_memory(xml, {}, error);
  EXPECT_NE(m, nullptr) << error << "\n" << xml;
  return std::unique_ptr<mjModel, MjDeleter>(m);
}

}  // namespace safehands::testing
