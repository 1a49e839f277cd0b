// The training loop all four algorithms share (algorithms_reference 2.3): rollouts of T steps
// into the shared buffer, returns and advantages, then the algorithm's sequential per-agent
// update, and the per-iteration statistics. Each algorithm is a function with the same
// signature in its own file (happo.cpp, mappo_lagrangian.cpp, macpao.cpp); they differ only in
// the agent order, the factor they pass to the surrogate, and how cost enters.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "rl/agent.hpp"
#include "rl/multi_agent_env.hpp"
#include "rl/rollout_buffer.hpp"

namespace safehands::rl {

struct TrainConfig {
  std::string algorithm = "macpao";  // happo, mappo_l, macpao, macpo
  std::string macpao_mode = "paper";  // paper (eqs. 5-6) or code (the reference's MAPPO-L variant)
  int rollout = 8;                   // T, steps per iteration (the reference's episode_length)
  int ppo_epochs = 5;
  float gamma = 0.96f, gae_lambda = 0.95f, clip = 0.2f, entropy_coef = 0.0f;
  float cost_limit = 25.0f;          // d, per episode and agent
  float lambda_lr = 1e-5f, lambda_init = 0.78f;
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
  long iteration = 0, env_steps = 0;  // env_steps of this iteration (T x N)
  int episodes = 0;                  // finished in this iteration
  double ep_ret = 0;                 // mean episode return of those (team reward summed per step)
  double ep_cost[2] = {0, 0};        // mean episode cost per agent
  double success_rate = 0;           // share of those episodes that met the task's goal
  long nan_actions = 0;              // NaN action entries the env replaced by 0 in this iteration
  long physics_faults = 0;           // envs whose physics faulted in this iteration
  double lambda[2] = {0, 0};
  AgentStats agent[2];
  double rollout_seconds = 0, update_seconds = 0;  // wall time of the two halves of the iteration
};

// Constructing a Trainer tunes the process's allocator once (rl/memory.hpp).
class Trainer {
 public:
  Trainer(MultiAgentEnv& env, const TrainConfig& config);
  IterationStats iterate();  // one rollout and one update
  long iteration() const { return iteration_; }  // iterations done so far

  // The learner's checkpoint section (rl/checkpoint.hpp): both agents, then the loop's own
  // state (iteration, last J_c, running episode sums, the rollout buffer's first slot, whose
  // values come from the critics before the last update). The env is a section of its own.
  // Non-const only because the networks expose their parameters as mutable views.
  void save_learner(ArchiveWriter& out);
  void load_learner(ArchiveReader& in);
  MultiAgentEnv& env() { return env_; }

  TrainConfig config;
  std::vector<Agent> agents;
  RolloutBuffer buffer;
  double last_ep_cost[2] = {0, 0};  // J_c of the previous iteration's finished episodes (per agent)

 private:
  void collect(IterationStats& stats);
  MultiAgentEnv& env_;
  long iteration_ = 0;
  std::vector<double> ret_acc_, cost_acc_;  // [N], [N][2] running episode sums
};

// The per-agent update of each algorithm (given advantages in the buffer).
struct UpdateContext {
  const TrainConfig& config;
  std::vector<Agent>& agents;
  RolloutBuffer& buffer;
  const double* last_ep_cost;  // [2]
  long iteration;
  IterationStats& stats;
};
void update_happo(UpdateContext& ctx);
void update_mappo_lagrangian(UpdateContext& ctx);
void update_macpao(UpdateContext& ctx);
void update_macpo(UpdateContext& ctx);

// Helpers the updates share (update_common.cpp).
// A random permutation of the agents, seeded by (seed, iteration): HAPPO, MAPPO-L and MACPO.
std::vector<int> random_agent_order(const UpdateContext& ctx);
// Advantages of agent a from the buffer, normalised over the batch ((A - mean) / (std + eps)).
std::vector<float> normalized_advantage(const RolloutBuffer& b, int agent, bool cost, float eps);
// sum over action dims of (logp_new - logp_ref) per sample.
std::vector<float> log_ratio(const Eigen::MatrixXf& logp_new, const Eigen::MatrixXf& logp_ref);
// Both critics' steps for agent a (reward, and cost when `with_cost`); records their losses.
void critic_steps(Agent& agent, RolloutBuffer& b, int a, bool with_cost, AgentStats& stats);
// KL, clip fraction and entropy of agent a's updated policy against the rollout's, from the
// updated policy's log-probs of the rollout actions (`eps` the clip range its update used),
// into stats.agent[a].
void record_policy_stats(UpdateContext& ctx, int a, const Eigen::MatrixXf& logp_updated,
                         const Eigen::MatrixXf& logp_rollout, float eps);
// The end of agent a's turn in a sequential update: its policy stats against the rollout's
// (record_policy_stats, `eps` its clip range), and factor *= its ratio updated / before its update
// (logp_old), sample by sample: the next agent's product of the updated agents' ratios.
void finish_agent_turn(UpdateContext& ctx, int a, const Eigen::MatrixXf& obs, const Eigen::MatrixXf& act,
                       const Eigen::MatrixXf& logp_rollout, const Eigen::MatrixXf& logp_old, float eps,
                       std::vector<float>& factor);
// The Lagrange multiplier step of MAPPO-L (algorithms_reference 4).
void lagrange_step(Agent& agent, const TrainConfig& c, double ep_cost, const std::vector<float>& ratio,
                   const std::vector<float>& adv_c);

}  // namespace safehands::rl
