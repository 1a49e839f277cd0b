// A non-finite learner quantity stops training at the iteration it appears, naming it: a NaN
// weight planted in an actor (which spreads to the other agent through the sequential factor,
// so either may be named first), a NaN multiplier, an infinite normaliser.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "point_masses.hpp"
#include "rl/finite_check.hpp"
#include "rl/trainer.hpp"

namespace safehands::rl {
namespace {

TrainConfig tiny() {
  TrainConfig c;
  c.rollout = 4;
  c.network.hidden = 8;
  c.network.blocks = 1;
  return c;
}

std::string error_of(Trainer& t) {
  try {
    t.iterate();
  } catch (const NonFiniteError& e) {
    return e.what();
  }
  return "";
}

TEST(FiniteCheck, ANanWeightStopsTheNextIterationNamingIt) {
  testing::PointMasses env(4);
  Trainer t(env, tiny());
  t.iterate();
  t.agents[1].actor.layers[1].W(0, 0) = std::numeric_limits<float>::quiet_NaN();
  const std::string e = error_of(t);
  EXPECT_EQ(e.rfind("iteration 1: agent ", 0), 0u) << e;
  EXPECT_NE(e.find("not finite"), std::string::npos) << e;
  EXPECT_EQ(t.iteration(), 1) << "the broken iteration does not count";
}

TEST(FiniteCheck, NamesTheMultiplierAndTheNormaliser) {
  for (const bool multiplier : {true, false}) {
    testing::PointMasses env(4);
    Trainer t(env, tiny());
    if (multiplier) t.agents[0].lambda = std::numeric_limits<double>::quiet_NaN();
    else t.agents[0].norm_c.m2 = std::numeric_limits<double>::infinity();
    const std::string e = error_of(t);
    EXPECT_NE(e.find(multiplier ? "agent 0's Lagrange multiplier is not finite (NaN)" : "agent 0's cost normaliser"),
              std::string::npos) << e;
  }
}

TEST(FiniteCheck, AHealthyRunPasses) {
  testing::PointMasses env(4);
  Trainer t(env, tiny());
  for (int i = 0; i < 3; ++i) EXPECT_NO_THROW(t.iterate());
}

}  // namespace
}  // namespace safehands::rl
