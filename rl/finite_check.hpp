// After an update, everything the next iteration reads must be finite: a NaN or an infinity in a
// loss, a gradient norm, a weight, a std parameter, a normaliser or a multiplier would spread
// through every later iteration (NaN actions, NaN critics) while the run carries on. The check
// throws, naming the first non-finite quantity, so a run stops at the iteration it broke and the
// checkpoints written before it stay the last good state.
#pragma once

#include <stdexcept>
#include <vector>

#include "rl/agent.hpp"

namespace safehands::rl {

struct IterationStats;

struct NonFiniteError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Throws NonFiniteError ("iteration 3: agent 0's actor weights are not finite (NaN at layer 2,
// entry 17)") if any learner quantity of `agents` or `stats` is not finite.
void check_finite_after_update(const IterationStats& stats, const std::vector<Agent>& agents);

}  // namespace safehands::rl
