#include "rl/finite_check.hpp"

#include <cmath>
#include <string>

#include "rl/trainer.hpp"

namespace safehands::rl {

namespace {

std::string describe(double x) { return std::isnan(x) ? "NaN" : x > 0 ? "+inf" : "-inf"; }

template <class Derived>
long first_non_finite(const Eigen::DenseBase<Derived>& m) {
  for (Eigen::Index i = 0; i < m.size(); ++i)
    if (!std::isfinite(m.derived().data()[i])) return long(i);
  return -1;
}

// The checks build their messages only when they throw: what() names the tensor or value.
template <class What>
void check_network(const Mlp<float>& net, const What& what) {
  for (size_t l = 0; l < net.layers.size(); ++l) {
    const auto& layer = net.layers[l];
    auto check = [&](const auto& tensor, const char* name) {
      const long i = first_non_finite(tensor);
      if (i >= 0)
        throw NonFiniteError(what() + " are not finite (" + describe(tensor.derived().data()[i]) + " in layer " +
                             std::to_string(l) + " " + name + ", entry " + std::to_string(i) + ")");
    };
    check(layer.W, "weights");
    check(layer.b, "biases");
    check(layer.gamma, "scales");
  }
}

template <class What>
void check_value(double x, const What& what) {
  if (!std::isfinite(x)) throw NonFiniteError(what() + " is not finite (" + describe(x) + ")");
}

}  // namespace

void check_finite_after_update(const IterationStats& s, const std::vector<Agent>& agents) {
  // "agent a's <what>", built only for a message
  const auto named = [](size_t a, const char* what) {
    return [a, what] { return "agent " + std::to_string(a) + "'s " + what; };
  };
  try {
    // the state the next iteration reads first, then the update's figures
    for (size_t a = 0; a < agents.size(); ++a) {
      const Agent& g = agents[a];
      check_value(g.lambda, named(a, "Lagrange multiplier"));
      check_value(g.norm_r.m1, named(a, "reward normaliser mean"));
      check_value(g.norm_r.m2, named(a, "reward normaliser second moment"));
      check_value(g.norm_c.m1, named(a, "cost normaliser mean"));
      check_value(g.norm_c.m2, named(a, "cost normaliser second moment"));
      check_network(g.actor, named(a, "actor parameters"));
      check_network(g.critic_r, named(a, "reward critic parameters"));
      check_network(g.critic_c, named(a, "cost critic parameters"));
      if (const long i = first_non_finite(g.dist.p); i >= 0)
        throw NonFiniteError(named(a, "action std parameters")() + " are not finite (" + describe(g.dist.p[i]) +
                             ", dimension " + std::to_string(i) + ")");
    }
    for (size_t a = 0; a < agents.size(); ++a) {
      const AgentStats& st = s.agent[a];
      check_value(st.policy_loss, named(a, "policy loss"));
      check_value(st.value_loss, named(a, "reward critic loss"));
      check_value(st.cost_value_loss, named(a, "cost critic loss"));
      check_value(st.grad_norm, named(a, "actor gradient norm"));
      check_value(st.kl, named(a, "KL divergence"));
    }
  } catch (const NonFiniteError& e) {
    throw NonFiniteError("iteration " + std::to_string(s.iteration) + ": " + e.what() + " after the update");
  }
}

}  // namespace safehands::rl
