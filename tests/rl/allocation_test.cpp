// After the first, a training iteration (rollout, returns, update, checks) allocates nothing: the
// networks keep their buffers for the two batch sizes they see, and the agents, the update and
// the rollout buffer keep every per-sample vector they write. The learners run on the Eigen
// backend here, on shapes whose GEMMs pack on the stack: oneDNN's execute allocates inside the
// library, and Eigen's GEMM packs larger shapes on the heap; those are the libraries', not ours.
#include <gtest/gtest.h>

#include "rl/trainer.hpp"
#include "rl/point_masses.hpp"
#include "support/allocation_counter.hpp"

namespace safehands::testing {
namespace {

TEST(Allocation, ATrainingIterationAllocatesNothingAfterWarmUp) {
  for (const char* algorithm : {"happo", "mappo_l", "macpao", "macpo"}) {
    rl::TrainConfig c;
    c.algorithm = rl::algorithm_from_name(algorithm);
    c.rollout = 7;  // episodes of 20 steps end inside some rollouts and not others: truncated bootstraps vary
    c.network.hidden = 16;
    c.network.blocks = 2;
    c.network.gemm = rl::GemmBackend::kEigen;
    c.seed = 3;
    PointMasses env(6);
    rl::Trainer trainer(env, c);
    trainer.iterate();  // the first iteration sizes what the later ones reuse
    // iterations 1 .. 6: episodes end (all 6 envs at once) in the rollouts of iterations 2 and 5
    long allocations = 0, episodes = 0;
    {
      AllocationCounter counter;
      for (int i = 0; i < 6; ++i) episodes += trainer.iterate().episodes;
      allocations = counter.count();
    }
    EXPECT_GT(episodes, 0) << algorithm << ": episodes ended, so truncated states were bootstrapped";
    EXPECT_EQ(allocations, 0) << algorithm << ": 6 iterations";
  }
}

}  // namespace
}  // namespace safehands::testing
