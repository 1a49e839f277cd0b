// Everything observable of a training run, as one vector to compare bit for bit: the stats of
// the given iterations and the agents' final parameters, an Adam moment and a normaliser.
#pragma once

#include <vector>

#include "rl/trainer.hpp"

namespace safehands::testing {

inline std::vector<double> fingerprint(rl::Trainer& t, const std::vector<rl::IterationStats>& stats) {
  std::vector<double> out;
  for (const rl::IterationStats& s : stats) {
    out.insert(out.end(), {double(s.iteration), double(s.episodes), s.ep_ret, s.ep_cost[0], s.ep_cost[1], s.lambda[0],
                           s.lambda[1]});
    for (const rl::AgentStats& a : s.agent)
      out.insert(out.end(), {a.policy_loss, a.value_loss, a.cost_value_loss, a.kl, a.clip_fraction, a.entropy});
  }
  for (rl::Agent& a : t.agents) {
    for (auto* net : {&a.actor, &a.critic_r, &a.critic_c})
      for (const auto& p : net->parameters()) out.insert(out.end(), p.data(), p.data() + p.size());
    out.insert(out.end(), a.actor_opt.m.back().data(), a.actor_opt.m.back().data() + a.actor_opt.m.back().size());
    out.push_back(a.norm_r.mean());
  }
  return out;
}

}  // namespace safehands::testing
