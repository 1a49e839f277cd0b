#include "tools/build_info.hpp"

#include <Eigen/Core>
#include <array>
#include <cstdio>
#include <memory>

#include "robots/paths.hpp"

namespace safehands::tools {

namespace {
std::string command_output(const std::string& cmd) {
  std::array<char, 256> buf{};
  std::string out;
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(cmd.c_str(), "r"), pclose);
  if (!pipe) return out;
  while (fgets(buf.data(), buf.size(), pipe.get())) out += buf.data();
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return out;
}
}  // namespace

std::string source_commit(bool* dirty) {
  const std::string src = SAFEHANDS_SOURCE_DIR;
  std::string commit = command_output("git -C '" + src + "' rev-parse HEAD 2>/dev/null");
  const bool changed = !command_output("git -C '" + src + "' status --porcelain --untracked-files=no 2>/dev/null").empty();
  if (dirty) *dirty = changed;
  return commit.empty() ? "unknown" : commit;
}

BuildInfo build_info() {
  BuildInfo b;
  b.version = SAFEHANDS_VERSION;
  bool dirty = false;
  b.commit = source_commit(&dirty);
  if (dirty) b.commit += "+dirty";
  b.build_type = SAFEHANDS_BUILD_TYPE;
  b.compiler = std::string("GCC ") + __VERSION__;
  b.cxx_flags = SAFEHANDS_CXX_FLAGS;
  b.libraries = "Eigen " + std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) + "." +
                std::to_string(EIGEN_MINOR_VERSION) + ", " + SAFEHANDS_LIBRARY_VERSIONS;
  b.data = "models " + models_dir() + ", configs " + configs_dir() + " (" + data_origin() + ")";
  return b;
}

}  // namespace safehands::tools
