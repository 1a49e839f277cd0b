#include "robots/paths.hpp"

#include <cstdlib>
#include <filesystem>

namespace safehands {

namespace fs = std::filesystem;

namespace {
struct DataDirs {
  std::string models, configs, origin;
};

bool both(const fs::path& models, const fs::path& configs) {
  std::error_code ec;
  return fs::is_directory(models, ec) && fs::is_directory(configs, ec);
}

DataDirs find_data() {
  if (const char* env = std::getenv("SAFEHANDS_DATA"); env && *env) {
    const fs::path root(env);
    if (both(root / "models", root / "configs")) return {(root / "models").string(), (root / "configs").string(), "SAFEHANDS_DATA"};
  }
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path share = exe.parent_path().parent_path() / "share" / "safehands";
    if (both(share / "models", share / "configs")) return {(share / "models").string(), (share / "configs").string(), "install"};
  }
  return {SAFEHANDS_SOURCE_DIR "/robots/models", SAFEHANDS_SOURCE_DIR "/configs", "source tree"};
}

const DataDirs& data() {
  static const DataDirs dirs = find_data();
  return dirs;
}
}  // namespace

std::string models_dir() { return data().models; }
std::string configs_dir() { return data().configs; }
std::string data_origin() { return data().origin; }

}  // namespace safehands
