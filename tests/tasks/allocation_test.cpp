// After warm-up, a physics step with contacts allocates nothing: every buffer (contact lists,
// solver workspaces, the engine's scratch) is sized when the data are built or in the first
// steps. (The task scenes also call FCL for the pairs our narrow phase does not handle, and
// FCL 0.7 allocates inside its GJK: its shapes' support objects and a convex mesh's support
// search; those are FCL's, not ours.)
#include <gtest/gtest.h>

#include <random>

#include "support/allocation_counter.hpp"
#include "support/contact_scenes.hpp"

namespace safehands::testing {
namespace {

TEST(Allocation, APhysicsStepAllocatesNothingAfterWarmUp) {
  Sim<PackF> sim(busy_scene(), 64);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-0.5, 0.5);
  for (int e = 0; e < 64; ++e) sim.data.ctrl.set(e, 0, u(rng));
  for (int i = 0; i < 50; ++i) sim.step();  // the box and the ball land: contact lists reach their sizes
  long allocations = 0;
  {
    AllocationCounter counter;
    for (int i = 0; i < 200; ++i) sim.step();
    allocations = counter.count();
  }
  EXPECT_GT(sim.contacts.contacts(0).size(), 0u) << "contacts were active";
  EXPECT_EQ(allocations, 0) << "200 steps of 64 envs with contacts, friction, a limit and a drive";
}

}  // namespace
}  // namespace safehands::testing
