// The subcommands of the safehands command, each a function over its parsed options (cli.cpp
// parses them with CLI11). They print to stdout, throw std::exception with a message that names
// the bad input, and return the process exit code.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace safehands::tools {

struct TrainOptions {
  std::string task = "hand_over", algo = "macpao";
  std::vector<std::string> config_files, sets;
  std::optional<int> num_envs, threads, iterations;
  std::optional<unsigned long long> seed;
  std::string run_dir;            // "" : runs/<task>/<algo>/seed-<seed>-<time>
  std::string runs_root = "runs";
  std::string resume;             // a run directory to continue from its latest checkpoint
  std::string command_line;       // for meta.json
};
int train_command(const TrainOptions& o);

struct EvalOptions {
  std::string run_dir, checkpoint = "latest";
  int episodes = 100;
  std::optional<int> num_envs;
  std::string dump_actions;  // an .npz of the first step's observations and mean actions ("" : none)
};
int eval_command(const EvalOptions& o);

struct ExportOptions {
  std::string run_dir, checkpoint = "best", out;
};
int export_command(const ExportOptions& o);

struct BenchOptions {
  std::string json_out;
  bool quick = false;  // shorter measurements (for smoke tests)
};
int bench_command(const BenchOptions& o);
// A benchmark row measured at some thread count; the rows of one benchmark differ only in it.
struct BenchRate {
  std::string name;  // Google Benchmark's name, with the thread count as a "/N/" or "threads:N" part
  int threads = 1;
  double rate = 0;
};
// One warning per benchmark whose rate with more threads is below its rate with fewer: the
// machine was busy while it ran (or the work does not scale), and its figures are not to quote.
std::vector<std::string> thread_scaling_warnings(const std::vector<BenchRate>& rows);

int info_command(const std::string& model_path);
int task_info_command(const std::string& task);

// A still of a task's scene after `steps` physics steps (--out FILE.png), or a video of recorded
// episodes (--video FILE.mp4|.gif) from a run's policy or a task with a zero or random policy.
struct RenderOptions {
  std::string task, out;
  int steps = 60;
  int width = 0, height = 0;  // 0: 960 x 640 for a still, 480 x 320 for a video
  std::string video, run_dir, checkpoint = "best", policy = "zero";
  int episodes = 1, every = 2;
  unsigned long long seed = 1;
};
int render_command(const RenderOptions& o);

struct ReplayOptions {
  std::string run_dir, checkpoint = "best";  // from a run's policy
  std::string task, policy = "zero";          // or a task with a zero or random policy
  int episodes = 4;
  unsigned long long seed = 1;
  std::string out;                            // default: DIR/replay-<checkpoint>.html or <task>-<policy>.html
};
int replay_command(const ReplayOptions& o);

struct SimulateOptions {
  std::string task = "hand_over";
  int num_envs = 1024, steps = 300, threads = 0;  // steps: control steps
};
int simulate_command(const SimulateOptions& o);

// The whole command line (argv[0] included); returns the exit code.
int run_cli(int argc, char** argv);

}  // namespace safehands::tools
