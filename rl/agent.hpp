// One agent's learnable parts, shared by all four algorithms (docs/design.md §6.2): an
// actor (MLP trunk + Gaussian head with the state-independent std), a reward critic and a cost
// critic on the centralized state (outputs in normalised value units), an Adam per network with
// global-norm clipping, a value normaliser per critic, and the agent's Lagrange multiplier.
// The algorithms differ only in the per-sample weights they hand to policy_step().
// An actor update is log_prob() on a batch, then policy_step() on that same batch. Every pass
// over more than NetworkConfig::max_batch samples runs in passes of at most that many.
#pragma once

#include <algorithm>
#include <cstdint>
#include <random>

#include "common/archive.hpp"
#include "rl/adam.hpp"
#include "rl/advantage.hpp"
#include "rl/communicator.hpp"
#include "rl/fisher.hpp"
#include "rl/gaussian_policy.hpp"
#include "rl/lagrange.hpp"
#include "rl/mlp.hpp"

namespace safehands::rl {

struct NetworkConfig {
  int hidden = 128;          // the CPU default; the reference's 512 (configs/presets/reference.yaml)
  int blocks = 3;            // Linear -> ELU -> LayerNorm blocks (the reference's fc1 + layer_N 2)
  bool feature_norm = true;  // input LayerNorm
  float actor_lr = 5e-4f, critic_lr = 5e-3f, adam_eps = 1e-5f, max_grad_norm = 10.0f;
  float value_clip = 0.2f, huber_delta = 10.0f;
  bool reference_huber = false;  // the reference's Huber (0 below -delta), off: docs/design.md §6.2
  GemmBackend gemm = GemmBackend::kOneDnn;  // the networks' products (rl/gemm.hpp)
  // Samples per network pass: a larger batch runs in passes of at most this many, the gradients
  // summed over them (the same sums in another order), so the networks' per-sample buffers,
  // which are most of a run's memory, stay bounded by it whatever the env count.
  int max_batch = 4096;
};

class Agent {
 public:
  using Mat = Eigen::MatrixXf;
  using ConstRef = Eigen::Ref<const Mat>;
  Agent(int obs_dim, int state_dim, int act_dim, const NetworkConfig& config, std::uint64_t seed);

  // Mean actions [act_dim x B] for observations [obs_dim x B].
  const Mat& mean(const ConstRef& obs);
  // Critic outputs (normalised units) [1 x B].
  const Mat& value_r(const ConstRef& state) { return forward_in_passes(critic_r, state, value_[0]); }
  const Mat& value_c(const ConstRef& state) { return forward_in_passes(critic_c, state, value_[1]); }

  // One Adam step on a critic towards returns `ret` (raw units; normalised here after updating
  // the normaliser), with the clipped Huber value loss against the rollout's outputs `v_old`.
  // Returns the loss before the step.
  float critic_step(bool cost, const ConstRef& state, const float* v_old, const float* ret, int n);

  // Per-dimension log-probs [act_dim x B] of actions under the current actor, valid until the
  // next log_prob(). On a batch of one pass the actor keeps it, and policy_step() and
  // policy_gradient() back-propagate through it rather than repeat it (an epoch evaluates the
  // ratio and then its gradient on the same batch); a larger batch is passed again, a pass at a
  // time, by the step.
  const Mat& log_prob(const ConstRef& obs, const ConstRef& actions);

  // One Adam step on the actor for the loss -sum_i w_i * log_ratio_i (+ -entropy_coef * H), where
  // w = d surrogate / d log_ratio from surrogate.hpp; log_ratio_i = sum_d (logp_new - logp_old),
  // on the batch (obs, actions) of the last log_prob(). Returns the gradient norm before clipping.
  // Throws std::logic_error if the actor has run another pass or changed since that log_prob().
  float policy_step(const ConstRef& obs, const ConstRef& actions, const float* weight, float entropy_coef);

  // The gradient of sum_i w_i log_ratio_i with respect to (network parameters, std parameters)
  // on the batch of the last log_prob(), without a step (MACPO's natural-gradient direction
  // starts from it). The same precondition as policy_step().
  void policy_gradient(const ConstRef& obs, const ConstRef& actions, const float* weight,
                       PolicyVector<float>& gradient);
  // Calls f() once per pass over obs with the actor holding that pass (what a Fisher product
  // reads): once, without a new pass, when the last mean() was of this whole batch.
  template <class F>
  void for_each_actor_pass(const ConstRef& obs, F&& f) {
    if (obs.cols() <= config.max_batch && mean_pass_ == Pass{obs.data(), obs.cols(), actor.passes()}) return f();
    for_passes(obs.cols(), [&](Eigen::Index first, Eigen::Index count) {
      actor.forward(obs.middleCols(first, count));
      f();
    });
  }
  // Bytes of what grows with the batch: the three networks' buffers and the agent's own.
  size_t batch_bytes() const;
  // Parameters as a vector, and setting them back (line searches).
  void policy_parameters(PolicyVector<float>& theta);
  void set_policy_parameters(const PolicyVector<float>& theta);

  NetworkConfig config;
  Mlp<float> actor, critic_r, critic_c;
  DiagGaussian<float> dist;
  Adam<float> actor_opt, critic_r_opt, critic_c_opt;
  ValueNormalizer norm_r, norm_c;
  // The ranks whose gradients and batch statistics this agent's steps average (rl/communicator.hpp).
  const Communicator* comm = &single_process();
  double lambda = 0.78;           // Lagrange multiplier (MAPPO-L, MACPAO)
  LagrangeMemory lambda_memory;  // what its rule remembers (Adam moments, PID terms)

  // The actor's trainable tensors: the MLP's, then the std parameters (as its Adam sees them).
  // The views are writable, so the pass of the last log_prob() counts as stale after this.
  std::vector<Eigen::Map<Eigen::VectorXf>>& actor_params();

 private:
  std::vector<Eigen::Map<Eigen::VectorXf>>& actor_grads();
  void accumulate_log_ratio_gradient(const ConstRef& obs, const ConstRef& actions, const float* weight, float scale);
  // f(first, count) over the passes of a batch of n samples: max_batch at a time, the last
  // one what is left
  template <class F>
  void for_passes(Eigen::Index n, F&& f) const {
    const Eigen::Index step = config.max_batch;
    for (Eigen::Index first = 0; first < n; first += step) f(first, std::min(step, n - first));
  }
  // net's outputs on x: its own output buffer for one pass, `out` (kept) for several
  const Mat& forward_in_passes(Mlp<float>& net, const ConstRef& x, Mat& out);
  long log_prob_pass_ = -1;  // actor.passes() right after the last log_prob(), -1 once stale
  struct Pass {  // which batch the actor's last pass was of
    const float* data = nullptr;
    Eigen::Index cols = 0;
    long pass = -1;
    bool operator==(const Pass&) const = default;
  } mean_pass_;
  // What the steps write, kept from call to call: an iteration allocates nothing once the
  // batch sizes have been seen.
  TensorViews<Eigen::VectorXf> actor_param_views_, actor_grad_views_;
  Mat logp_, log_prob_weight_, dmean_, mean_, value_[2];
  std::vector<float> critic_target_[2];  // per critic (they step on two threads)
  Mat critic_grad_[2];
};

// An agent's complete learnable state (weights, std parameters, Adam moments and step counts,
// value normalisers, lambda), bit-exact. load_agent throws std::runtime_error, naming the
// network, when the stored shapes differ from this agent's (another network config or task).
void save_agent(ArchiveWriter& out, Agent& agent);
void load_agent(ArchiveReader& in, Agent& agent);

}  // namespace safehands::rl
