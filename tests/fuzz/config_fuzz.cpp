// Fuzz target: the run configuration, as YAML text and as --set assignments. Lines starting
// with "--set " are applied as assignments after the rest, which is read as a YAML file.
// Errors are std::invalid_argument naming the source; an accepted configuration must survive
// a round trip: its YAML dump read back gives the same dump.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "tools/run_config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace safehands::tools;
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  std::string yaml, line;
  std::vector<std::string> assignments;
  while (std::getline(in, line)) {
    if (line.rfind("--set ", 0) == 0)
      assignments.push_back(line.substr(6));
    else
      yaml += line + "\n";
  }
  RunConfig config;
  try {
    apply_yaml_text(config, yaml, "fuzz.yaml");
    for (const std::string& a : assignments) apply_override(config, a);
  } catch (const std::invalid_argument&) {
    return 0;
  }
  const std::string dump = to_yaml(config);
  RunConfig again;
  apply_yaml_text(again, dump, "dump.yaml");  // throws (and so fails) if the dump is not valid
  if (to_yaml(again) != dump) std::abort();
  return 0;
}
