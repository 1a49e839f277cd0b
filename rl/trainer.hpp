// The training loop all four algorithms share: rollouts of T steps into the shared buffer,
// returns and advantages, then the algorithm's sequential per-agent update, and the
// per-iteration statistics. Each algorithm is a function with the same signature in its own
// file (happo.cpp, mappo_lagrangian.cpp, macpao.cpp, macpo.cpp): the three PPO-style learners
// differ in their surrogate (where the earlier agents' ratios enter, how cost enters) and in the
// agent order; MACPO replaces the clipped steps by a trust-region (CPO) step.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "rl/agent.hpp"
#include "rl/multi_agent_env.hpp"
#include "rl/rollout_buffer.hpp"

namespace safehands::rl {

enum class Algorithm { kHappo, kMappoL, kMacpao, kMacpo };
enum class MacpaoMode { kPaper, kCode };  // eqs. 5-6, or the reference code's MAPPO-L variant
enum class AgentOrder { kAdvantage, kRandom };  // MACPAO: by mean reward advantage, or a random permutation
// How MAPPO-L and MACPAO move their Lagrange multipliers:
//   reference: after every actor step, lambda += lr ((J_c - d)(1 - gamma) + mean(rho A_C)), J_c
//     the previous iteration's mean episode cost (the reference code);
//   adam: once per iteration, before the update, an Adam step of size lr on J_c - d with J_c this
//     iteration's mean episode cost (OmniSafe's Lagrange multiplier);
//   pid: once per iteration, before the update, the PID Lagrangian on the same J_c (lagrange.hpp);
//   lambda >= 0 in all.
enum class LambdaRule { kReference, kAdam, kPid };

// Names as configs and checkpoints spell them; the parsers throw std::invalid_argument listing
// the valid names.
const char* algorithm_name(Algorithm a);
Algorithm algorithm_from_name(const std::string& name);
const char* macpao_mode_name(MacpaoMode m);
MacpaoMode macpao_mode_from_name(const std::string& name);
const char* agent_order_name(AgentOrder o);
AgentOrder agent_order_from_name(const std::string& name);
const char* lambda_rule_name(LambdaRule r);
LambdaRule lambda_rule_from_name(const std::string& name);

struct TrainConfig {
  Algorithm algorithm = Algorithm::kMacpao;
  MacpaoMode macpao_mode = MacpaoMode::kPaper;
  AgentOrder agent_order = AgentOrder::kAdvantage;  // MACPAO's order (the other learners: random)
  // Bootstrap an episode that ends at its time limit from the critics' values of its final
  // state (Pardo et al. 2018); false: every end is terminal, as the reference.
  bool proper_time_limits = true;
  // The cost advantage is normalised by max(its batch std, this), in cost-steps: a batch without
  // cost (where A_C is the cost critic's noise) does not enter the policy gradient at unit scale.
  float cost_advantage_std_floor = 1.0f;
  int rollout = 8;                   // T, steps per iteration (the reference's episode_length)
  int ppo_epochs = 5;
  float gamma = 0.96f, gae_lambda = 0.95f, clip = 0.2f, entropy_coef = 0.0f;
  float cost_limit = 25.0f;          // d, per episode and agent
  LambdaRule lambda_rule = LambdaRule::kAdam;  // OmniSafe's rule and rate (docs/design.md §6.6)
  float lambda_lr = 0.035f, lambda_init = 0.78f;
  PidGains lambda_pid;                         // lambda_rule: pid
  float kl_threshold = 0.016f, cpo_fraction = 0.27f;  // MACPO's trust region and first line-search step
  int line_search_steps = 10, cg_iterations = 10;
  std::uint64_t seed = 1;
  NetworkConfig network;
};

// One agent's update, measured after its last epoch against the rollout policy.
struct AgentStats {
  double policy_loss = 0;      // minus the algorithm's policy objective (last epoch, before its step)
  double value_loss = 0, cost_value_loss = 0;  // critics' losses (last epoch, before the step)
  double kl = 0;               // mean KL(rollout policy || updated policy), per sample, k3 estimator
  double clip_fraction = 0;    // share of samples whose ratio left [1 - eps, 1 + eps]
  double entropy = 0;          // of the updated policy, per action dimension
  double grad_norm = 0;        // actor gradient norm before clipping (MACPO: natural step norm)
};

struct IterationStats {
  long iteration = 0, env_steps = 0;  // env_steps of this iteration (T x N x ranks)
  int episodes = 0;                  // finished in this iteration
  double ep_ret = 0;                 // mean episode return of those (team reward summed per step)
  double ep_cost[2] = {0, 0};        // mean episode cost per agent
  double success_rate = 0;           // share of those episodes that met the task's goal
  double rollout_cost[2] = {0, 0};   // mean cost per env-step of the rollout, per agent (0: a cost-free batch)
  long nan_actions = 0;              // NaN action entries the env replaced by 0 in this iteration
  long physics_faults = 0;           // envs whose physics faulted in this iteration
  double lambda[2] = {0, 0};
  AgentStats agent[2];
  double rollout_seconds = 0, update_seconds = 0;  // wall time of the two halves of the iteration
};

// What an update writes besides the agents, kept by the trainer from iteration to iteration: an
// iteration allocates nothing once it has seen its sizes (tests/rl/allocation_test.cpp).
struct UpdateWorkspace {
  std::vector<int> order;             // the agents in the order of their turns
  std::vector<double> mean_advantage; // per agent (MACPAO's order)
  // per sample: the product of the earlier agents' ratios, the objective's weights, the ratio
  // the dual step reads, the log ratios of an epoch and of a turn's end, the objective's scratch
  // [2 n], the normalised advantages
  std::vector<float> factor, weight, ratio, log_ratio, turn_log_ratio, scratch, adv_r, adv_c;
  Eigen::MatrixXf logp_old;  // an agent's log-probs before its update
  struct Cpo {               // MACPO's step in the policy's parameter space
    PolicyVector<float> g, b, vg, vb, x, theta0, theta;
    FisherProduct<float> fisher;
    ConjugateGradient<PolicyVector<float>> cg;
    Eigen::MatrixXf mean_old, kl;
    Eigen::VectorXf std_old;
  } cpo;
  // The vectors the learners write by index sized for a batch of n (factor all ones); the
  // others are sized by the helpers that fill them.
  UpdateWorkspace& begin(int n);
  size_t bytes() const;  // of the per-sample arrays above
};

// Constructing a Trainer tunes the process's allocator once (rl/memory.hpp).
// Data-parallel over the ranks of `comm`: each rank steps its own env (the same size on every
// rank; rank r's envs are the global envs r N .. r N + N - 1, so their action noise is what those
// envs draw in one process of R N envs), and every update reduces over all ranks' batches, so
// the ranks' parameters stay bit-identical; they start from rank 0's initial agents, broadcast
// by the constructor. `comm` must outlive the trainer.
class Trainer {
 public:
  Trainer(MultiAgentEnv& env, const TrainConfig& config, const Communicator& comm = single_process());
  IterationStats iterate();  // one rollout and one update
  long iteration() const { return iteration_; }  // iterations done so far

  // The learner's checkpoint section (rl/checkpoint.hpp): both agents, then the loop's own
  // state (iteration, last J_c, running episode sums, the rollout buffer's first slot, whose
  // values come from the critics before the last update). The env is a section of its own.
  // Non-const only because the networks expose their parameters as mutable views.
  void save_learner(ArchiveWriter& out);
  void load_learner(ArchiveReader& in);
  MultiAgentEnv& env() { return env_; }
  const Communicator& comm() const { return comm_; }
  // Throws std::runtime_error naming the ranks whose agents (parameters, optimiser states,
  // normalisers, multipliers) differ from rank 0's; a no-op for one process.
  void check_ranks_agree();
  // The learner's bytes that grow with the env count, by part: the rollout buffer, the agents'
  // network buffers and batch arrays (Agent::batch_bytes), the update's per-sample workspace.
  struct Footprint {
    size_t rollout = 0, networks = 0, update = 0;
  };
  Footprint bytes() const;

  TrainConfig config;
  std::vector<Agent> agents;
  RolloutBuffer buffer;
  double last_ep_cost[2] = {0, 0};  // J_c of the previous iteration's finished episodes (per agent)

 private:
  void collect(IterationStats& stats);
  void reduce_stats(IterationStats& stats) const;  // the iteration's statistics over every rank
  MultiAgentEnv& env_;
  const Communicator& comm_;
  long iteration_ = 0;
  std::vector<double> ret_acc_, cost_acc_;  // [N], [N][2] running episode sums
  std::vector<float> actions_;              // [N][2][act_dim], a rollout step's
  UpdateWorkspace work_;
};

// Bytes the learner will allocate for an env of these sizes and this config: the rollout buffer,
// and per agent the actor and two critics with their gradients and Adam moments, the
// activations of their passes (at most network.max_batch samples each) and the batch-wide
// arrays. An estimate from the shapes, to refuse a config the machine cannot hold before
// allocating any of it (tested against the resident size of a real run).
double estimated_learner_bytes(int num_envs, int obs_dim, int state_dim, int act_dim, const TrainConfig& c);

// The per-agent update of each algorithm (given advantages in the buffer).
struct UpdateContext {
  const TrainConfig& config;
  std::vector<Agent>& agents;
  RolloutBuffer& buffer;
  const double* last_ep_cost;  // [2]
  long iteration;
  IterationStats& stats;
  const Communicator& comm;  // the ranks every batch quantity is summed over
  UpdateWorkspace& work;
};
void update_happo(UpdateContext& ctx);
void update_mappo_lagrangian(UpdateContext& ctx);
void update_macpao(UpdateContext& ctx);
void update_macpo(UpdateContext& ctx);

// One agent's policy objective (to maximise) on a batch of n samples and its gradient with
// respect to each sample's log ratio sum_d (logp_new - logp_rollout), where each algorithm's
// math differs. The tests pin each on hand-checkable batches.
struct PolicyBatch {
  int n = 0;
  const float* log_ratio = nullptr;  // [n]
  const float* factor = nullptr;     // [n] M, the product of the earlier agents' ratios (detached)
  const float* adv_r = nullptr;      // [n] normalised reward advantages
  const float* adv_c = nullptr;      // [n] normalised cost advantages (the safe learners)
  double lambda = 0;                 // the agent's Lagrange multiplier
  float eps = 0.2f;                  // clip range
  float* scratch = nullptr;          // [2 n] work space
};
float happo_objective(const PolicyBatch& p, float* grad);     // mean M min(rho A_R, clip(rho) A_R)
float mappo_l_objective(const PolicyBatch& p, float* grad);   // the same on A_R - lambda A_C
// paper: S_R - lambda S_C with f = rho clip(M, 1 +- eps/2) inside both clips (eqs. 5-6); code:
// PPO on A_R - lambda A_C with M ignored (the reference code)
float macpao_objective(MacpaoMode mode, const PolicyBatch& p, float* grad);
// MACPAO's clip range for the k-th agent updated (k from 0) of n: eps (paper), or the reference
// code's schedule eps (0.9 + 0.1 (k + 1) / n)
float macpao_clip(const TrainConfig& c, int k, int agents);

// Helpers the updates share (update_common.cpp).
// A random permutation of the agents, seeded by (seed, iteration): HAPPO, MAPPO-L and MACPO
// (into ctx.work.order).
const std::vector<int>& random_agent_order(UpdateContext& ctx);
// MACPAO's order: agents by their mean raw reward advantage over the batch, largest first, ties
// to the larger id (the reference code's sort), into work.order.
const std::vector<int>& advantage_agent_order(const RolloutBuffer& b, const Communicator& comm, UpdateWorkspace& work);
// Advantages of agent a from the buffer, normalised over the batch: (A - mean) / (std + eps)
// (std the unbiased batch std), with std replaced by max(std, std_floor) (0: none), into out.
// The mean and std are over the batch of every rank of `comm`.
void normalized_advantage(const RolloutBuffer& b, int agent, bool cost, float eps, float std_floor,
                          const Communicator& comm, std::vector<float>& out);
// agent a's reward advantages, normalised over the batch of every rank (into ctx.work.adv_r)
const std::vector<float>& normalized_reward_advantage(UpdateContext& ctx, int agent, float eps);
// agent a's cost advantages, normalised with the config's floor, every safe learner (ctx.work.adv_c)
const std::vector<float>& normalized_cost_advantage(UpdateContext& ctx, int agent, float eps);
// sum over action dims of (logp_new - logp_ref) per sample, into out.
const std::vector<float>& log_ratio(const Agent::ConstRef& logp_new, const Agent::ConstRef& logp_ref,
                                    std::vector<float>& out);
// Both critics' steps for agent a (reward, and cost when `with_cost`); records their losses.
void critic_steps(Agent& agent, RolloutBuffer& b, int a, bool with_cost, AgentStats& stats);
// KL, clip fraction and entropy of agent a's updated policy against the rollout's, from the
// updated policy's log-probs of the rollout actions (`eps` the clip range its update used),
// into stats.agent[a].
void record_policy_stats(UpdateContext& ctx, int a, const Agent::ConstRef& logp_updated,
                         const Agent::ConstRef& logp_rollout, float eps);
// The end of agent a's turn in a sequential update: its policy stats against the rollout's
// (record_policy_stats, `eps` its clip range), and factor *= its ratio updated / before its update
// (logp_old), sample by sample, on ctx.work.factor: the next agent's product of the updated
// agents' ratios.
void finish_agent_turn(UpdateContext& ctx, int a, const Agent::ConstRef& obs, const Agent::ConstRef& act,
                       const Agent::ConstRef& logp_rollout, const Agent::ConstRef& logp_old, float eps);
// The reference rule's Lagrange step after an actor step (nothing under the adam rule).
void lagrange_step(Agent& agent, const TrainConfig& c, double ep_cost, const std::vector<float>& ratio,
                   const std::vector<float>& adv_c);
// The adam or pid rule's step, once per iteration on this iteration's mean episode cost J_c
// (nothing under the reference rule).
void lagrange_iteration_step(Agent& agent, const TrainConfig& c, double ep_cost);

}  // namespace safehands::rl
