// safehands bench: runs the Google Benchmark suites (build/bench/*_bench) on the rows that
// summarize the project, and prints one table: physics steps/s (smooth dynamics, and with
// contacts) and env-steps/s per task for 1 and 2 threads with the MuJoCo ratios, the learner's
// GEMM rate against Eigen's peak, and training env-steps/s with the learner in the loop, with
// the machine it ran on. --json FILE writes the table as JSON. The suites themselves measure
// more (every env count, every stage): run them directly for that.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <thread>
#include <vector>
#include <unistd.h>

#include "tools/commands.hpp"
#include "tools/run_dir.hpp"

namespace safehands::tools {

namespace {

struct Suite {
  const char* binary;
  const char* filter;
  const char* what;
};

const Suite kSuites[] = {
    {"engine_bench", "BM_Step/simd_float/(1024|8192)/|BM_MujocoStep", "smooth dynamics, two 24-DoF hands + a free body"},
    {"contact_bench", "BM_ContactStep/simd_float/(64|1024)/|BM_MujocoContactStep", "full step with contacts"},
    {"env_bench", "BM_Env/", "task env-steps, random actions"},
    {"learner_bench", "BM_GemmPeak|BM_MlpPass|BM_HandOverIteration", "learner"},
};

nlohmann::json run_suite(const Suite& s, bool quick) {
  // beside the safehands executable (an install), else in the build tree it was built in
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  std::string exe = (self.parent_path() / s.binary).string();
  if (ec || !std::filesystem::exists(exe)) exe = std::string(SAFEHANDS_BENCH_DIR) + "/" + s.binary;
  if (!std::filesystem::exists(exe))
    throw std::runtime_error(exe + " not found: build the benchmarks first (tools/setup.sh builds everything)");
  const std::string out = std::filesystem::temp_directory_path() / ("safehands_bench_" + std::to_string(::getpid()) +
                                                                     "_" + s.binary + ".json");
  const std::string log = out + ".log";  // the suite's console output, shown if it fails
  std::string cmd = "'" + exe + "' --benchmark_filter='" + s.filter + "' --benchmark_out='" + out +
                    "' --benchmark_out_format=json > '" + log + "' 2>&1";
  if (quick) cmd += " --benchmark_min_time=0.01";
  std::printf("running %s (%s)...\n", s.binary, s.what);
  std::fflush(stdout);
  if (std::system(cmd.c_str()) != 0) {
    std::ifstream err(log);
    std::fprintf(stderr, "%s", std::string(std::istreambuf_iterator<char>(err), {}).c_str());
    throw std::runtime_error(exe + " failed (its output is above)");
  }
  std::filesystem::remove(log);
  std::ifstream in(out);
  nlohmann::json j = nlohmann::json::parse(in);
  std::filesystem::remove(out);
  return j;
}

double number(const nlohmann::json& b, const char* key) { return b.contains(key) ? b[key].get<double>() : -1; }

// The rate a row reports and its unit.
struct Rate {
  double value;
  const char* unit;
};
Rate rate_of(const nlohmann::json& r) {
  const std::string suite = r["suite"];
  if (r.contains("gflops")) return {number(r, "gflops"), "GFLOP/s"};
  if (r.contains("env_steps_per_s")) return {number(r, "env_steps_per_s"), "env-steps/s"};
  if (r.contains("samples_per_s")) return {number(r, "samples_per_s"), "samples/s"};
  if (suite == "env_bench") return {number(r, "items_per_second"), "env-steps/s"};
  if (suite == "learner_bench") return {number(r, "items_per_second"), "samples/s"};
  return {number(r, "items_per_second"), "env physics steps/s"};
}

// The name without its thread-count part (the last "threads:N" or "/N" component equal to N).
std::string without_threads(const std::string& name, int threads) {
  std::vector<std::string> parts;
  for (size_t a = 0, b; a <= name.size(); a = b + 1) {
    b = name.find('/', a);
    if (b == std::string::npos) b = name.size();
    parts.push_back(name.substr(a, b - a));
  }
  const std::string n = std::to_string(threads);
  for (size_t i = parts.size(); i-- > 1;)
    if (parts[i] == n || parts[i] == "threads:" + n) {
      parts.erase(parts.begin() + long(i));
      break;
    }
  std::string out;
  for (const std::string& p : parts) out += (out.empty() ? "" : "/") + p;
  return out;
}

}  // namespace

std::vector<std::string> thread_scaling_warnings(const std::vector<BenchRate>& rows) {
  std::vector<std::string> out;
  for (size_t i = 0; i < rows.size(); ++i)
    for (size_t j = 0; j < rows.size(); ++j) {
      const BenchRate &few = rows[i], &more = rows[j];
      if (few.threads >= more.threads || without_threads(few.name, few.threads) != without_threads(more.name, more.threads))
        continue;
      if (more.rate < few.rate) {
        char b[512];
        std::snprintf(b, sizeof b, "%s: %d threads ran slower than %d (%.4g against %.4g per second): the machine was "
                      "busy during the run, do not quote these figures", without_threads(few.name, few.threads).c_str(),
                      more.threads, few.threads, more.rate, few.rate);
        out.push_back(b);
      }
    }
  return out;
}

int bench_command(const BenchOptions& o) {
  nlohmann::json table = nlohmann::json::array();
  std::printf("machine: %s, %u cores\n", cpu_model().c_str(), std::thread::hardware_concurrency());
  const int suites = int(std::size(kSuites));
  for (int k = 0; k < suites; ++k) {
    const Suite& s = kSuites[k];
    std::printf("[%d/%d] ", k + 1, suites);
    const nlohmann::json result = run_suite(s, o.quick);
    for (const auto& b : result["benchmarks"]) {
      nlohmann::json row;
      row["suite"] = s.binary;
      row["name"] = b["name"];
      for (const char* key : {"items_per_second", "ratio_vs_mujoco", "threads", "env_steps_per_s", "learner_share",
                              "gflops", "fraction_of_peak", "samples_per_s", "physics_share", "bytes_per_env"})
        if (b.contains(key)) row[key] = b[key];
      table.push_back(row);
    }
  }
  std::printf("\n%-56s %10s %-20s %9s %7s  %s\n", "benchmark", "rate", "unit", "vs MuJoCo", "threads", "notes");
  std::vector<BenchRate> scaling;
  for (const auto& r : table) {
    const Rate rate = rate_of(r);
    char notes[128] = "";
    if (r.contains("learner_share")) std::snprintf(notes, sizeof(notes), "learner %.0f%% of the wall time", 100 * number(r, "learner_share"));
    else if (r.contains("fraction_of_peak")) std::snprintf(notes, sizeof(notes), "%.0f%% of the GEMM peak", 100 * number(r, "fraction_of_peak"));
    else if (r.contains("physics_share")) std::snprintf(notes, sizeof(notes), "physics %.0f%%", 100 * number(r, "physics_share"));
    char ratio[32] = "";
    if (r.contains("ratio_vs_mujoco")) std::snprintf(ratio, sizeof(ratio), "%.2fx", number(r, "ratio_vs_mujoco"));
    char threads[16] = "";
    if (r.contains("threads")) {
      std::snprintf(threads, sizeof(threads), "%.0f", number(r, "threads"));
      scaling.push_back({r["name"].get<std::string>(), int(number(r, "threads")), rate.value});
    }
    std::printf("%-56s %10.4g %-20s %9s %7s  %s\n", r["name"].get<std::string>().c_str(), rate.value, rate.unit, ratio,
                threads, notes);
  }
  for (const std::string& w : thread_scaling_warnings(scaling)) std::printf("warning: %s\n", w.c_str());
  if (!o.json_out.empty()) {
    nlohmann::json j;
    j["machine"] = {{"cpu", cpu_model()}, {"cores", std::thread::hardware_concurrency()}};
    j["rows"] = table;
    write_file_atomically(o.json_out, j.dump(2) + "\n");
    std::printf("wrote %s\n", o.json_out.c_str());
  }
  return 0;
}

}  // namespace safehands::tools
