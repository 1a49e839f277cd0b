#include "rl/agent.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "rl/surrogate.hpp"

namespace safehands::rl {

namespace {
Mlp<float> build(int in, int out, const NetworkConfig& c, float head_gain, std::mt19937_64& rng) {
  Mlp<float> net = Mlp<float>::make(in, c.hidden, c.blocks, out, Activation::kElu, c.feature_norm, head_gain, rng);
  net.gemm_backend = c.gemm;
  return net;
}
// The actor's tensors (or their gradients) as its Adam sees them: the MLP's, then the std
// parameters' (or their gradient).
std::vector<Eigen::Map<Eigen::VectorXf>> views_with(std::vector<Eigen::Map<Eigen::VectorXf>> views,
                                                    Eigen::VectorXf& last) {
  views.emplace_back(last.data(), last.size());
  return views;
}
}  // namespace

Agent::Agent(int obs_dim, int state_dim, int act_dim, const NetworkConfig& c, std::uint64_t seed)
    : config(c),
      actor([&] {
        std::mt19937_64 rng(seed * 3 + 0);
        return build(obs_dim, act_dim, c, 0.01f, rng);  // actor_gain 0.01
      }()),
      critic_r([&] {
        std::mt19937_64 rng(seed * 3 + 1);
        return build(state_dim, 1, c, 0.0f, rng);  // critics start at 0
      }()),
      critic_c([&] {
        std::mt19937_64 rng(seed * 3 + 2);
        return build(state_dim, 1, c, 0.0f, rng);
      }()),
      dist(act_dim),
      actor_opt(views_with(actor.parameters(), dist.p), c.actor_lr, c.adam_eps),
      critic_r_opt(critic_r.parameters(), c.critic_lr, c.adam_eps),
      critic_c_opt(critic_c.parameters(), c.critic_lr, c.adam_eps) {}

std::vector<Eigen::Map<Eigen::VectorXf>>& Agent::actor_params() {
  log_prob_pass_ = -1;
  auto& p = actor_param_views_.views;
  if (p.empty()) p = views_with(actor.parameters(), dist.p);
  return p;
}
std::vector<Eigen::Map<Eigen::VectorXf>>& Agent::actor_grads() {
  auto& g = actor_grad_views_.views;
  if (g.empty()) g = views_with(actor.gradients(), dist.gp);
  return g;
}

const Eigen::MatrixXf& Agent::forward_in_passes(Mlp<float>& net, const ConstRef& x, Mat& out) {
  if (x.cols() <= config.max_batch) return net.forward(x);
  out.resize(net.out_dim(), x.cols());
  for_passes(x.cols(), [&](Eigen::Index first, Eigen::Index count) {
    out.middleCols(first, count) = net.forward(x.middleCols(first, count));
  });
  return out;
}

const Eigen::MatrixXf& Agent::mean(const ConstRef& obs) {
  const Mat& mu = forward_in_passes(actor, obs, mean_);
  mean_pass_ = {obs.data(), obs.cols(), actor.passes()};
  return mu;
}

float Agent::critic_step(bool cost, const ConstRef& state, const float* v_old, const float* ret, int n) {
  Mlp<float>& net = cost ? critic_c : critic_r;
  ValueNormalizer& norm = cost ? norm_c : norm_r;
  Adam<float>& opt = cost ? critic_c_opt : critic_r_opt;
  std::vector<float>& target = critic_target_[cost];
  Mat& grad = critic_grad_[cost];
  norm.update(ret, n, *comm);
  target.resize(size_t(n));
  for (int i = 0; i < n; ++i) target[i] = static_cast<float>(norm.normalize(ret[i]));
  net.zero_grad();
  // each pass's mean loss and gradient, weighted by its share of the batch (one pass: share 1)
  float loss = 0;
  for_passes(n, [&](Eigen::Index first, Eigen::Index count) {
    const Mat& v = net.forward(state.middleCols(first, count));
    grad.resize(1, count);
    const float share = float(count) / float(n);
    loss += share * clipped_value_loss(v.data(), v_old + first, target.data() + first, int(count), config.value_clip,
                                       config.huber_delta, config.reference_huber, grad.data());
    grad *= share;
    net.backward(grad);
  });
  comm->average(net.gradients());
  clip_grad_norm<float>(net.gradients(), config.max_grad_norm);
  opt.step(net.parameters(), net.gradients());
  return loss;
}

const Eigen::MatrixXf& Agent::log_prob(const ConstRef& obs, const ConstRef& actions) {
  logp_.resize(actions.rows(), actions.cols());
  for_passes(obs.cols(), [&](Eigen::Index first, Eigen::Index count) {
    dist.log_prob(actor.forward(obs.middleCols(first, count)), actions.middleCols(first, count),
                  logp_.middleCols(first, count));
  });
  log_prob_pass_ = actor.passes();
  return logp_;
}

// Gradient of sum_i scale * w_i * log_ratio_i into the actor's and the std's gradient buffers:
// through the forward pass of the last log_prob() when it was one pass, else through the
// batch passed again, a pass at a time (the parameters have not changed since).
void Agent::accumulate_log_ratio_gradient(const ConstRef& obs, const ConstRef& actions, const float* weight,
                                          float scale) {
  if (log_prob_pass_ != actor.passes())
    throw std::logic_error("Agent: a policy step or gradient needs the log_prob() of its batch just before it "
                           "(the actor has run another pass or changed since)");
  const Eigen::Index n = actions.cols();
  if (logp_.cols() != n || obs.cols() != n)
    throw std::logic_error("Agent: observations and actions are not the batch of the last log_prob()");
  actor.zero_grad();
  dist.gp.setZero();
  // d log_ratio_i / d logp(d, i) = 1 for every action dimension d
  log_prob_weight_.resize(dist.p.size(), n);
  for (Eigen::Index i = 0; i < n; ++i) log_prob_weight_.col(i).setConstant(scale * weight[i]);
  if (n <= config.max_batch) {
    dist.backward_log_prob(actor.layers.back().output, actions, log_prob_weight_, dmean_);
    actor.backward(dmean_);
    return;
  }
  for_passes(n, [&](Eigen::Index first, Eigen::Index count) {
    const Mat& mu = actor.forward(obs.middleCols(first, count));
    dist.backward_log_prob(mu, actions.middleCols(first, count), log_prob_weight_.middleCols(first, count), dmean_);
    actor.backward(dmean_);
  });
  log_prob_pass_ = actor.passes();  // the passes were of the same parameters: a next gradient may follow
}

float Agent::policy_step(const ConstRef& obs, const ConstRef& actions, const float* weight, float entropy_coef) {
  accumulate_log_ratio_gradient(obs, actions, weight, -1.0f);  // loss = -sum_i w_i log_ratio_i
  if (entropy_coef != 0) dist.backward_entropy(-entropy_coef);
  comm->average(actor_grads());
  const float norm = clip_grad_norm<float>(actor_grads(), config.max_grad_norm);
  actor_opt.step(actor_params(), actor_grads());
  return norm;
}

void Agent::policy_gradient(const ConstRef& obs, const ConstRef& actions, const float* weight, PolicyVector<float>& g) {
  accumulate_log_ratio_gradient(obs, actions, weight, 1.0f);
  comm->average(actor_grads());
  g.assign(actor.gradients(), dist.gp);
}

size_t Agent::batch_bytes() const {
  size_t floats = size_t(logp_.size() + log_prob_weight_.size() + dmean_.size() + mean_.size());
  for (int k = 0; k < 2; ++k)
    floats += size_t(value_[k].size() + critic_grad_[k].size()) + critic_target_[k].size();
  return actor.batch_bytes() + critic_r.batch_bytes() + critic_c.batch_bytes() + floats * sizeof(float);
}

void Agent::policy_parameters(PolicyVector<float>& theta) { theta.assign(actor.parameters(), dist.p); }

void Agent::set_policy_parameters(const PolicyVector<float>& theta) {
  log_prob_pass_ = -1;
  auto& params = actor.parameters();
  for (size_t k = 0; k < params.size(); ++k) params[k] = theta.net[k];
  dist.p = theta.p;
}

namespace {
void save_views(ArchiveWriter& out, const std::vector<Eigen::Map<Eigen::VectorXf>>& views) {
  out.value<std::uint64_t>(views.size());
  for (const auto& v : views) out.array(v.data(), size_t(v.size()));
}

void load_views(ArchiveReader& in, std::vector<Eigen::Map<Eigen::VectorXf>> views, const std::string& name) {
  const auto count = in.value<std::uint64_t>(name.c_str());
  if (count != views.size())
    in.fail(name + ": stored " + std::to_string(count) + " tensors, this network has " + std::to_string(views.size()) +
            " (another network config?)");
  for (auto& v : views) {
    const size_t expected = size_t(v.size());
    const auto stored = in.value<std::uint64_t>(name.c_str());
    if (stored != expected)
      in.fail(name + ": stored a tensor of " + std::to_string(stored) + " values, this network's has " +
              std::to_string(expected) + " (another network config or task?)");
    in.raw(v.data(), expected * sizeof(float), name.c_str());
  }
}

std::vector<Eigen::Map<Eigen::VectorXf>> views_of(std::vector<Eigen::VectorXf>& vs) {
  std::vector<Eigen::Map<Eigen::VectorXf>> out;
  for (auto& v : vs) out.emplace_back(v.data(), v.size());
  return out;
}

void save_adam(ArchiveWriter& out, Adam<float>& opt) {
  out.value<std::int64_t>(opt.t);
  save_views(out, views_of(opt.m));
  save_views(out, views_of(opt.v));
}

void load_adam(ArchiveReader& in, Adam<float>& opt, const std::string& name) {
  opt.t = in.value<std::int64_t>(name.c_str());
  load_views(in, views_of(opt.m), name + " first moments");
  load_views(in, views_of(opt.v), name + " second moments");
}

void save_normalizer(ArchiveWriter& out, const ValueNormalizer& n) {
  for (double x : {n.m1, n.m2, n.debias}) out.value(x);
}

void load_normalizer(ArchiveReader& in, ValueNormalizer& n) {
  for (double* x : {&n.m1, &n.m2, &n.debias}) *x = in.value<double>("value normaliser");
}
}  // namespace

void save_agent(ArchiveWriter& out, Agent& a) {
  save_views(out, a.actor_params());
  save_views(out, a.critic_r.parameters());
  save_views(out, a.critic_c.parameters());
  save_adam(out, a.actor_opt);
  save_adam(out, a.critic_r_opt);
  save_adam(out, a.critic_c_opt);
  save_normalizer(out, a.norm_r);
  save_normalizer(out, a.norm_c);
  out.value(a.lambda);
  const LagrangeMemory& m = a.lambda_memory;
  out.value(m.adam_m);
  out.value(m.adam_v);
  out.value<std::int64_t>(m.adam_t);
  out.value(m.pid_integral);
  out.value(m.pid_error_ema);
  out.value(m.pid_cost_ema);
  out.value<std::int64_t>(m.pid_updates);
  out.value<std::int64_t>(std::int64_t(m.pid_cost_history.size()));
  for (double v : m.pid_cost_history) out.value(v);
}

void load_agent(ArchiveReader& in, Agent& a) {
  load_views(in, a.actor_params(), "actor");
  load_views(in, a.critic_r.parameters(), "reward critic");
  load_views(in, a.critic_c.parameters(), "cost critic");
  load_adam(in, a.actor_opt, "actor optimizer");
  load_adam(in, a.critic_r_opt, "reward critic optimizer");
  load_adam(in, a.critic_c_opt, "cost critic optimizer");
  load_normalizer(in, a.norm_r);
  load_normalizer(in, a.norm_c);
  a.lambda = in.value<double>("lambda");
  LagrangeMemory& m = a.lambda_memory;
  m.adam_m = in.value<double>("lambda Adam moment");
  m.adam_v = in.value<double>("lambda Adam moment");
  m.adam_t = in.value<std::int64_t>("lambda Adam step count");
  m.pid_integral = in.value<double>("lambda PID integral");
  m.pid_error_ema = in.value<double>("lambda PID error average");
  m.pid_cost_ema = in.value<double>("lambda PID cost average");
  m.pid_updates = in.value<std::int64_t>("lambda PID update count");
  const auto held = in.value<std::int64_t>("lambda PID history length");
  if (held < 0 || held > kMaxPidDelay)
    throw std::runtime_error("lambda PID history length " + std::to_string(held) + " is outside 0.." +
                             std::to_string(kMaxPidDelay));
  m.pid_cost_history.resize(size_t(held));
  for (double& v : m.pid_cost_history) v = in.value<double>("lambda PID history");
}

}  // namespace safehands::rl
