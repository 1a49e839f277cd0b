#include "rl/trainer.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <stdexcept>
#include <string>

#include "rl/finite_check.hpp"
#include "rl/memory.hpp"
#include "rl/sampling.hpp"
#include "rl/side_by_side.hpp"

namespace safehands::rl {

namespace {
// A name table per enum: the parsers and the printers read the same list.
template <class E, size_t N>
E parse_name(const std::array<const char*, N>& names, const std::string& name, const char* what) {
  for (size_t i = 0; i < N; ++i)
    if (name == names[i]) return static_cast<E>(i);
  std::string valid;
  for (size_t i = 0; i < N; ++i) valid += (i ? ", " : "") + std::string(names[i]);
  throw std::invalid_argument("unknown " + std::string(what) + " '" + name + "' (" + valid + ")");
}
constexpr std::array<const char*, 4> kAlgorithmNames = {"happo", "mappo_l", "macpao", "macpo"};
constexpr std::array<const char*, 2> kMacpaoModeNames = {"paper", "code"};
constexpr std::array<const char*, 2> kAgentOrderNames = {"advantage", "random"};
constexpr std::array<const char*, 3> kLambdaRuleNames = {"reference", "adam", "pid"};

// The update of each algorithm, in Algorithm's order.
constexpr std::array<void (*)(UpdateContext&), 4> kUpdates = {update_happo, update_mappo_lagrangian, update_macpao,
                                                              update_macpo};
}  // namespace

const char* algorithm_name(Algorithm a) { return kAlgorithmNames[static_cast<size_t>(a)]; }
Algorithm algorithm_from_name(const std::string& n) { return parse_name<Algorithm>(kAlgorithmNames, n, "algorithm"); }
const char* macpao_mode_name(MacpaoMode m) { return kMacpaoModeNames[static_cast<size_t>(m)]; }
MacpaoMode macpao_mode_from_name(const std::string& n) {
  return parse_name<MacpaoMode>(kMacpaoModeNames, n, "macpao_mode");
}
const char* agent_order_name(AgentOrder o) { return kAgentOrderNames[static_cast<size_t>(o)]; }
const char* lambda_rule_name(LambdaRule r) { return kLambdaRuleNames[static_cast<size_t>(r)]; }
LambdaRule lambda_rule_from_name(const std::string& n) {
  return parse_name<LambdaRule>(kLambdaRuleNames, n, "lambda_rule");
}
AgentOrder agent_order_from_name(const std::string& n) {
  return parse_name<AgentOrder>(kAgentOrderNames, n, "agent_order");
}

double estimated_learner_bytes(int num_envs, int obs_dim, int state_dim, int act_dim, const TrainConfig& c) {
  const double T = c.rollout, N = num_envs, h = c.network.hidden, blocks = c.network.blocks, agents = 2;
  // floats per env and step in the buffer: both agents' observations, actions and their
  // per-agent scalars (log-prob, values, reward, cost, mask, advantages and returns), the state
  const double per_step = agents * (obs_dim + act_dim + 11) + state_dim;
  const double buffer = (T + 1) * N * per_step;
  const auto parameters = [&](double in, double out) {
    return 2 * in + in * h + h + (blocks - 1) * (h * h + h) + blocks * 2 * h + h * out + 2 * out;
  };
  // each parameter has a gradient and two Adam moments
  const double networks = agents * 4 * (parameters(obs_dim, act_dim) + 2 * parameters(state_dim, 1));
  // a pass keeps, per block and sample, the activation's output and the normalised xhat and two
  // gradients (rl/mlp.hpp runs the other layers inside them), and per sample the input's xhat;
  // on onednn_bf16 also the rounded inputs and gradients of its products (2 bytes each). The
  // actor's pass and both critics' (on two threads) are alive at once, each for the update's
  // passes (at most max_batch samples) and the rollout's. The allocator keeps the peaks of the
  // update's phases (rl/memory.hpp), which the resident size shows as 2.5 times these arrays
  // (measured at 3 x 128 on Hand Over; the test checks it).
  constexpr double kRetainedPeaks = 2.5;
  const double input = std::max(obs_dim, state_dim), max_batch = c.network.max_batch;
  const double rounded = c.network.gemm == GemmBackend::kOneDnnBf16 ? blocks * h + input / 2 : 0;
  const double pass_samples = std::min(T * N, max_batch) + std::min(N, max_batch);
  const double activations = kRetainedPeaks * 3 * pass_samples * (blocks * 4 * h + input + rounded);
  // the update's whole-batch arrays per sample and agent: log-probs, their weights, the old
  // means (MACPO) and the per-sample vectors of the update workspace
  const double update = T * N * agents * (3 * act_dim + 10);
  return 4.0 * (buffer + networks + activations + update);
}

Trainer::Trainer(MultiAgentEnv& env, const TrainConfig& c, const Communicator& comm)
    : config(c),
      buffer(c.rollout, env.num_envs(), 2, env.obs_dim(), env.state_dim(), env.act_dim()),
      env_(env),
      comm_(comm) {
  retain_freed_memory();  // a process-wide allocator setting; see memory.hpp for why and how much
  if (c.ppo_epochs < 1) throw std::invalid_argument("ppo_epochs must be at least 1, got " + std::to_string(c.ppo_epochs));
  for (int a = 0; a < 2; ++a) {
    agents.emplace_back(env.obs_dim(), env.state_dim(), env.act_dim(), c.network, c.seed * 2 + a);
    agents.back().comm = &comm;
    agents.back().lambda = c.lambda_init;
    agents.back().lambda_memory.pid_integral = c.lambda_init;
  }
  if (comm.size() > 1) {  // every rank starts from rank 0's agents, whatever its own build drew
    ArchiveWriter w;
    if (comm.rank() == 0)
      for (Agent& a : agents) save_agent(w, a);
    comm.broadcast(w.bytes, 0);
    ArchiveReader in(w.bytes, "rank 0's initial agents");
    for (Agent& a : agents) load_agent(in, a);
  }
  ret_acc_.assign(env.num_envs(), 0.0);
  cost_acc_.assign(size_t(env.num_envs()) * 2, 0.0);
  env.reset();
  const int N = env.num_envs(), od = env.obs_dim(), sd = env.state_dim();
  for (int n = 0; n < N; ++n) {
    for (int a = 0; a < 2; ++a)
      std::copy_n(env.obs() + (size_t(n) * 2 + a) * od, od, buffer.obs_matrix(a, 0, 1).data() + size_t(n) * od);
    std::copy_n(env.state() + size_t(n) * sd, sd, buffer.state_matrix(0, 1).data() + size_t(n) * sd);
  }
}

Trainer::Footprint Trainer::bytes() const {
  Footprint f;
  f.rollout = buffer.bytes() + actions_.size() * sizeof(float);
  for (const Agent& a : agents) f.networks += a.batch_bytes();
  f.update = work_.bytes();
  return f;
}

void Trainer::collect(IterationStats& stats) {
  const int T = buffer.T, N = buffer.N, od = buffer.obs_dim, sd = buffer.state_dim, ad = buffer.act_dim;
  std::vector<float>& actions = actions_;
  actions.resize(size_t(N) * 2 * ad);
  double ret_sum = 0, cost_sum[2] = {0, 0};
  int successes = 0;
  const std::int64_t nan_before = env_.nan_actions(), faults_before = env_.physics_faults();
  const std::uint64_t first_env = std::uint64_t(comm_.rank()) * N;  // this rank's first global env
  // agent a's actions at step t: its policy's mean, a counter-based normal draw per action
  // dimension, their log-probs; each agent writes only its own columns and actions
  const auto act = [&](int a, int t) {
    Agent& ag = agents[a];
    const Eigen::MatrixXf& mean = ag.mean(buffer.obs_matrix(a, t, 1));
    const Eigen::VectorXf& s = ag.dist.std();
    Eigen::Map<Eigen::MatrixXf> action(buffer.action.data() + (size_t(a) * T + t) * N * ad, ad, N);
    for (int n = 0; n < N; ++n)
      for (int d = 0; d < ad; ++d)
        action(d, n) = mean(d, n) + s[d] * float(counter_normal(config.seed, iteration_, t, first_env + n, a, d));
    ag.dist.log_prob(mean, action, Eigen::Map<Eigen::MatrixXf>(buffer.logp.data() + (size_t(a) * T + t) * N * ad, ad, N));
    for (int n = 0; n < N; ++n)
      for (int d = 0; d < ad; ++d) actions[(size_t(n) * 2 + a) * ad + d] = action(d, n);
  };
  for (int t = 0; t < T; ++t) {
    side_by_side([&] { act(0, t); }, [&] { act(1, t); });
    env_.step(actions);
    for (int n = 0; n < N; ++n) {
      buffer.reward[size_t(t) * N + n] = env_.reward()[n];
      for (int a = 0; a < 2; ++a) buffer.cost[(size_t(a) * T + t) * N + n] = env_.cost()[n * 2 + a];
      const bool done = env_.done(n);
      buffer.mask[size_t(t + 1) * N + n] = done ? 0.0f : 1.0f;
      if (config.proper_time_limits && env_.truncated(n)) buffer.add_truncated(t, n, env_.final_state() + size_t(n) * sd);
      for (int a = 0; a < 2; ++a)
        std::copy_n(env_.obs() + (size_t(n) * 2 + a) * od, od, buffer.obs_matrix(a, t + 1, 1).data() + size_t(n) * od);
      std::copy_n(env_.state() + size_t(n) * sd, sd, buffer.state_matrix(t + 1, 1).data() + size_t(n) * sd);
      // episode bookkeeping: the team reward and each agent's cost, summed over the episode
      ret_acc_[n] += env_.reward()[n];
      for (int a = 0; a < 2; ++a) cost_acc_[n * 2 + a] += env_.cost()[n * 2 + a];
      if (done) {
        ++stats.episodes;
        successes += env_.success(n) ? 1 : 0;
        ret_sum += ret_acc_[n];
        for (int a = 0; a < 2; ++a) cost_sum[a] += cost_acc_[n * 2 + a], cost_acc_[n * 2 + a] = 0;
        ret_acc_[n] = 0;
      }
    }
  }
  // the critics' values of the states s_0 .. s_T, after the rollout: the critics do not change
  // during a rollout, and one batch of the T N states s_0 .. s_{T-1} runs at the GEMM's rate on
  // every core, where T batches of N do not. The batches are the update's T N and the
  // rollout's N (s_T, then the final states of the episodes cut by their time limit, N at a
  // time), the two sizes whose buffers the networks keep (Mlp::use_buffers_for).
  const size_t tn = size_t(T) * N;
  const auto critic_values = [&](int a, bool cost) {
    auto values = [&](const Agent::ConstRef& states, float* out, int count) {
      const Eigen::MatrixXf& v = cost ? agents[a].value_c(states) : agents[a].value_r(states);
      std::copy_n(v.data(), count, out);
    };
    const auto value_at = [&](int t) { return cost ? buffer.value_c_at(a, t) : buffer.value_r_at(a, t); };
    values(buffer.state_matrix(0, T), value_at(0), T * N);
    values(buffer.state_matrix(T, 1), value_at(T), N);
    // the bootstraps: the truncated states' storage holds T N columns, so every block of N
    // lies inside it; the values of the columns past the last truncated state are not read
    float* bootstrap = (cost ? buffer.truncated_value_c : buffer.truncated_value_r).data() + a * tn;
    for (int k = 0; k < buffer.ntruncated; k += N)
      values(buffer.truncated_state_matrix(k, N), bootstrap + k, std::min(N, buffer.ntruncated - k));
  };
  for (int a = 0; a < 2; ++a) side_by_side([&] { critic_values(a, false); }, [&] { critic_values(a, true); });
  for (int a = 0; a < 2; ++a) {
    double sum = 0;
    for (size_t i = 0; i < size_t(T) * N; ++i) sum += buffer.cost[size_t(a) * T * N + i];
    stats.rollout_cost[a] = sum / (double(T) * N);
  }
  stats.nan_actions = long(env_.nan_actions() - nan_before);
  stats.physics_faults = long(env_.physics_faults() - faults_before);
  if (comm_.size() > 1) {  // counts and sums over every rank's envs
    double s[] = {double(stats.episodes), double(successes), ret_sum, cost_sum[0], cost_sum[1],
                  stats.rollout_cost[0], stats.rollout_cost[1], double(stats.nan_actions), double(stats.physics_faults)};
    comm_.sum(s, std::size(s));
    stats.episodes = int(s[0]), successes = int(s[1]), ret_sum = s[2], cost_sum[0] = s[3], cost_sum[1] = s[4];
    for (int a = 0; a < 2; ++a) stats.rollout_cost[a] = s[5 + a] / comm_.size();
    stats.nan_actions = long(s[7]), stats.physics_faults = long(s[8]);
  }
  if (stats.episodes > 0) {
    stats.success_rate = double(successes) / stats.episodes;
    stats.ep_ret = ret_sum / stats.episodes;
    for (int a = 0; a < 2; ++a) stats.ep_cost[a] = cost_sum[a] / stats.episodes;
  }
  stats.env_steps = long(T) * N * comm_.size();
}

void Trainer::reduce_stats(IterationStats& stats) const {
  // each rank's losses, KL and clip fraction are means over its batch of the same size; the
  // entropy and gradient norms are computed from reduced quantities and agree already
  if (comm_.size() == 1) return;
  double s[10];
  for (int a = 0; a < 2; ++a) {
    const AgentStats& g = stats.agent[a];
    const double v[] = {g.policy_loss, g.value_loss, g.cost_value_loss, g.kl, g.clip_fraction};
    std::copy(std::begin(v), std::end(v), s + 5 * a);
  }
  comm_.average(s, 10);
  for (int a = 0; a < 2; ++a) {
    AgentStats& g = stats.agent[a];
    g.policy_loss = s[5 * a], g.value_loss = s[5 * a + 1], g.cost_value_loss = s[5 * a + 2];
    g.kl = s[5 * a + 3], g.clip_fraction = s[5 * a + 4];
  }
}

void Trainer::check_ranks_agree() {
  if (comm_.size() == 1) return;
  ArchiveWriter mine;
  for (Agent& a : agents) save_agent(mine, a);
  std::vector<std::uint8_t> reference = mine.bytes;
  comm_.broadcast(reference, 0);
  std::vector<double> differs(size_t(comm_.size()), 0.0);
  differs[size_t(comm_.rank())] = reference != mine.bytes ? 1.0 : 0.0;
  comm_.sum(differs.data(), differs.size());
  std::string ranks;
  for (size_t r = 0; r < differs.size(); ++r)
    if (differs[r] != 0) ranks += (ranks.empty() ? "" : ", ") + std::to_string(r);
  if (!ranks.empty())
    throw std::runtime_error("after iteration " + std::to_string(iteration_) + " the learner state of rank(s) " + ranks +
                             " differs from rank 0's: the ranks no longer take the same steps");
}

void Trainer::save_learner(ArchiveWriter& out) {
  for (Agent& a : agents) save_agent(out, a);
  out.value<std::int64_t>(iteration_);
  out.raw(last_ep_cost, sizeof(last_ep_cost));
  out.vector(ret_acc_);
  out.vector(cost_acc_);
  // the first slot of the buffer: observations, state, mask, and the critics' values there
  const int N = buffer.N;
  for (int a = 0; a < 2; ++a) {
    out.array(buffer.obs_matrix(a, 0, 1).data(), size_t(N) * buffer.obs_dim);
    out.array(buffer.value_r_at(a, 0), size_t(N));
    out.array(buffer.value_c_at(a, 0), size_t(N));
  }
  out.array(buffer.state_matrix(0, 1).data(), size_t(N) * buffer.state_dim);
  out.array(buffer.mask.data(), size_t(N));
}

void Trainer::load_learner(ArchiveReader& in) {
  for (Agent& a : agents) load_agent(in, a);
  iteration_ = in.value<std::int64_t>("iteration");
  in.raw(last_ep_cost, sizeof(last_ep_cost), "last episode cost");
  in.vector(ret_acc_, "episode returns (another number of envs?)");
  in.vector(cost_acc_, "episode costs");
  const int N = buffer.N;
  for (int a = 0; a < 2; ++a) {
    in.array(buffer.obs_matrix(a, 0, 1).data(), size_t(N) * buffer.obs_dim, "rollout observations");
    in.array(buffer.value_r_at(a, 0), size_t(N), "rollout values");
    in.array(buffer.value_c_at(a, 0), size_t(N), "rollout cost values");
  }
  in.array(buffer.state_matrix(0, 1).data(), size_t(N) * buffer.state_dim, "rollout state");
  in.array(buffer.mask.data(), size_t(N), "rollout mask");
}

IterationStats Trainer::iterate() {
  IterationStats stats;
  stats.iteration = iteration_;
  const auto t0 = std::chrono::steady_clock::now();
  collect(stats);
  const auto t1 = std::chrono::steady_clock::now();
  for (int a = 0; a < 2; ++a)
    buffer.compute_returns(a, agents[a].norm_r, agents[a].norm_c, config.gamma, config.gae_lambda);
  const bool has_lambda = config.algorithm == Algorithm::kMappoL || config.algorithm == Algorithm::kMacpao;
  if (has_lambda && stats.episodes > 0)
    for (int a = 0; a < 2; ++a) lagrange_iteration_step(agents[a], config, stats.ep_cost[a]);
  UpdateContext ctx{config, agents, buffer, last_ep_cost, iteration_, stats, comm_, work_};
  kUpdates[static_cast<size_t>(config.algorithm)](ctx);
  reduce_stats(stats);
  if (stats.episodes > 0)
    for (int a = 0; a < 2; ++a) last_ep_cost[a] = stats.ep_cost[a];
  for (int a = 0; a < 2; ++a) stats.lambda[a] = agents[a].lambda;
  check_finite_after_update(stats, agents);
  buffer.after_update();
  stats.rollout_seconds = std::chrono::duration<double>(t1 - t0).count();
  stats.update_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  ++iteration_;
  return stats;
}

}  // namespace safehands::rl
