// Fuzz target: the checkpoint reader and the restore of a trainer and of agents from it. The
// input is a checkpoint file; its CRC32C field (bytes 20-23, rl/checkpoint.hpp) is set to the
// payload's checksum first, so the fuzzer reaches the sections instead of stopping at the
// checksum. The sections are restored into a small Hand Over trainer (2 envs, MACPAO, a 2 x 16
// network) whose checkpoint is the seed input: every refusal is a std::runtime_error naming
// the file, never anything else.
//
// SAFEHANDS_FUZZ_WRITE_SEED=FILE writes that trainer's checkpoint (after one iteration) to FILE
// at start-up: tools/fuzz.sh makes the seed of the current format this way.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <vector>

#include "rl/checkpoint.hpp"
#include "rl/task_env.hpp"

namespace {

struct Target {
  std::unique_ptr<safehands::VecEnv> env;
  std::unique_ptr<safehands::TaskEnv> adapter;
  std::unique_ptr<safehands::rl::Trainer> trainer;
};

Target& target() {
  static Target t = [] {
    using namespace safehands;
    Target t;
    EnvConfig ec;
    ec.num_envs = 2;
    t.env = make_env(Task::kHandOver, ec);
    t.adapter = std::make_unique<TaskEnv>(*t.env);
    rl::TrainConfig tc;
    tc.rollout = 4;
    tc.network.hidden = 16;
    tc.network.blocks = 2;
    t.trainer = std::make_unique<rl::Trainer>(*t.adapter, tc);
    return t;
  }();
  return t;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  Target& t = target();
  if (const char* seed = std::getenv("SAFEHANDS_FUZZ_WRITE_SEED")) {
    t.trainer->iterate();
    safehands::rl::write_checkpoint(seed, *t.trainer, "hand_over");
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace safehands;
  constexpr std::size_t kHeader = 24, kCrcAt = 20;
  std::vector<std::uint8_t> file(data, data + size);
  if (file.size() >= kHeader) {
    const std::uint32_t crc = crc32c(file.data() + kHeader, file.size() - kHeader);
    std::memcpy(file.data() + kCrcAt, &crc, 4);
  }
  Target& t = target();
  try {
    const rl::Checkpoint c = rl::parse_checkpoint(file, "fuzz.ckpt");
    std::vector<rl::Agent> agents = t.trainer->agents;
    rl::restore_agents(c, "fuzz.ckpt", agents);
    rl::restore_trainer(c, "fuzz.ckpt", *t.trainer, "hand_over");
  } catch (const std::runtime_error&) {
  }
  return 0;
}
