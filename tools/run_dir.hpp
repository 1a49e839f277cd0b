// Run directories: runs/<task>/<algo>/seed-<seed>-<YYYYmmdd-HHMMSS>/ holding
//   config.yaml  the resolved config (every key)       meta.json  commit, dirty flag, CPU, threads,
//   progress.csv one row per iteration                              compiler, build type, command
//   events.out.tfevents.*  TensorBoard scalars         curves.png return and cost against env-steps
//   checkpoints/latest.ckpt, best.ckpt (+ best.json), iter-NNNNNN.ckpt every checkpoint_every
// Nothing in an existing run directory is overwritten unless the run is resumed.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "common/archive.hpp"

namespace safehands::tools {

// runs/<task>/<algo>/seed-<seed>-<local time> under `root`.
std::string default_run_dir(const std::string& root, const std::string& task, const std::string& algo,
                            unsigned long long seed);
// Throws std::runtime_error if `dir` exists and is not empty (a new run may not go there).
void check_new_run_dir(const std::string& dir);
// Creates a fresh run directory; throws std::runtime_error if it exists and is not empty.
void create_run_dir(const std::string& dir);
// Throws std::runtime_error, naming the directory, unless it holds config.yaml and a checkpoint.
void check_run_dir(const std::string& dir);
// A numbered checkpoint's stem, "iter-000120", and the iteration of a stem of that form (up to
// nine digits; nothing for any other name).
std::string iteration_stem(long iteration);
std::optional<long> iteration_of_stem(const std::string& stem);
// checkpoints/<which>.ckpt: which is latest, best or an iteration number; throws, listing the
// checkpoints there, if it does not exist.
std::string checkpoint_path(const std::string& dir, const std::string& which);
std::vector<std::string> list_checkpoints(const std::string& dir);
// The checkpoint a resume continues from: checkpoints/latest.ckpt, unless a numbered one of a
// later iteration exists (written at checkpoint_every, between two rewrites of latest, before
// the process was killed). `latest_iteration` is latest's iteration (-1 if it does not exist).
std::string resume_checkpoint_path(const std::string& dir, long latest_iteration);

// The run's records are written with write_file_atomically (common/archive.hpp, included here).
// The CPU's model name from /proc/cpuinfo ("unknown" if it has none).
std::string cpu_model();
// MemAvailable of /proc/meminfo in bytes (0 if unknown).
double available_memory_bytes();
// meta.json: git commit and dirty flag of the source tree, CPU model, threads, compiler, build
// type and flags, host, start time, the command line.
void write_meta(const std::string& dir, int threads, int ranks, const std::string& command_line);
// Appends {time, command, commit, iteration} to meta.json's "resumes" list.
void record_resume(const std::string& dir, const std::string& command_line, long iteration);

// Held by the process training in a run directory (an flock on DIR/.lock, released when the
// process ends, however it ends): a second `train` in the same directory is refused.
class RunLock {
 public:
  explicit RunLock(const std::string& dir);  // throws std::runtime_error if another process holds it
  ~RunLock();
  RunLock(const RunLock&) = delete;
  RunLock& operator=(const RunLock&) = delete;

 private:
  int fd_ = -1;
};

// Removes checkpoints/*.tmp left by a process killed while writing a checkpoint; returns how many.
int remove_stale_temporaries(const std::string& dir);

}  // namespace safehands::tools
