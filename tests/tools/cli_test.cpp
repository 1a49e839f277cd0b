// The safehands command end to end: train 2 iterations, eval, resume to 3, eval again; the
// records it leaves (progress.csv columns, TensorBoard records with valid masked CRC32Cs,
// checkpoints); nothing overwritten without --resume; bad runs, checkpoints and arguments are
// refused with their reason; Ctrl-C (SIGINT) leaves a loadable checkpoint and exit code 130.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <thread>

#include "common/archive.hpp"
#include "rl/checkpoint.hpp"
#include "rl/trainer.hpp"
#include "tests/tools/cli_harness.hpp"
#include "tools/commands.hpp"
#include "tools/progress.hpp"
#include "tools/tensorboard.hpp"

namespace safehands::tools {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("safehands_cli_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

const std::vector<std::string> kTiny = {"--task", "hand_over", "--num-envs", "4", "--set", "network.hidden=16",
                                        "--set", "network.blocks=1", "--set", "train.ppo_epochs=2"};

TEST(TensorBoard, MaskedCrcAndRecordsMatchTheFormat) {
  // known values: the RFC 3720 B.4 CRC32C vectors, and a masked CRC32C of a TFRecord writer
  std::vector<std::uint8_t> zeros(32, 0), ones(32, 0xff), ramp(32);
  for (int i = 0; i < 32; ++i) ramp[i] = std::uint8_t(i);
  EXPECT_EQ(crc32c(zeros.data(), 32), 0x8a9136aau);
  EXPECT_EQ(crc32c(ones.data(), 32), 0x62a8ab43u);
  EXPECT_EQ(crc32c(ramp.data(), 32), 0x46dd794eu);
  EXPECT_EQ(masked_crc32c("1234567890asdfghjkl", 19), 4134599430u);
  // an Event { wall_time 1.0, step 5, summary { value { tag "a", simple_value 2.0 } } }, encoded by hand
  const std::vector<std::uint8_t> expected = {0x09, 0, 0, 0, 0, 0, 0, 0xf0, 0x3f,           // wall_time
                                              0x10, 0x05,                                   // step
                                              0x2a, 0x0a, 0x0a, 0x08,                       // summary, value
                                              0x0a, 0x01, 'a', 0x15, 0, 0, 0, 0x40};        // tag, simple_value
  EXPECT_EQ(scalar_event(1.0, 5, {{"a", 2.0f}}), expected);
  const std::vector<std::uint8_t> rec = tfrecord(expected);
  ASSERT_EQ(rec.size(), expected.size() + 16);
  std::uint64_t len;
  std::uint32_t len_crc, data_crc;
  std::memcpy(&len, rec.data(), 8);
  std::memcpy(&len_crc, rec.data() + 8, 4);
  std::memcpy(&data_crc, rec.data() + 12 + len, 4);
  EXPECT_EQ(len, expected.size());
  EXPECT_EQ(len_crc, masked_crc32c(rec.data(), 8));
  EXPECT_EQ(data_crc, masked_crc32c(expected.data(), expected.size()));
}

TEST(Cli, TrainEvalResumeEval) {
  const fs::path dir = scratch("e2e");
  std::vector<std::string> train = kTiny;
  train.insert(train.end(), {"train", "--iterations", "2", "--run-dir", dir.string()});
  std::rotate(train.begin(), train.end() - 5, train.end());  // "train" first
  ASSERT_EQ(cli(train), 0);
  for (const char* f : {"config.yaml", "meta.json", "progress.csv", "curves.png", "checkpoints/latest.ckpt"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  bool events = false;
  for (const auto& e : fs::directory_iterator(dir)) events |= e.path().filename().string().rfind("events.out.tfevents.", 0) == 0;
  EXPECT_TRUE(events);
  // meta.json names the flags the build used and every library's version
  std::string meta;
  for (const std::string& l : lines((dir / "meta.json").string())) meta += l + "\n";
  for (const char* part : {"-ffp-contract=off", "Eigen 3.4", "FCL 0.7", "libccd", "urdfdom 3", "oneDNN 2."})
    EXPECT_NE(meta.find(part), std::string::npos) << part << " missing from meta.json:\n" << meta;
  std::vector<std::string> rows = lines((dir / "progress.csv").string());
  ASSERT_EQ(rows.size(), 3u);
  std::string header;
  for (const std::string& c : progress_columns()) header += (header.empty() ? "" : ",") + c;
  EXPECT_EQ(rows[0], header);
  EXPECT_EQ(rows[0].substr(0, 47), "iteration,env_steps,episodes,ep_ret,ep_cost_0,e");
  EXPECT_EQ(rows[2].substr(0, 5), "1,64,");  // iteration 1, 2 x 8 steps x 4 envs

  ASSERT_EQ(cli({"eval", "--run", dir.string(), "--episodes", "3"}), 0);
  EXPECT_TRUE(fs::exists(dir / "eval" / "latest-iteration-2-3-episodes.json"));

  // a second run into the same directory is refused, and leaves it as it was
  const auto size = fs::file_size(dir / "progress.csv");
  EXPECT_NE(cli(train), 0);
  EXPECT_EQ(fs::file_size(dir / "progress.csv"), size);

  ASSERT_EQ(cli({"train", "--resume", dir.string(), "--iterations", "3"}), 0);
  rows = lines((dir / "progress.csv").string());
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[3].substr(0, 5), "2,96,");
  EXPECT_EQ(rl::read_checkpoint((dir / "checkpoints" / "latest.ckpt").string()).info.iteration, 3);
  ASSERT_EQ(cli({"eval", "--run", dir.string(), "--episodes", "2", "--checkpoint", "latest"}), 0);
  // only --iterations and --threads may change on resume
  EXPECT_NE(cli({"train", "--resume", dir.string(), "--set", "train.clip=0.1"}), 0);
  fs::remove_all(dir);
}

TEST(Cli, BadRunsCheckpointsAndArgumentsAreRefused) {
  const fs::path dir = scratch("bad");
  fs::create_directories(dir);
  auto eval_error = [&](const std::string& run, const std::string& which) -> std::string {
    try {
      EvalOptions o;
      o.run_dir = run;
      o.checkpoint = which;
      o.episodes = 2;
      eval_command(o);
    } catch (const std::exception& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(eval_error(dir.string(), "latest").find("not a run directory"), std::string::npos);
  EXPECT_NE(eval_error((dir / "nope").string(), "latest").find("no such run directory"), std::string::npos);
  // a real run with a corrupted checkpoint
  std::vector<std::string> train = {"train", "--iterations", "1", "--run-dir", (dir / "run").string()};
  train.insert(train.end(), kTiny.begin(), kTiny.end());
  ASSERT_EQ(cli(train), 0);
  const fs::path ckpt = dir / "run" / "checkpoints" / "latest.ckpt";
  {
    std::fstream f(ckpt, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(100);
    f.put('\x7f');
  }
  EXPECT_NE(eval_error((dir / "run").string(), "latest").find("corrupt"), std::string::npos);
  EXPECT_NE(eval_error((dir / "run").string(), "42").find("iter-000042.ckpt does not exist"), std::string::npos);
  // a checkpoint is named, never a path into another run
  EXPECT_NE(eval_error((dir / "run").string(), "../../other/checkpoints/latest").find("give latest, best"),
            std::string::npos);
  EXPECT_NE(eval_error((dir / "run").string(), "123456789012345678901").find("give latest, best"), std::string::npos);
  // another algorithm's checkpoint of the same task
  std::vector<std::string> other = {"train", "--iterations", "1", "--algo", "happo", "--run-dir", (dir / "other").string()};
  other.insert(other.end(), kTiny.begin(), kTiny.end());
  ASSERT_EQ(cli(other), 0);
  fs::copy_file(dir / "other" / "checkpoints" / "latest.ckpt", dir / "run" / "checkpoints" / "iter-000007.ckpt");
  EXPECT_NE(eval_error((dir / "run").string(), "7").find("is a 'happo' checkpoint, the run's algorithm is"),
            std::string::npos);
  // argument errors come back as a non-zero exit code (CLI11 prints the valid choices)
  EXPECT_NE(cli({"train", "--task", "juggle"}), 0);
  EXPECT_NE(cli({"train", "--algo", "ppo"}), 0);
  EXPECT_NE(cli({"train", "--num-envs", "zero"}), 0);
  EXPECT_NE(cli({"train", "--frobnicate"}), 0);
  // a flag and a --set of its key: refused rather than one silently winning
  EXPECT_NE(cli({"train", "--num-envs", "8", "--set", "env.num_envs=16", "--run-dir", (dir / "both").string()}), 0);
  EXPECT_FALSE(fs::exists(dir / "both")) << "nothing written";
  EXPECT_NE(cli({"eval"}), 0);  // --run is required
  EXPECT_NE(cli({"info", "--model", (dir / "missing.urdf").string()}), 0);
  EXPECT_EQ(cli({"info", "--model", SAFEHANDS_MODELS "/shadow_hand_right.urdf"}), 0);
  fs::remove_all(dir);
}

// The peak resident size of `safehands train <args>` in a child process, in bytes.
double peak_resident_bytes(std::vector<std::string> args) {
  args.insert(args.begin(), {SAFEHANDS_EXE, "train"});
  const pid_t pid = fork();
  if (pid == 0) {
    const int devnull = open("/dev/null", O_WRONLY);
    dup2(devnull, 1);
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(SAFEHANDS_EXE, argv.data());
    _exit(99);
  }
  int status = 0;
  rusage usage{};
  wait4(pid, &status, 0, &usage);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  return double(usage.ru_maxrss) * 1024.0;  // Linux reports kB
}

TEST(Cli, ALearnerTooLargeForTheMachineIsRefusedBeforeAnythingIsWritten) {
  const fs::path dir = scratch("memory");
  // the estimate against the machine: what the resident size of real runs grows by with the batch
  const auto run = [&](int rollout) {
    fs::remove_all(dir);
    return peak_resident_bytes({"--task", "hand_over", "--num-envs", "64", "--iterations", "1", "--threads", "2",
                                "--set", "train.rollout=" + std::to_string(rollout), "--run-dir", dir.string()});
  };
  rl::TrainConfig c;
  const auto estimate = [&](int rollout) {
    c.rollout = rollout;
    return rl::estimated_learner_bytes(64, 211, 398, 20, c);  // Hand Over's sizes
  };
#ifndef __SANITIZE_ADDRESS__  // AddressSanitizer's redzones and quarantine change the resident size
  const double measured = run(72) - run(8), estimated = estimate(72) - estimate(8);
  EXPECT_GT(estimated, 0.6 * measured) << "measured " << measured / 1e6 << " MB, estimated " << estimated / 1e6;
  EXPECT_LT(estimated, 1.6 * measured) << "measured " << measured / 1e6 << " MB, estimated " << estimated / 1e6;
#else
  (void)run;
  (void)estimate;
#endif
  // absurd networks and batches are refused at once, naming the figure, and leave no directory
  fs::remove_all(dir);
  std::vector<std::vector<std::string>> too_large = {
      {"--set", "network.hidden=16384", "--set", "network.blocks=64"},
      {"--num-envs", "4096", "--set", "train.rollout=100000"}};
  for (std::vector<std::string> args : too_large) {
    args.insert(args.begin(), {"train", "--task", "hand_over", "--run-dir", dir.string()});
    testing::internal::CaptureStderr();
    EXPECT_NE(cli(args), 0);
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_NE(err.find("the learner would need about"), std::string::npos) << err;
    EXPECT_FALSE(fs::exists(dir)) << "a refused run leaves no directory";
  }
}

TEST(Cli, InterruptWritesALoadableCheckpoint) {
  const fs::path dir = scratch("sigint");
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const int devnull = open("/dev/null", O_WRONLY);
    dup2(devnull, 1);
    std::vector<std::string> args = {SAFEHANDS_EXE, "train", "--iterations", "100000", "--run-dir", dir.string()};
    args.insert(args.end(), kTiny.begin(), kTiny.end());
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(SAFEHANDS_EXE, argv.data());
    _exit(99);
  }
  // wait until a few iterations are logged, then Ctrl-C
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (lines((dir / "progress.csv").string()).size() < 4 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  const rl::Checkpoint c = rl::read_checkpoint((dir / "checkpoints" / "latest.ckpt").string());
  EXPECT_GE(c.info.iteration, 3);
  EXPECT_EQ(long(lines((dir / "progress.csv").string()).size()) - 1, c.info.iteration);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace safehands::tools

namespace safehands::tools {
namespace {

// An unknown subcommand is named, with the valid ones.
TEST(Cli, AnUnknownSubcommandListsTheValidOnes) {
  testing::internal::CaptureStderr();
  EXPECT_EQ(cli({"trian", "--task", "hand_over"}), 2);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("unknown subcommand 'trian'"), std::string::npos) << err;
  EXPECT_NE(err.find("train, eval, export, bench, info, render, replay, simulate"), std::string::npos) << err;
}

// safehands bench warns when a benchmark ran slower on 2 threads than on 1 (a busy machine),
// matching rows by their names without the thread-count part, in both naming styles.
TEST(Bench, TwoThreadsSlowerThanOneIsAWarning) {
  const std::vector<BenchRate> rows = {
      {"BM_Env/hand_over/1024/1/real_time", 1, 30000}, {"BM_Env/hand_over/1024/2/real_time", 2, 25000},
      {"BM_Env/close_door/256/1/real_time", 1, 10000}, {"BM_Env/close_door/256/2/real_time", 2, 19000},
      {"BM_HandOverIteration/threads:1/gemm:0/real_time", 1, 6000},
      {"BM_HandOverIteration/threads:2/gemm:0/real_time", 2, 5000},
      {"BM_HandOverIteration/threads:2/gemm:1/real_time", 2, 100}};  // another benchmark: gemm:1
  const std::vector<std::string> w = thread_scaling_warnings(rows);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_NE(w[0].find("BM_Env/hand_over/1024/real_time: 2 threads ran slower than 1"), std::string::npos) << w[0];
  EXPECT_NE(w[1].find("BM_HandOverIteration/gemm:0/real_time"), std::string::npos) << w[1];
}

}  // namespace
}  // namespace safehands::tools
