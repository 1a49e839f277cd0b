// Checkpoint files: everything a run needs to continue bit-exactly (both agents with their
// optimizer states and normalisers, the training loop's state, and the env's snapshot; the
// action noise is a counter-based function of (seed, iteration), so no RNG stream is stored).
// Layout: "SHCKPT\r\n" magic, uint32 format version, uint64 payload size, uint32 CRC32C of the
// payload, then the payload: task, algorithm, macpao mode, seed, iteration, the number of ranks
// R, for each rank its learner section and env section, then the run section. Written to a temporary file in the same directory, flushed, then renamed
// over the target, so a crash leaves the old checkpoint or the new one, never half of one.
// Reading refuses, with the file's name and the reason, a missing file, another format, a
// truncated or corrupt one (checksum), and one of another task, algorithm or network.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "rl/trainer.hpp"

namespace safehands::rl {

struct CheckpointInfo {
  std::string task, algorithm, macpao_mode;
  std::uint64_t seed = 0;
  long iteration = 0;
};

struct Checkpoint {
  CheckpointInfo info;
  // The sections, verified by the checksum: a learner and an env section per rank (one for a
  // single-process run; the agents are the same in every rank's), and the run's.
  std::vector<std::vector<std::uint8_t>> learner, env;
  std::vector<std::uint8_t> run;
  int ranks() const { return int(learner.size()); }
};

// In a data-parallel run every rank calls it: rank 0 gathers the others' sections and writes.
void write_checkpoint(const std::string& path, Trainer& trainer, const std::string& task,
                      const std::vector<std::uint8_t>& run_section = {});
// Reads and verifies a checkpoint file (throws std::runtime_error naming the file).
Checkpoint read_checkpoint(const std::string& path);
// The file's bytes, unverified (parse_checkpoint verifies them): the reading half of read_checkpoint.
std::string read_checkpoint_bytes(const std::string& path);
// The same from the file's bytes; `path` names it in messages.
Checkpoint parse_checkpoint(std::span<const std::uint8_t> bytes, const std::string& path);
// Puts a trainer (built with the run's config on an env of the same task and size) in the
// checkpoint's state, env included (its rank's sections). Throws if task, algorithm, shapes or
// the number of ranks differ.
void restore_trainer(const Checkpoint& ckpt, const std::string& path, Trainer& trainer, const std::string& task);
// Only the agents (for evaluation on an env of any size): the learner section's first part.
void restore_agents(const Checkpoint& ckpt, const std::string& path, std::vector<Agent>& agents);

}  // namespace safehands::rl
