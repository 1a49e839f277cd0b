// Exact resume of a whole run, as a user meets it: a run stopped and resumed, or killed after its
// last checkpoint and resumed, ends with the records of the run that went straight through:
// progress.csv (all but its timing columns), best.json and best.ckpt, latest.ckpt, and the
// TensorBoard scalars as TensorBoard reads them (its purge of orphaned steps applied). And what
// a resume must refuse: a changed setting, a damaged progress row, a second process.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <nlohmann/json.hpp>

#include "rl/checkpoint.hpp"
#include "tests/tools/cli_harness.hpp"
#include "tools/commands.hpp"
#include "tools/progress.hpp"

namespace safehands::tools {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("safehands_resume_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Short episodes are needed for the best window to move within a short run: 4 envs of the
// tiny network on Hand Over (75-step episodes) finish episodes every 9 or 10 iterations (the last before 70 at 65).
std::vector<std::string> train_args(const fs::path& dir, int iterations) {
  return {"train", "--task", "hand_over", "--num-envs", "4", "--set", "network.hidden=16", "--set", "network.blocks=1",
          "--set", "train.ppo_epochs=1", "--set", "checkpoint_every=10", "--set", "status_seconds=1000",
          "--threads", "1", "--iterations", std::to_string(iterations), "--run-dir", dir.string()};
}

// progress.csv without the columns that time the run
std::vector<std::string> progress_without_timing(const fs::path& dir) {
  const std::vector<std::string>& columns = progress_columns();
  std::vector<bool> timing(columns.size());
  for (size_t i = 0; i < columns.size(); ++i)
    timing[i] = columns[i] == "rollout_seconds" || columns[i] == "update_seconds" || columns[i] == "env_steps_per_s" ||
                columns[i] == "wall_seconds";
  std::ifstream in(dir / "progress.csv");
  std::vector<std::string> rows;
  for (std::string line; std::getline(in, line);) {
    std::string kept, cell;
    std::stringstream cells(line);
    for (size_t i = 0; std::getline(cells, cell, ','); ++i)
      if (i >= timing.size() || !timing[i]) kept += cell + ",";
    rows.push_back(kept);
  }
  return rows;
}

// The scalars TensorBoard shows for a run directory: files in name order, records decoded, and
// a SessionLog START at step S discarding every earlier-read record at step >= S. A step logged
// twice shows twice.
std::map<std::pair<std::string, long>, std::vector<float>> tensorboard_view(const fs::path& dir, int* starts) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().rfind("events.out.tfevents.", 0) == 0) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::map<std::pair<std::string, long>, std::vector<float>> view;
  *starts = 0;
  for (const fs::path& f : files) {
    const std::string bytes = read_text(f);
    size_t pos = 0;
    while (pos + 12 <= bytes.size()) {
      std::uint64_t len;
      std::memcpy(&len, bytes.data() + pos, 8);
      const std::string event = bytes.substr(pos + 12, len);
      pos += 12 + len + 4;
      size_t i = 0;
      const auto varint = [&](const std::string& b, size_t& at) {
        std::uint64_t v = 0;
        for (int shift = 0;; shift += 7) {
          const auto c = std::uint8_t(b[at++]);
          v |= std::uint64_t(c & 0x7f) << shift;
          if (!(c & 0x80)) return v;
        }
      };
      long step = 0;
      bool start = false;
      std::vector<std::pair<std::string, float>> values;
      while (i < event.size()) {
        const std::uint64_t k = varint(event, i);
        const int field = int(k >> 3), wire = int(k & 7);
        if (wire == 1) { i += 8; continue; }
        if (wire == 0) { const std::uint64_t v = varint(event, i); if (field == 2) step = long(v); continue; }
        const size_t n = varint(event, i);
        const std::string body = event.substr(i, n);
        i += n;
        if (field == 7) start = body == std::string("\x08\x01", 2);
        if (field != 5) continue;
        for (size_t j = 0; j < body.size();) {  // Summary: repeated Value
          varint(body, j);
          const size_t m = varint(body, j);
          const std::string value = body.substr(j, m);
          j += m;
          size_t q = 0;
          varint(value, q);
          const size_t tag_len = varint(value, q);
          const std::string tag = value.substr(q, tag_len);
          q += tag_len + 1;
          float x;
          std::memcpy(&x, value.data() + q, 4);
          values.emplace_back(tag, x);
        }
      }
      if (start) {
        ++*starts;
        std::erase_if(view, [&](const auto& kv) { return kv.first.second >= step; });
      }
      for (const auto& [tag, x] : values)
        if (tag.rfind("speed/", 0) != 0) view[{tag, step}].push_back(x);
    }
  }
  return view;
}

rl::Checkpoint checkpoint(const fs::path& dir, const std::string& stem) {
  return rl::read_checkpoint((dir / "checkpoints" / (stem + ".ckpt")).string());
}

void expect_same_run(const fs::path& straight, const fs::path& resumed) {
  EXPECT_EQ(progress_without_timing(straight), progress_without_timing(resumed));
  EXPECT_EQ(read_text(straight / "checkpoints" / "best.json"), read_text(resumed / "checkpoints" / "best.json"));
  for (const char* stem : {"best", "latest"}) {
    const rl::Checkpoint a = checkpoint(straight, stem), b = checkpoint(resumed, stem);
    EXPECT_EQ(a.info.iteration, b.info.iteration) << stem;
    EXPECT_TRUE(a.learner == b.learner) << stem << ": learner sections differ";
    EXPECT_TRUE(a.env == b.env) << stem << ": env sections differ";
  }
  int starts_straight = 0, starts_resumed = 0;
  const auto tb_straight = tensorboard_view(straight, &starts_straight), tb_resumed = tensorboard_view(resumed, &starts_resumed);
  EXPECT_EQ(starts_straight, 0);
  EXPECT_EQ(starts_resumed, 1);
  EXPECT_EQ(tb_straight.size(), tb_resumed.size());
  EXPECT_TRUE(tb_straight == tb_resumed) << "TensorBoard shows other scalars, or a step twice";
}

TEST(Resume, AStoppedAndAKilledRunEndAsTheStraightRun) {
  const fs::path root = scratch("exact");
  const fs::path straight = root / "straight", stopped = root / "stopped", killed = root / "killed";
  ASSERT_EQ(cli(train_args(straight, 70)), 0);
  const nlohmann::json best = nlohmann::json::parse(read_text(straight / "checkpoints" / "best.json"));
  ASSERT_EQ(best.at("iteration"), 70) << "the window must still move near the end for this test to mean something";

  // stopped at 66 (as Ctrl-C or a shorter --iterations leaves it), resumed to 70
  ASSERT_EQ(cli(train_args(stopped, 66)), 0);
  ASSERT_EQ(cli({"train", "--resume", stopped.string(), "--iterations", "70"}), 0);
  expect_same_run(straight, stopped);
  // the time column counts on across the resume
  const std::vector<std::string> columns = progress_columns();
  const size_t wall = std::find(columns.begin(), columns.end(), "wall_seconds") - columns.begin();
  std::ifstream in(stopped / "progress.csv");
  std::string line;
  std::vector<double> walls;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::stringstream cells(line);
    std::string cell;
    for (size_t i = 0; i <= wall; ++i) std::getline(cells, cell, ',');
    walls.push_back(std::stod(cell));
  }
  ASSERT_EQ(walls.size(), 70u);
  EXPECT_GE(walls[66], walls[65]);
  const nlohmann::json meta = nlohmann::json::parse(read_text(stopped / "meta.json"));
  ASSERT_EQ(meta.at("resumes").size(), 1u);
  EXPECT_EQ(meta.at("resumes")[0].at("from_iteration"), 66);

  // killed at 67 with latest.ckpt at 60 and a numbered checkpoint at 65 (checkpoint_every 5):
  // progress.csv, TensorBoard and a half-written checkpoint hold iterations the resumed run does
  // again; a cut-short last progress row too. The resume starts from the newer iter-65.
  std::vector<std::string> every_5 = train_args(killed, 67);
  every_5.insert(every_5.end(), {"--set", "checkpoint_every=5"});
  ASSERT_EQ(cli(every_5), 0);
  fs::copy_file(killed / "checkpoints" / "iter-000060.ckpt", killed / "checkpoints" / "latest.ckpt",
                fs::copy_options::overwrite_existing);
  std::ofstream(killed / "checkpoints" / "latest.ckpt.tmp") << "half a checkpoint";
  std::ofstream(killed / "progress.csv", std::ios::app) << "67,2176,0,,,";
  ASSERT_EQ(cli({"train", "--resume", killed.string(), "--iterations", "70"}), 0);
  EXPECT_FALSE(fs::exists(killed / "checkpoints" / "latest.ckpt.tmp"));
  const nlohmann::json killed_meta = nlohmann::json::parse(read_text(killed / "meta.json"));
  ASSERT_EQ(killed_meta.at("resumes").size(), 1u);
  EXPECT_EQ(killed_meta.at("resumes")[0].at("from_iteration"), 65) << "resumed from latest (60), not the newer iter-65";
  expect_same_run(straight, killed);
  fs::remove_all(root);
}

TEST(Resume, ChangedSettingsDamagedRowsAndASecondProcessAreRefused) {
  const fs::path dir = scratch("refused");
  ASSERT_EQ(cli(train_args(dir, 3)), 0);
  const std::string config = read_text(dir / "config.yaml");
  const auto resume_error = [&] {
    try {
      TrainOptions o;
      o.resume = dir.string();
      train_command(o);
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  // an edited config.yaml: a learning setting and the rollout (which would corrupt env_steps)
  for (const auto& [from, to] : {std::pair{"clip: 0.2", "clip: 0.1"}, std::pair{"rollout: 8", "rollout: 9"}}) {
    std::string edited = config;
    edited.replace(edited.find(from), std::strlen(from), to);
    std::ofstream(dir / "config.yaml") << edited;
    const std::string e = resume_error();
    EXPECT_NE(e.find("differs from the config the run was trained with"), std::string::npos) << e;
    EXPECT_NE(e.find(std::string(from).substr(0, std::string(from).find(':'))), std::string::npos) << e;
  }
  // settings that do not change what is computed may change
  {
    std::string edited = config;
    edited.replace(edited.find("status_seconds: 1000"), 20, "status_seconds: 999");
    std::ofstream(dir / "config.yaml") << edited;
    EXPECT_EQ(cli({"train", "--resume", dir.string(), "--iterations", "4"}), 0);
  }
  std::ofstream(dir / "config.yaml") << config;
  // a damaged row that is not the last is an error naming the line; the file stays as it was
  std::string damaged = read_text(dir / "progress.csv");
  damaged.insert(damaged.find('\n') + 1, "garbage\n");
  std::ofstream(dir / "progress.csv") << damaged;
  const std::string e = resume_error();
  EXPECT_NE(e.find("progress.csv:2: not a progress row"), std::string::npos) << e;
  EXPECT_EQ(read_text(dir / "progress.csv"), damaged);
  // a second process in the same directory
  const int fd = ::open((dir / ".lock").c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  EXPECT_NE(resume_error().find("another safehands process is training"), std::string::npos);
  ::close(fd);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace safehands::tools
