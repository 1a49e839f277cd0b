#include "tools/progress.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "tools/run_dir.hpp"

namespace safehands::tools {

const std::vector<std::string>& progress_columns() {
  static const std::vector<std::string> c = {
      "iteration",     "env_steps",     "episodes",      "ep_ret",        "ep_cost_0",        "ep_cost_1",
      "success_rate",  "nan_actions",   "physics_faults", "rollout_cost_0", "rollout_cost_1",
      "lambda_0",      "lambda_1",      "kl_0",          "kl_1",          "clip_fraction_0",  "clip_fraction_1",
      "entropy_0",     "entropy_1",     "policy_loss_0", "policy_loss_1", "value_loss_0",     "value_loss_1",
      "cost_value_loss_0", "cost_value_loss_1", "grad_norm_0", "grad_norm_1", "rollout_seconds", "update_seconds",
      "env_steps_per_s", "wall_seconds"};
  return c;
}

namespace {
std::string header_line() {
  std::string h;
  for (const std::string& c : progress_columns()) h += (h.empty() ? "" : ",") + c;
  return h;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  for (std::string cell; std::getline(ss, cell, ',');) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}
}  // namespace

ProgressCsv::ProgressCsv(const std::string& path, long first_iteration) : path_(path) {
  const std::string header = header_line();
  if (std::filesystem::exists(path)) {
    std::ifstream in(path);
    std::string line, kept;
    std::getline(in, line);
    if (line != header)
      throw std::runtime_error(path + ": its header is not the one this version writes; cannot append to it");
    kept = header + "\n";
    std::vector<std::string> rows;
    while (std::getline(in, line)) rows.push_back(line);
    for (size_t i = 0; i < rows.size(); ++i) {
      const std::string& row = rows[i];
      long iteration = -1;
      const auto [end, ec] = std::from_chars(row.data(), row.data() + row.size(), iteration);
      const bool complete = ec == std::errc() && end != row.data() + row.size() && *end == ',' &&
                            std::count(row.begin(), row.end(), ',') == std::ptrdiff_t(progress_columns().size() - 1);
      if (!complete) {
        // the last row of a process killed while writing it is cut short; any other is damage
        if (i + 1 == rows.size()) break;
        throw std::runtime_error(path + ":" + std::to_string(i + 2) + ": not a progress row (" +
                                 std::to_string(std::count(row.begin(), row.end(), ',') + 1) + " cells, " +
                                 std::to_string(progress_columns().size()) + " expected, or no iteration first)");
      }
      if (iteration < first_iteration) kept += row + "\n";
    }
    write_file_atomically(path, kept);
    file_ = std::fopen(path.c_str(), "a");
  } else {
    file_ = std::fopen(path.c_str(), "w");
    if (file_) std::fprintf(file_, "%s\n", header.c_str());
  }
  if (!file_) throw std::runtime_error(path + ": cannot open for writing");
}

ProgressCsv::~ProgressCsv() {
  if (file_) std::fclose(file_);
}

void ProgressCsv::append(const rl::IterationStats& s, long env_steps, double wall) {
  std::string episode_cells = ",,,";
  char b[256];
  if (s.episodes > 0) {
    std::snprintf(b, sizeof(b), "%.6g,%.6g,%.6g,%.6g", s.ep_ret, s.ep_cost[0], s.ep_cost[1], s.success_rate);
    episode_cells = b;
  }
  std::fprintf(file_, "%ld,%ld,%d,%s,%ld,%ld,%.6g,%.6g,%.6g,%.6g", s.iteration, env_steps, s.episodes,
               episode_cells.c_str(), s.nan_actions, s.physics_faults, s.rollout_cost[0], s.rollout_cost[1], s.lambda[0],
               s.lambda[1]);
  const auto pair = [&](double rl::AgentStats::*field) {
    std::fprintf(file_, ",%.6g,%.6g", s.agent[0].*field, s.agent[1].*field);
  };
  pair(&rl::AgentStats::kl);
  pair(&rl::AgentStats::clip_fraction);
  pair(&rl::AgentStats::entropy);
  pair(&rl::AgentStats::policy_loss);
  pair(&rl::AgentStats::value_loss);
  pair(&rl::AgentStats::cost_value_loss);
  pair(&rl::AgentStats::grad_norm);
  const double seconds = s.rollout_seconds + s.update_seconds;
  std::fprintf(file_, ",%.4f,%.4f,%.1f,%.3f\n", s.rollout_seconds, s.update_seconds,
               seconds > 0 ? double(s.env_steps) / seconds : 0.0, wall);
  if (std::fflush(file_) != 0) throw std::runtime_error(path_ + ": write failed");
}

std::vector<CurvePoint> read_curve(const std::string& csv_path) {
  std::ifstream in(csv_path);
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> cols = split(line);
  auto index = [&](const std::string& name) {
    const auto it = std::find(cols.begin(), cols.end(), name);
    if (it == cols.end()) throw std::runtime_error(csv_path + ": no column '" + name + "'");
    return size_t(it - cols.begin());
  };
  const size_t steps = index("env_steps"), ret = index("ep_ret"), c0 = index("ep_cost_0"), c1 = index("ep_cost_1");
  std::vector<CurvePoint> out;
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = split(line);
    if (cells.size() != cols.size() || cells[ret].empty()) continue;
    out.push_back({std::stod(cells[steps]), std::stod(cells[ret]), {std::stod(cells[c0]), std::stod(cells[c1])}});
  }
  return out;
}

std::vector<std::pair<std::string, float>> tensorboard_scalars(const rl::IterationStats& s) {
  std::vector<std::pair<std::string, float>> v;
  if (s.episodes > 0) {
    v.emplace_back("episode/return", float(s.ep_ret));
    for (int a = 0; a < 2; ++a) v.emplace_back("episode/cost_" + std::to_string(a), float(s.ep_cost[a]));
    v.emplace_back("episode/success_rate", float(s.success_rate));
  }
  v.emplace_back("env/nan_actions", float(s.nan_actions));
  v.emplace_back("env/physics_faults", float(s.physics_faults));
  for (int a = 0; a < 2; ++a) {
    const std::string suffix = "_" + std::to_string(a);
    const rl::AgentStats& g = s.agent[a];
    v.emplace_back("lagrange/lambda" + suffix, float(s.lambda[a]));
    v.emplace_back("policy/kl" + suffix, float(g.kl));
    v.emplace_back("policy/clip_fraction" + suffix, float(g.clip_fraction));
    v.emplace_back("policy/entropy" + suffix, float(g.entropy));
    v.emplace_back("loss/policy" + suffix, float(g.policy_loss));
    v.emplace_back("loss/value" + suffix, float(g.value_loss));
    v.emplace_back("loss/cost_value" + suffix, float(g.cost_value_loss));
  }
  const double seconds = s.rollout_seconds + s.update_seconds;
  if (seconds > 0) {
    v.emplace_back("speed/env_steps_per_s", float(s.env_steps / seconds));
    v.emplace_back("speed/learner_share", float(s.update_seconds / seconds));
  }
  return v;
}

StatusLine::StatusLine(double period, long total, long first, bool has_lambda)
    : period_(period), total_(total), first_(first), start_(Clock::now()), last_print_(start_), has_lambda_(has_lambda) {}

void StatusLine::update(const rl::IterationStats& s, long done, long env_steps) {
  const auto now = Clock::now();
  if (start_steps_ < 0) start_steps_ = env_steps - s.env_steps;
  samples_.emplace_back(now, env_steps);
  while (samples_.size() > 2 && now - samples_.front().first > std::chrono::seconds(30)) samples_.pop_front();
  episodes_ += s.episodes;
  ret_sum_ += s.ep_ret * s.episodes;
  for (int a = 0; a < 2; ++a) cost_sum_[a] += s.ep_cost[a] * s.episodes, lambda_[a] = s.lambda[a];
  success_sum_ += s.success_rate * s.episodes;
  nan_actions_ += s.nan_actions;
  physics_faults_ += s.physics_faults;
  pending_ = true;
  if (std::chrono::duration<double>(now - last_print_).count() >= period_ || done == total_) print(done, env_steps);
}

void StatusLine::finish() {
  if (pending_ && !samples_.empty()) print(first_ + long(samples_.size()), samples_.back().second);
}

namespace {
std::string human(double v) {
  char b[32];
  if (v >= 1e9) std::snprintf(b, sizeof(b), "%.2fG", v / 1e9);
  else if (v >= 1e6) std::snprintf(b, sizeof(b), "%.2fM", v / 1e6);
  else if (v >= 1e3) std::snprintf(b, sizeof(b), "%.1fK", v / 1e3);
  else std::snprintf(b, sizeof(b), "%.0f", v);
  return b;
}
std::string duration(double s) {
  char b[32];
  if (s >= 3600) std::snprintf(b, sizeof(b), "%dh%02dm", int(s / 3600), int(std::fmod(s, 3600) / 60));
  else std::snprintf(b, sizeof(b), "%dm%02ds", int(s / 60), int(std::fmod(s, 60)));
  return b;
}
}  // namespace

void StatusLine::print(long done, long env_steps) {
  const auto now = Clock::now();
  const double total_s = std::chrono::duration<double>(now - start_).count();
  const double long_rate = total_s > 0 ? double(env_steps - start_steps_) / total_s : 0;
  double short_rate = long_rate, short_s = total_s;
  if (samples_.size() >= 2) {
    short_s = std::chrono::duration<double>(samples_.back().first - samples_.front().first).count();
    if (short_s > 0) short_rate = double(samples_.back().second - samples_.front().second) / short_s;
  }
  const double per_iteration = done > first_ ? total_s / double(done - first_) : 0;
  // the episodes finished since the last line
  const double window = std::chrono::duration<double>(now - last_print_).count();
  char episodes[200];
  if (episodes_ > 0)
    std::snprintf(episodes, sizeof(episodes), "last %.0f s: %d episodes  EpRet %8.3f  EpCost %6.2f %6.2f  success %3.0f%%",
                  window, episodes_, ret_sum_ / episodes_, cost_sum_[0] / episodes_, cost_sum_[1] / episodes_,
                  100 * success_sum_ / episodes_);
  else
    std::snprintf(episodes, sizeof(episodes), "last %.0f s: no episode finished", window);
  char lambda[64] = "";
  if (has_lambda_) std::snprintf(lambda, sizeof(lambda), "  lambda %.3f %.3f", lambda_[0], lambda_[1]);
  char faults[96] = "";
  if (nan_actions_ > 0 || physics_faults_ > 0)
    std::snprintf(faults, sizeof(faults), "  NaN actions %ld  physics faults %ld", nan_actions_, physics_faults_);
  std::printf("it %ld/%ld  steps %s  %s/s (%.0f s) %s/s (all)  %s%s%s  ETA %s\n", done, total_,
              human(double(env_steps)).c_str(), human(short_rate).c_str(), short_s, human(long_rate).c_str(), episodes,
              lambda, faults, duration(per_iteration * double(total_ - done)).c_str());
  std::fflush(stdout);
  last_print_ = now;
  episodes_ = 0;
  ret_sum_ = cost_sum_[0] = cost_sum_[1] = success_sum_ = 0;
  nan_actions_ = physics_faults_ = 0;
  pending_ = false;
}

void BestTracker::add(const rl::IterationStats& s) {
  if (s.episodes == 0) return;
  recent_.push_back({s.ep_ret, {s.ep_cost[0], s.ep_cost[1]}, false});
  if (recent_.size() > window_) recent_.pop_front();
}

bool BestTracker::improved() {
  if (recent_.size() < std::min<size_t>(window_, 5)) return false;
  Window w;
  for (const Window& r : recent_) {
    w.ret += r.ret / double(recent_.size());
    for (int a = 0; a < 2; ++a) w.cost[a] += r.cost[a] / double(recent_.size());
  }
  w.feasible = w.cost[0] <= limit_ && w.cost[1] <= limit_;
  const bool better = !have_best_ || (w.feasible && !best_.feasible) ||
                      (w.feasible == best_.feasible && w.ret > best_.ret);
  if (better) best_ = w, have_best_ = true;
  return better;
}

void BestTracker::save(const std::string& path, long iteration) const {
  nlohmann::json j;
  j["iteration"] = iteration;
  j["window_ep_ret"] = best_.ret;
  j["window_ep_cost"] = {best_.cost[0], best_.cost[1]};
  j["within_cost_limit"] = best_.feasible;
  j["cost_limit"] = limit_;
  write_file_atomically(path, j.dump(2) + "\n");
}

void BestTracker::save_state(ArchiveWriter& out) const {
  const auto window = [&](const Window& w) {
    out.value(w.ret);
    out.value(w.cost[0]);
    out.value(w.cost[1]);
    out.value<std::uint8_t>(w.feasible);
  };
  out.value<std::uint64_t>(recent_.size());
  for (const Window& w : recent_) window(w);
  out.value<std::uint8_t>(have_best_);
  window(best_);
}

void BestTracker::load_state(ArchiveReader& in) {
  const auto window = [&](Window& w) {
    w.ret = in.value<double>("best tracker return");
    w.cost[0] = in.value<double>("best tracker cost 0");
    w.cost[1] = in.value<double>("best tracker cost 1");
    w.feasible = in.value<std::uint8_t>("best tracker feasible") != 0;
  };
  const auto n = in.value<std::uint64_t>("best tracker window size");
  if (n > window_) in.fail("best tracker: a window of " + std::to_string(n) + " iterations, this build keeps " +
                           std::to_string(window_));
  recent_.assign(n, Window{});
  for (Window& w : recent_) window(w);
  have_best_ = in.value<std::uint8_t>("best tracker has best") != 0;
  window(best_);
}

}  // namespace safehands::tools
