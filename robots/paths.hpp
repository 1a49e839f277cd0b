// Where safehands finds the files it ships, the robot models and the configs, so that a built,
// moved or installed binary finds them. The first that holds both wins:
//   1. $SAFEHANDS_DATA/{models,configs};
//   2. the install layout next to the executable: <prefix>/share/safehands/{models,configs} for
//      <prefix>/bin/safehands (cmake --install);
//   3. the source tree the binary was built from: robots/models and configs.
#pragma once

#include <string>

namespace safehands {

std::string models_dir();   // robot and object models (URDF, meshes)
std::string configs_dir();  // task and algorithm defaults (YAML)
// Which of the three places the two came from ("SAFEHANDS_DATA", "install", "source tree").
std::string data_origin();

}  // namespace safehands
