#include "tools/run_dir.hpp"

#include "tools/build_info.hpp"

#include <nlohmann/json.hpp>
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace safehands::tools {

namespace fs = std::filesystem;

namespace {
std::string local_time(const char* format) {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  localtime_r(&t, &tm);
  char b[64];
  std::strftime(b, sizeof(b), format, &tm);
  return b;
}

}  // namespace

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown";
}

double available_memory_bytes() {
  std::ifstream in("/proc/meminfo");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("MemAvailable:", 0) == 0) return std::stod(line.substr(13)) * 1024.0;  // the file says kB
  return 0;
}

std::string default_run_dir(const std::string& root, const std::string& task, const std::string& algo,
                            unsigned long long seed) {
  return root + "/" + task + "/" + algo + "/seed-" + std::to_string(seed) + "-" + local_time("%Y%m%d-%H%M%S");
}

void check_new_run_dir(const std::string& dir) {
  if (fs::exists(dir) && !(fs::is_directory(dir) && fs::is_empty(dir)))
    throw std::runtime_error("run directory " + dir +
                             " already exists and is not empty: pass --resume to continue it, or choose another "
                             "--run-dir (nothing was overwritten)");
}

void create_run_dir(const std::string& dir) {
  check_new_run_dir(dir);
  fs::create_directories(fs::path(dir) / "checkpoints");
}

void check_run_dir(const std::string& dir) {
  if (!fs::is_directory(dir)) throw std::runtime_error(dir + ": no such run directory");
  if (!fs::exists(fs::path(dir) / "config.yaml"))
    throw std::runtime_error(dir + " is not a run directory (no config.yaml)");
  if (list_checkpoints(dir).empty())
    throw std::runtime_error(dir + " holds no checkpoint (checkpoints/*.ckpt): nothing to resume or evaluate");
}

std::vector<std::string> list_checkpoints(const std::string& dir) {
  std::vector<std::string> out;
  const fs::path c = fs::path(dir) / "checkpoints";
  if (!fs::is_directory(c)) return out;
  for (const auto& e : fs::directory_iterator(c))
    if (e.path().extension() == ".ckpt") out.push_back(e.path().stem().string());
  std::sort(out.begin(), out.end());
  return out;
}

std::string iteration_stem(long iteration) {
  char b[32];
  std::snprintf(b, sizeof(b), "iter-%06ld", iteration);
  return b;
}

std::optional<long> iteration_of_stem(const std::string& stem) {
  const bool ok = stem.size() > 5 && stem.size() <= 5 + 9 && stem.rfind("iter-", 0) == 0 &&
                  stem.find_first_not_of("0123456789", 5) == std::string::npos;
  return ok ? std::optional<long>(std::stol(stem.substr(5))) : std::nullopt;
}

std::string checkpoint_path(const std::string& dir, const std::string& which) {
  std::string stem = which;
  // a name, never a path: a checkpoint of this run only
  const bool digits = !which.empty() && which.size() <= 9 && which.find_first_not_of("0123456789") == std::string::npos;
  if (!digits && !iteration_of_stem(which) && which != "latest" && which != "best")
    throw std::invalid_argument("--checkpoint '" + which + "': give latest, best, an iteration number or iter-N (a "
                                "checkpoint of the run " + dir + ")");
  if (digits) stem = iteration_stem(std::stol(which));
  const fs::path p = fs::path(dir) / "checkpoints" / (stem + ".ckpt");
  if (!fs::exists(p)) {
    std::string have;
    for (const std::string& s : list_checkpoints(dir)) have += (have.empty() ? "" : ", ") + s;
    throw std::runtime_error("checkpoint " + p.string() + " does not exist (" +
                             (have.empty() ? std::string("the run has none") : "the run has: " + have) + ")");
  }
  return p.string();
}

std::string resume_checkpoint_path(const std::string& dir, long latest_iteration) {
  long newest = latest_iteration;
  std::string path = latest_iteration >= 0 ? (fs::path(dir) / "checkpoints" / "latest.ckpt").string() : "";
  for (const std::string& stem : list_checkpoints(dir)) {
    const std::optional<long> n = iteration_of_stem(stem);
    if (n && *n > newest) newest = *n, path = (fs::path(dir) / "checkpoints" / (stem + ".ckpt")).string();
  }
  if (path.empty()) throw std::runtime_error(dir + " holds no checkpoint to resume from (checkpoints/latest.ckpt)");
  return path;
}

void write_meta(const std::string& dir, int threads, int ranks, const std::string& command_line) {
  const BuildInfo build = build_info();
  bool dirty = false;
  nlohmann::json j;
  j["version"] = build.version;
  j["git_commit"] = source_commit(&dirty);
  j["git_dirty"] = dirty;
  j["cpu"] = cpu_model();
  j["cores"] = int(sysconf(_SC_NPROCESSORS_ONLN));
  j["threads"] = threads;  // per rank
  j["ranks"] = ranks;      // processes of a data-parallel run (mpirun -np)
  j["compiler"] = build.compiler;
  j["build_type"] = build.build_type;
  j["cxx_flags"] = build.cxx_flags;
  j["libraries"] = build.libraries;
  j["data"] = build.data;
  char host[256] = {0};
  gethostname(host, sizeof(host) - 1);
  j["host"] = host;
  j["started"] = local_time("%Y-%m-%dT%H:%M:%S%z");
  j["command"] = command_line;
  write_file_atomically(dir + "/meta.json", j.dump(2) + "\n");
}

void record_resume(const std::string& dir, const std::string& command_line, long iteration) {
  const std::string path = dir + "/meta.json";
  nlohmann::json j;
  try {
    std::ifstream in(path);
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(path + ": not the run's meta record (" + e.what() + ")");
  }
  bool dirty = false;
  const std::string commit = source_commit(&dirty);
  j["resumes"].push_back({{"time", local_time("%Y-%m-%dT%H:%M:%S%z")},
                          {"command", command_line},
                          {"git_commit", commit},
                          {"git_dirty", dirty},
                          {"from_iteration", iteration}});
  write_file_atomically(path, j.dump(2) + "\n");
}

RunLock::RunLock(const std::string& dir) {
  const std::string path = dir + "/.lock";
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error(path + ": cannot open the run's lock file: " + std::strerror(errno));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd_);
    fd_ = -1;
    throw std::runtime_error(dir + ": another safehands process is training in this run directory");
  }
}

RunLock::~RunLock() {
  if (fd_ >= 0) ::close(fd_);
}

int remove_stale_temporaries(const std::string& dir) {
  int removed = 0;
  const fs::path c = fs::path(dir) / "checkpoints";
  if (!fs::is_directory(c)) return 0;
  for (const auto& e : fs::directory_iterator(c))
    if (e.path().extension() == ".tmp") removed += fs::remove(e.path()) ? 1 : 0;
  return removed;
}

}  // namespace safehands::tools
