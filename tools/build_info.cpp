#include "tools/build_info.hpp"

#include <Eigen/Core>

#include "rl/gemm.hpp"

#include "git_info.hpp"  // generated at build time (tools/git_info.cmake)
#include "robots/paths.hpp"

namespace safehands::tools {

std::string source_commit(bool* dirty) {
  if (dirty) *dirty = SAFEHANDS_GIT_DIRTY;
  return SAFEHANDS_GIT_COMMIT;
}

BuildInfo build_info() {
  BuildInfo b;
  b.version = SAFEHANDS_VERSION;
  bool dirty = false;
  b.commit = source_commit(&dirty);
  if (dirty) b.commit += "+dirty";
  b.build_type = SAFEHANDS_BUILD_TYPE;
#ifdef __clang__
  b.compiler = std::string("clang ") + __clang_version__;
#else
  b.compiler = std::string("GCC ") + __VERSION__;
#endif
  b.cxx_flags = SAFEHANDS_CXX_FLAGS;
  b.libraries = "Eigen " + std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) + "." +
                std::to_string(EIGEN_MINOR_VERSION) + ", " + SAFEHANDS_LIBRARY_VERSIONS + ", " + rl::onednn_version();
  b.data = "models " + models_dir() + ", configs " + configs_dir() + " (" + data_origin() + ")";
  return b;
}

}  // namespace safehands::tools
