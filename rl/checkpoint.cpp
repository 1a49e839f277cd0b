#include "rl/checkpoint.hpp"

#include <cstring>
#include <span>
#include <stdexcept>

namespace safehands::rl {

namespace {
constexpr char kMagic[8] = {'S', 'H', 'C', 'K', 'P', 'T', '\r', '\n'};
// 2: the physics snapshot no longer holds the subspace derivatives (engine/motion_subspace.hpp)
// 3: nor the block work arrays (cinert, cdof, qH, qfrc_smooth, qfrc_actuator; engine/data.hpp)
// 4: nor xipos, qM, qfrc_bias and actuator_implicit, now work arrays too
// 7: the run section
// 8: the Lagrange multipliers' PID memory
// 9: a learner and an env section per rank
constexpr std::uint32_t kVersion = 9;
constexpr size_t kHeaderBytes = sizeof(kMagic) + 4 + 8 + 4;

[[noreturn]] void fail(const std::string& path, const std::string& why) {
  throw std::runtime_error("checkpoint " + path + ": " + why);
}
}  // namespace

void write_checkpoint(const std::string& path, Trainer& trainer, const std::string& task,
                      const std::vector<std::uint8_t>& run_section) {
  ArchiveWriter learner, mine, payload;
  trainer.save_learner(learner);
  mine.vector(learner.bytes);
  mine.vector(trainer.env().snapshot());
  const std::vector<std::vector<std::uint8_t>> ranks = trainer.comm().gather(mine.bytes);
  if (trainer.comm().rank() != 0) return;
  payload.string(task);
  payload.string(algorithm_name(trainer.config.algorithm));
  payload.string(macpao_mode_name(trainer.config.macpao_mode));
  payload.value<std::uint64_t>(trainer.config.seed);
  payload.value<std::int64_t>(trainer.iteration());
  payload.value<std::uint32_t>(std::uint32_t(ranks.size()));
  for (const auto& r : ranks) payload.raw(r.data(), r.size());  // its learner and env sections
  payload.vector(run_section);

  ArchiveWriter file;
  file.raw(kMagic, sizeof(kMagic));
  file.value<std::uint32_t>(kVersion);
  file.value<std::uint64_t>(payload.bytes.size());
  file.value<std::uint32_t>(crc32c(payload.bytes.data(), payload.bytes.size()));
  file.raw(payload.bytes.data(), payload.bytes.size());

  try {
    write_file_atomically(path, file.bytes.data(), file.bytes.size());
  } catch (const std::runtime_error& e) {
    fail(path, e.what());
  }
}

std::string read_checkpoint_bytes(const std::string& path) {
  constexpr std::uintmax_t kMaxCheckpointBytes = 1ull << 36;
  try {
    return read_regular_file(path, kMaxCheckpointBytes, "a checkpoint");
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(std::string("checkpoint ") + e.what());  // the message starts with the path
  }
}

Checkpoint read_checkpoint(const std::string& path) {
  const std::string file = read_checkpoint_bytes(path);
  return parse_checkpoint(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(file.data()), file.size()),
                          path);
}

Checkpoint parse_checkpoint(std::span<const std::uint8_t> bytes, const std::string& path) {
  if (bytes.size() < kHeaderBytes || std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0)
    fail(path, "not a safehands checkpoint (bad magic or shorter than its header)");
  ArchiveReader header(bytes, "checkpoint " + path);
  char magic[sizeof(kMagic)];
  header.raw(magic, sizeof(magic), "magic");
  const auto version = header.value<std::uint32_t>("version");
  if (version != kVersion)
    fail(path, "format version " + std::to_string(version) + ", this build reads " + std::to_string(kVersion));
  const auto size = header.value<std::uint64_t>("payload size");
  const auto crc = header.value<std::uint32_t>("checksum");
  if (size != header.remaining())
    fail(path, "truncated or padded: the header announces " + std::to_string(size) + " payload bytes, the file has " +
                   std::to_string(header.remaining()));
  const std::uint8_t* payload_bytes = bytes.data() + kHeaderBytes;
  if (crc32c(payload_bytes, size) != crc) fail(path, "corrupt: the CRC32C checksum does not match");

  ArchiveReader payload(std::span<const std::uint8_t>(payload_bytes, size), "checkpoint " + path);
  Checkpoint c;
  c.info.task = payload.string("task");
  c.info.algorithm = payload.string("algorithm");
  c.info.macpao_mode = payload.string("macpao mode");
  c.info.seed = payload.value<std::uint64_t>("seed");
  c.info.iteration = long(payload.value<std::int64_t>("iteration"));
  const auto ranks = payload.value<std::uint32_t>("rank count");
  constexpr std::uint32_t kMaxRanks = 1u << 20;
  if (ranks < 1 || ranks > kMaxRanks) fail(path, "a rank count of " + std::to_string(ranks));
  for (std::uint32_t r = 0; r < ranks; ++r) {
    c.learner.push_back(payload.any_vector<std::uint8_t>("learner section"));
    c.env.push_back(payload.any_vector<std::uint8_t>("env section"));
  }
  c.run = payload.any_vector<std::uint8_t>("run section");
  if (payload.remaining() != 0) fail(path, "trailing bytes after the run section");
  return c;
}

void restore_trainer(const Checkpoint& c, const std::string& path, Trainer& trainer, const std::string& task) {
  if (c.info.task != task) fail(path, "is a '" + c.info.task + "' checkpoint, this run's task is '" + task + "'");
  const std::string algorithm = algorithm_name(trainer.config.algorithm), mode = macpao_mode_name(trainer.config.macpao_mode);
  if (c.info.algorithm != algorithm || c.info.macpao_mode != mode)
    fail(path, "is a '" + c.info.algorithm + "' (" + c.info.macpao_mode + ") checkpoint, this run's algorithm is '" +
                   algorithm + "' (" + mode + ")");
  if (c.info.seed != trainer.config.seed)
    fail(path, "was written with seed " + std::to_string(c.info.seed) + ", this run has seed " +
                   std::to_string(trainer.config.seed));
  const int rank = trainer.comm().rank(), ranks = trainer.comm().size();
  if (c.ranks() != ranks)
    fail(path, "was written by a run of " + std::to_string(c.ranks()) + " rank(s), this one has " +
                   std::to_string(ranks) +
                   (c.ranks() > 1 ? " (resume it with mpirun -np " + std::to_string(c.ranks()) + ")" : ""));
  ArchiveReader learner(c.learner[size_t(rank)], "checkpoint " + path + " (learner)");
  trainer.load_learner(learner);
  if (learner.remaining() != 0) learner.fail("trailing bytes");
  try {
    trainer.env().restore(c.env[size_t(rank)]);
  } catch (const std::runtime_error& e) {
    fail(path, e.what());
  }
}

void restore_agents(const Checkpoint& c, const std::string& path, std::vector<Agent>& agents) {
  ArchiveReader learner(c.learner.at(0), "checkpoint " + path + " (learner)");
  for (Agent& a : agents) load_agent(learner, a);
}

}  // namespace safehands::rl
