// Two training iterations of every learner on every task (through the VecEnv adapter): the
// pipeline runs end to end, statistics and parameters stay finite, no physics fault. Env
// snapshots are bit-exact on every task (contacts and warm starts included), so a training run
// on a task resumes from a checkpoint bit for bit; foreign snapshots are refused.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <unistd.h>

#include "rl/checkpoint.hpp"
#include "rl/trainer.hpp"
#include "tasks/env_rng.hpp"
#include "rl/task_env.hpp"

namespace safehands {
namespace {

TEST(TrainingSmoke, EveryAlgorithmOnEveryTask) {
  for (Task task : {Task::kHandOver, Task::kCloseDoor, Task::kOpenPenCap, Task::kClosePenCap})
    for (const char* algo : {"happo", "mappo_l", "macpo", "macpao"}) {
      EnvConfig ec;
      ec.num_envs = 4;
      auto env = make_env(task, ec);
      TaskEnv adapter(*env);
      rl::TrainConfig tc;
      tc.algorithm = rl::algorithm_from_name(algo);
      tc.rollout = 4;
      tc.ppo_epochs = 2;
      tc.network.hidden = 16;
      tc.network.blocks = 1;
      rl::Trainer trainer(adapter, tc);
      for (int i = 0; i < 2; ++i) {
        const rl::IterationStats s = trainer.iterate();
        EXPECT_EQ(s.env_steps, 16);
        EXPECT_TRUE(std::isfinite(s.agent[0].value_loss) && std::isfinite(s.agent[1].kl)) << task_name(task) << " " << algo;
        EXPECT_TRUE(std::isfinite(s.agent[0].grad_norm) && std::isfinite(s.agent[1].grad_norm)) << task_name(task) << " " << algo;
      }
      for (const rl::Agent& a : trainer.agents) {
        EXPECT_TRUE(a.dist.p.allFinite()) << task_name(task) << " " << algo;
        for (const auto& l : a.actor.layers) {
          if (l.kind == rl::Mlp<float>::Layer::kLinear) {
            EXPECT_TRUE(l.W.allFinite());
          }
        }
      }
      EXPECT_EQ(env->physics_faults, 0) << task_name(task) << " " << algo;
    }
}

std::vector<float> random_actions(const VecEnv& env, std::uint64_t step) {
  std::vector<float> a(size_t(env.num_envs()) * 2 * env.act_dim());
  EnvRng rng(7, 0, step);
  for (float& x : a) x = float(rng.uniform(-1, 1));
  return a;
}

TEST(EnvSnapshot, RestoredEnvStepsBitIdenticallyOnEveryTask) {
  for (Task task : {Task::kHandOver, Task::kCloseDoor, Task::kOpenPenCap, Task::kClosePenCap}) {
    EnvConfig ec;
    ec.num_envs = 3;
    auto original = make_env(task, ec), copy = make_env(task, ec);
    original->reset_all();
    copy->reset_all();
    // long enough for contacts, warm starts and (Hand Over) resets with new goals
    for (int t = 0; t < 90; ++t) original->step(random_actions(*original, t));
    TaskEnv from(*original), to(*copy);
    to.restore(from.snapshot());
    for (int t = 90; t < 110; ++t) {
      original->step(random_actions(*original, t));
      copy->step(random_actions(*copy, t));
    }
    EXPECT_EQ(original->obs, copy->obs) << task_name(task);
    EXPECT_EQ(original->state, copy->state) << task_name(task);
    EXPECT_EQ(original->reward, copy->reward) << task_name(task);
    EXPECT_EQ(original->cost, copy->cost) << task_name(task);
    EXPECT_EQ(original->episode, copy->episode) << task_name(task);
    for (int e = 0; e < 3; ++e)
      EXPECT_EQ(get_state(original->scene().model, original->physics(), e).qvel,
                get_state(copy->scene().model, copy->physics(), e).qvel);
  }
}

TEST(EnvSnapshot, ForeignSnapshotsAreRefused) {
  EnvConfig ec;
  ec.num_envs = 2;
  auto hand_over = make_env(Task::kHandOver, ec), door = make_env(Task::kCloseDoor, ec);
  TaskEnv h(*hand_over), d(*door);
  auto message = [](TaskEnv& env, const std::vector<std::uint8_t>& bytes) -> std::string {
    try {
      env.restore(bytes);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(message(d, h.snapshot()).find("task 'hand_over'"), std::string::npos) << message(d, h.snapshot());
  ec.num_envs = 3;
  auto bigger = make_env(Task::kHandOver, ec);
  TaskEnv b(*bigger);
  EXPECT_NE(message(b, h.snapshot()).find("num_envs = 2"), std::string::npos) << message(b, h.snapshot());
  ec.num_envs = 2;
  ec.seed = 9;
  auto reseeded = make_env(Task::kHandOver, ec);
  TaskEnv r(*reseeded);
  EXPECT_NE(message(r, h.snapshot()).find("seed 1"), std::string::npos);
  std::vector<std::uint8_t> cut = h.snapshot();
  cut.resize(cut.size() / 2);
  EXPECT_NE(message(h, cut).find("truncated"), std::string::npos);
}

TEST(TrainingResume, HandOverResumesBitExactly) {
  auto run = [](bool through_checkpoint) {
    EnvConfig ec;
    ec.num_envs = 4;
    rl::TrainConfig tc;
    tc.algorithm = rl::Algorithm::kMacpao;
    tc.rollout = 6;
    tc.ppo_epochs = 2;
    tc.network.hidden = 16;
    tc.network.blocks = 1;
    auto env = make_env(Task::kHandOver, ec);
    TaskEnv adapter(*env);
    auto trainer = std::make_unique<rl::Trainer>(adapter, tc);
    for (int i = 0; i < 2; ++i) trainer->iterate();
    std::unique_ptr<VecEnv> env2;
    std::unique_ptr<TaskEnv> adapter2;
    if (through_checkpoint) {
      const std::string path =
          (std::filesystem::temp_directory_path() / ("safehands_resume_" + std::to_string(::getpid()) + ".ckpt")).string();
      rl::write_checkpoint(path, *trainer, "hand_over");
      env2 = make_env(Task::kHandOver, ec);
      adapter2 = std::make_unique<TaskEnv>(*env2);
      trainer = std::make_unique<rl::Trainer>(*adapter2, tc);
      rl::restore_trainer(rl::read_checkpoint(path), path, *trainer, "hand_over");
      std::filesystem::remove(path);
    }
    std::vector<double> out;
    for (int i = 0; i < 2; ++i) {
      const rl::IterationStats s = trainer->iterate();
      out.insert(out.end(), {s.ep_ret, s.ep_cost[0], s.ep_cost[1], s.agent[0].kl, s.agent[1].value_loss});
    }
    for (const auto& p : trainer->agents[1].actor.parameters()) out.insert(out.end(), p.data(), p.data() + p.size());
    return out;
  };
  EXPECT_EQ(run(false), run(true));
}

}  // namespace
}  // namespace safehands
