// What a binary is: its version, the commit and flags it was built from, the libraries it was
// built against, and where it finds its models and configs. `safehands --version` prints it and
// every run's meta.json records it.
#pragma once

#include <string>

namespace safehands::tools {

struct BuildInfo {
  std::string version;      // the project's
  std::string commit;       // the source tree's git commit, "+dirty" if it had changes; "unknown" without git
  std::string build_type;   // CMake's
  std::string compiler;
  std::string cxx_flags;    // every flag the sources were compiled with (-march=native, -ffp-contract=off, ...)
  std::string libraries;    // "Eigen 3.4.0, FCL 0.7.0, libccd 2.1, urdfdom 3.0.0"
  std::string data;         // the models and configs folders and where they were found
};

BuildInfo build_info();
// The commit the binary was built from ("unknown" without git), and whether tracked files had
// changes then.
std::string source_commit(bool* dirty = nullptr);

}  // namespace safehands::tools
