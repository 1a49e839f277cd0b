// A training run's records, iteration by iteration: progress.csv (one row per iteration; the
// episode columns are empty when no episode ended in it), the TensorBoard scalars, the console
// status line, and the tracker that decides when checkpoints/best.ckpt is rewritten.
#pragma once

#include <chrono>
#include <cstdio>
#include <deque>
#include <string>
#include <utility>
#include <vector>

#include "common/archive.hpp"
#include "rl/trainer.hpp"
#include "tools/curves.hpp"

namespace safehands::tools {

// The columns of progress.csv, in order.
const std::vector<std::string>& progress_columns();

class ProgressCsv {
 public:
  // Opens path for appending. When it exists (a resumed run) its header must match, and rows of
  // iterations >= `first_iteration` (done after the checkpoint being resumed) are dropped.
  ProgressCsv(const std::string& path, long first_iteration);
  ~ProgressCsv();
  ProgressCsv(const ProgressCsv&) = delete;
  ProgressCsv& operator=(const ProgressCsv&) = delete;
  void append(const rl::IterationStats& s, long env_steps, double wall_seconds);

 private:
  std::FILE* file_ = nullptr;
  std::string path_;
};

// The return and cost curve of a run (rows with finished episodes) from its progress.csv.
std::vector<CurvePoint> read_curve(const std::string& csv_path);

std::vector<std::pair<std::string, float>> tensorboard_scalars(const rl::IterationStats& s);

// One console line every `period` seconds: iteration, env-steps, env-steps/s over the last
// ~30 s and since the start, EpRet and EpCost per agent over the episodes since the last line,
// lambda per agent, ETA.
class StatusLine {
 public:
  // has_lambda: the algorithm has Lagrange multipliers to show (MAPPO-L, MACPAO)
  StatusLine(double period_seconds, long total_iterations, long first_iteration, bool has_lambda);
  void update(const rl::IterationStats& s, long iterations_done, long env_steps);
  void finish();  // prints the pending line, if any

 private:
  using Clock = std::chrono::steady_clock;
  void print(long iterations_done, long env_steps);
  double period_;
  long total_, first_;
  Clock::time_point start_, last_print_;
  long start_steps_ = -1;
  std::deque<std::pair<Clock::time_point, long>> samples_;  // (time, env-steps) of recent iterations
  int episodes_ = 0;
  double ret_sum_ = 0, cost_sum_[2] = {0, 0}, success_sum_ = 0, lambda_[2] = {0, 0};
  long nan_actions_ = 0, physics_faults_ = 0;  // since the last line
  bool pending_ = false;
  bool has_lambda_;
};

// best.ckpt holds the policy whose recent window (the mean of the last `window` iterations with
// finished episodes) is best: a window within the cost limit for both agents beats any that is
// not; among equals in that respect, the higher return wins.
class BestTracker {
 public:
  BestTracker(size_t window, double cost_limit) : window_(window), limit_(cost_limit) {}
  void add(const rl::IterationStats& s);
  bool improved();  // the current window beats the best so far (and becomes it)
  void save(const std::string& json_path, long iteration) const;
  // The whole state (the recent window and the best so far), for the checkpoint's run section,
  // so a resumed run judges exactly as the run that was not interrupted.
  void save_state(ArchiveWriter& out) const;
  void load_state(ArchiveReader& in);

 private:
  struct Window {
    double ret = 0, cost[2] = {0, 0};
    bool feasible = false;
  };
  size_t window_;
  double limit_;
  std::deque<Window> recent_;
  bool have_best_ = false;
  Window best_;
};

}  // namespace safehands::tools
