// Two training iterations of every learner on every task (through the VecEnv adapter): the
// pipeline runs end to end, statistics and parameters stay finite, no physics fault.
#include <gtest/gtest.h>

#include <cmath>

#include "rl/trainer.hpp"
#include "tasks/learner_env.hpp"

namespace safehands {
namespace {

TEST(TrainingSmoke, EveryAlgorithmOnEveryTask) {
  for (Task task : {Task::kHandOver, Task::kCloseDoor, Task::kOpenPenCap, Task::kClosePenCap})
    for (const char* algo : {"happo", "mappo_l", "macpo", "macpao"}) {
      EnvConfig ec;
      ec.num_envs = 4;
      auto env = make_env(task, ec);
      LearnerEnv adapter(*env);
      rl::TrainConfig tc;
      tc.algorithm = algo;
      tc.rollout = 4;
      tc.ppo_epochs = 2;
      tc.network.hidden = 16;
      tc.network.blocks = 1;
      rl::Trainer trainer(adapter, tc);
      for (int i = 0; i < 2; ++i) {
        const rl::IterationStats s = trainer.iterate();
        EXPECT_EQ(s.env_steps, 16);
        EXPECT_TRUE(std::isfinite(s.value_loss)) << task_name(task) << " " << algo;
        EXPECT_TRUE(std::isfinite(s.grad_norm)) << task_name(task) << " " << algo;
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

}  // namespace
}  // namespace safehands
