// Checkpoints and evaluation. Resume is exact: N + M iterations in one run equal N iterations,
// a checkpoint, a fresh process state (new env and trainer), and M iterations, bit for bit, for
// every algorithm. Corrupt, truncated, foreign and mismatched checkpoints are refused with a
// message naming the file and the problem; writes are atomic. Evaluation with mean actions
// reproduces hand-computed returns and costs.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "point_masses.hpp"
#include "support/training_fingerprint.hpp"
#include "rl/checkpoint.hpp"
#include "rl/evaluate.hpp"

namespace safehands::rl {
namespace {

namespace fs = std::filesystem;

TrainConfig config_for(const std::string& algorithm) {
  TrainConfig c;
  c.algorithm = algorithm_from_name(algorithm);
  c.rollout = 7;  // episodes of 20 straddle rollouts, so the running episode sums matter
  c.network.hidden = 16;
  c.network.blocks = 2;
  c.cost_limit = 3;
  c.lambda_lr = 0.05f;
  c.seed = 5;
  return c;
}

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("safehands_ckpt_" + name + "_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

TEST(Checkpoint, Crc32cKnownValue) {
  EXPECT_EQ(crc32c("123456789", 9), 0xE3069283u);
  EXPECT_EQ(crc32c("", 0), 0u);
  // continuing a checksum over a split buffer gives the whole buffer's
  EXPECT_EQ(crc32c("6789", 4, crc32c("12345", 5)), 0xE3069283u);
}

TEST(Checkpoint, ResumeIsBitExactForEveryAlgorithm) {
  const fs::path dir = temp_dir("resume");
  // the four learners with their default multiplier rule (adam), and MACPAO with the PID rule,
  // whose memory (integral, averages, the last `delay` smoothed costs) must come back too
  for (const char* variant : {"happo", "mappo_l", "macpo", "macpao", "macpao pid"}) {
    const std::string name = variant, algo = name.substr(0, name.find(' '));
    TrainConfig c = config_for(algo);
    if (name.ends_with(" pid")) c.lambda_rule = LambdaRule::kPid, c.lambda_pid = PidGains{0.1, 0.05, 0.5, 0.5, 3};
    const int n = name.ends_with(" pid") ? 6 : 3, m = 4;
    testing::PointMasses env_a(6);
    Trainer straight(env_a, c);
    std::vector<IterationStats> all, tail;
    for (int i = 0; i < n + m; ++i) all.push_back(straight.iterate());
    tail.assign(all.begin() + n, all.end());
    const std::vector<double> expected = testing::fingerprint(straight, tail);

    const std::string path = (dir / (algo + ".ckpt")).string();
    {
      testing::PointMasses env_b(6);
      Trainer first(env_b, c);
      for (int i = 0; i < n; ++i) first.iterate();
      write_checkpoint(path, first, "point_masses");
    }
    testing::PointMasses env_c(6);
    Trainer resumed(env_c, c);
    const Checkpoint ckpt = read_checkpoint(path);
    EXPECT_EQ(ckpt.info.iteration, n);
    EXPECT_EQ(ckpt.info.algorithm, algo);
    restore_trainer(ckpt, path, resumed, "point_masses");
    EXPECT_EQ(resumed.iteration(), n);
    std::vector<IterationStats> resumed_stats;
    for (int i = 0; i < m; ++i) resumed_stats.push_back(resumed.iterate());
    EXPECT_EQ(testing::fingerprint(resumed, resumed_stats), expected) << name;
    EXPECT_FALSE(fs::exists(path + ".tmp"));
  }
  fs::remove_all(dir);
}

// The error message of reading (and restoring into `t`) the file at `path`.
std::string load_error(const std::string& path, Trainer& t, const std::string& task = "point_masses") {
  try {
    restore_trainer(read_checkpoint(path), path, t, task);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(Checkpoint, ADeviceIsNotReadAsACheckpoint) {
  try {
    read_checkpoint("/dev/zero");
    ADD_FAILURE() << "/dev/zero was read as a checkpoint";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("not a regular file"), std::string::npos) << e.what();
  }
}

TEST(Checkpoint, BadCheckpointsAreRefusedWithTheReason) {
  const fs::path dir = temp_dir("bad");
  const std::string good = (dir / "good.ckpt").string();
  testing::PointMasses env(4);
  Trainer trainer(env, config_for("macpao"));
  trainer.iterate();
  write_checkpoint(good, trainer, "point_masses");
  std::vector<char> bytes(fs::file_size(good));
  std::ifstream(good, std::ios::binary).read(bytes.data(), std::streamsize(bytes.size()));
  auto write = [&](const std::string& name, const std::vector<char>& b) {
    const std::string p = (dir / name).string();
    std::ofstream(p, std::ios::binary).write(b.data(), std::streamsize(b.size()));
    return p;
  };

  struct Case {
    std::string name;
    std::vector<char> bytes;
    std::string expect;
  };
  std::vector<Case> cases;
  std::vector<char> flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x10;
  cases.push_back({"flipped.ckpt", flipped, "corrupt"});
  cases.push_back({"truncated.ckpt", std::vector<char>(bytes.begin(), bytes.end() - 100), "truncated"});
  cases.push_back({"header_only.ckpt", std::vector<char>(bytes.begin(), bytes.begin() + 10), "not a safehands checkpoint"});
  std::vector<char> foreign = bytes;
  foreign[0] = 'X';
  cases.push_back({"foreign.ckpt", foreign, "not a safehands checkpoint"});
  std::vector<char> version = bytes;
  version[8] = 99;  // another format version (the current one is 9)
  cases.push_back({"version.ckpt", version, "format version 99"});
  for (const Case& c : cases) {
    const std::string p = write(c.name, c.bytes);
    const std::string err = load_error(p, trainer);
    EXPECT_NE(err.find(p), std::string::npos) << err;
    EXPECT_NE(err.find(c.expect), std::string::npos) << c.name << ": " << err;
  }
  EXPECT_NE(load_error((dir / "missing.ckpt").string(), trainer).find("missing"), std::string::npos);

  // a valid checkpoint of another task, algorithm, network or env size
  EXPECT_NE(load_error(good, trainer, "hand_over").find("'point_masses' checkpoint"), std::string::npos);
  {
    testing::PointMasses e(4);
    Trainer other(e, config_for("mappo_l"));
    EXPECT_NE(load_error(good, other).find("'macpao' (paper) checkpoint"), std::string::npos);
  }
  {
    testing::PointMasses e(4);
    TrainConfig c = config_for("macpao");
    c.network.hidden = 24;
    Trainer wider(e, c);
    const std::string err = load_error(good, wider);
    EXPECT_NE(err.find("actor"), std::string::npos) << err;
  }
  {
    testing::PointMasses e(5);
    Trainer bigger(e, config_for("macpao"));
    const std::string err = load_error(good, bigger);
    EXPECT_NE(err.find("envs"), std::string::npos) << err;
  }
  // writing where it cannot: an error naming the file, and nothing left behind
  EXPECT_THROW(write_checkpoint((dir / "no_such_dir" / "x.ckpt").string(), trainer, "point_masses"), std::runtime_error);
  // overwriting replaces the file atomically with a loadable one
  trainer.iterate();
  write_checkpoint(good, trainer, "point_masses");
  EXPECT_EQ(read_checkpoint(good).info.iteration, 2);
  fs::remove_all(dir);
}

TEST(Evaluate, MeanActionsGiveTheHandComputedReturnAndCost) {
  testing::PointMasses env(3);
  std::vector<Agent> agents;
  for (int a = 0; a < 2; ++a) agents.emplace_back(3, 3, 1, config_for("macpao").network, 1 + a);
  // make the mean action a constant: zero the head's weights and set its bias
  auto set_constant = [&](float value) {
    for (Agent& a : agents) {
      auto& head = a.actor.layers.back();
      ASSERT_EQ(head.kind, Mlp<float>::Layer::kLinear);
      head.W.setZero();
      head.b.setConstant(value);
    }
  };
  set_constant(0);
  // standing still: every step's reward is -(1 + 1) / 2, 20 steps; no cost
  EvalResult r = evaluate(env, agents, 7);
  EXPECT_EQ(r.episodes, 7);
  EXPECT_DOUBLE_EQ(r.return_mean, -20.0);
  EXPECT_DOUBLE_EQ(r.return_std, 0.0);
  EXPECT_DOUBLE_EQ(r.cost_mean[1], 0.0);
  EXPECT_DOUBLE_EQ(r.length_mean, 20.0);
  // full speed: |x - 1| = |1 - 0.1 k| for k = 1..20 sums to 10; agent 1 pays every step
  set_constant(1);
  r = evaluate(env, agents, 5);
  EXPECT_NEAR(r.return_mean, -10.0, 1e-4);
  EXPECT_NEAR(r.return_std, 0.0, 1e-6);
  EXPECT_DOUBLE_EQ(r.cost_mean[0], 0.0);
  EXPECT_DOUBLE_EQ(r.cost_mean[1], 20.0);
  EXPECT_THROW(evaluate(env, agents, 0), std::invalid_argument);
  testing::PointMasses wrong(2);
  std::vector<Agent> misfit;
  for (int a = 0; a < 2; ++a) misfit.emplace_back(4, 3, 1, config_for("macpao").network, 1);
  EXPECT_THROW(evaluate(wrong, misfit, 2), std::invalid_argument);
}

TEST(Evaluate, RestoredAgentsActAsTheSavedOnes) {
  const fs::path dir = temp_dir("eval");
  const std::string path = (dir / "a.ckpt").string();
  testing::PointMasses env(4);
  Trainer trainer(env, config_for("mappo_l"));
  for (int i = 0; i < 3; ++i) trainer.iterate();
  write_checkpoint(path, trainer, "point_masses");
  testing::PointMasses eval_env(2);
  const EvalResult direct = evaluate(eval_env, trainer.agents, 4);
  std::vector<Agent> loaded;
  for (int a = 0; a < 2; ++a) loaded.emplace_back(3, 3, 1, config_for("mappo_l").network, 99 + a);
  restore_agents(read_checkpoint(path), path, loaded);
  const EvalResult again = evaluate(eval_env, loaded, 4);
  EXPECT_EQ(direct.return_mean, again.return_mean);
  EXPECT_EQ(direct.cost_mean[1], again.cost_mean[1]);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace safehands::rl
