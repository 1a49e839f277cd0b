// The safehands command inside a test process: cli({"train", "--task", ...}) runs it as `main`
// would and returns its exit code.
#pragma once

#include <string>
#include <vector>

#include "tools/commands.hpp"

namespace safehands::tools {

inline int cli(std::vector<std::string> args) {
  args.insert(args.begin(), "safehands");
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  return run_cli(int(argv.size()), argv.data());
}

}  // namespace safehands::tools
