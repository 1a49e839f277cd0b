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

int info_command(const std::string& model_path);

struct RenderOptions {
  std::string task, out;
  int steps = 60, width = 960, height = 640;
};
int render_command(const RenderOptions& o);

struct SimulateOptions {
  std::string task = "hand_over";
  int num_envs = 1024, steps = 300, threads = 0;  // steps: control steps
};
int simulate_command(const SimulateOptions& o);

// The whole command line (argv[0] included); returns the exit code.
int run_cli(int argc, char** argv);

}  // namespace safehands::tools
