// The learner's speed. In one run, side by side, for both GEMM backends (rl/gemm.hpp):
//   BM_GemmPeak/backend   the backend's float GEMM rate on a large square product: its peak
//   BM_GemmCall/head/backend   one small product: a call's own cost (1 x 1 x 1) and a rollout
//                       step's actor head
//   BM_MlpPass/hidden/backend   forward + backward of the actor and critic shapes of Hand Over
//                       (obs 211, state 398, act 20) over a rollout batch, GFLOP/s and the
//                       fraction of that backend's peak
//   BM_Update/algo/hidden/backend  one full update of both agents on a filled rollout buffer
//                       (T 8 x N 256), samples per second per agent
//   BM_HandOverIteration/threads/backend/envs   one training iteration (rollout of 256 or 8192
//                       Hand Over envs + MACPAO update, default network): the learner's share of
//                       the wall time, and the bytes per env of the env and the learner by part
// The reference network is 3 x 512, the CPU default 3 x 128.
//   learner_bench --benchmark_format=json
#include <benchmark/benchmark.h>

#include <sys/resource.h>

#include <chrono>
#include <map>
#include <random>

#include "engine/parallel.hpp"
#include "rl/trainer.hpp"
#include "rl/task_env.hpp"

namespace safehands {
namespace {

constexpr int kObs = 211, kState = 398, kAct = 20, kRollout = 8, kEnvs = 256;

// the "gemm" argument: 0 oneDNN float, 1 Eigen, 2 oneDNN with bfloat16 operands
rl::GemmBackend backend_of(int64_t arg) {
  return arg == 0 ? rl::GemmBackend::kOneDnn : arg == 1 ? rl::GemmBackend::kEigen : rl::GemmBackend::kOneDnnBf16;
}

// A 1024^3 float GEMM on a backend at the current thread count (the engine's), measured once
// per backend and count.
double peak_gflops(rl::GemmBackend backend) {
  static std::map<std::pair<int, int>, double> peak;
  const auto key = std::make_pair(int(backend), engine_threads());
  if (auto it = peak.find(key); it != peak.end()) return it->second;
  const int n = 1024;
  Eigen::MatrixXf a = Eigen::MatrixXf::Random(n, n), b = Eigen::MatrixXf::Random(n, n), c(n, n);
  auto product = [&] { rl::gemm(backend, {a.data(), n, n}, {b.data(), n, n}, c.data(), false); };
  product();  // warm up
  int reps = 0;
  const auto t0 = std::chrono::steady_clock::now();
  double s = 0;
  while (s < 1.0) {
    product();
    ++reps;
    s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  benchmark::DoNotOptimize(c.data());
  return peak[key] = 2.0 * n * n * n * reps / s * 1e-9;
}

void BM_GemmPeak(benchmark::State& state) {
  const rl::GemmBackend backend = backend_of(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(peak_gflops(backend));
  state.counters["gflops"] = peak_gflops(backend);
}
BENCHMARK(BM_GemmPeak)->ArgName("gemm")->Arg(0)->Arg(1)->Arg(2)->Iterations(1)->Unit(benchmark::kMillisecond);

// One small product, as a rollout step runs them: the actor's head on the envs' batch
// ([20 x 128] [128 x 256]) and a 1 x 1 x 1 product, which is the call's cost and nothing else.
void BM_GemmCall(benchmark::State& state) {
  const rl::GemmBackend backend = backend_of(state.range(1));
  const bool tiny = state.range(0) == 0;
  const int m = tiny ? 1 : kAct, k = tiny ? 1 : 128, n = tiny ? 1 : kEnvs;
  const Eigen::MatrixXf a = Eigen::MatrixXf::Random(m, k), b = Eigen::MatrixXf::Random(k, n);
  const Eigen::VectorXf bias = Eigen::VectorXf::Random(m);
  Eigen::MatrixXf c(m, n);
  for (auto _ : state) {
    rl::gemm(backend, {a.data(), m, k}, {b.data(), k, n}, c.data(), false, bias.data());
    benchmark::DoNotOptimize(c.data());
  }
  state.counters["gflops"] = benchmark::Counter(2.0 * m * k * n * double(state.iterations()) * 1e-9,
                                                benchmark::Counter::kIsRate);
}
BENCHMARK(BM_GemmCall)->ArgNames({"head", "gemm"})->ArgsProduct({{0, 1}, {0, 1, 2}})->Unit(benchmark::kMicrosecond);

long linear_macs(const rl::Mlp<float>& net) {
  long macs = 0;
  for (const auto& l : net.layers)
    if (l.kind == rl::Mlp<float>::Layer::kLinear) macs += long(l.W.rows()) * l.W.cols();
  return macs;
}

// Flops of one forward and one parameter-only backward over `batch` samples, as Mlp runs them:
// 2 per multiply-add forward, twice that backward (weight and input gradients), except the
// first Linear's input gradient, which backward() never forms (the network's input gradient,
// or behind an input LayerNorm one it folds into the weight-gradient product).
double pass_flops(const rl::Mlp<float>& net, int batch) {
  long first = 0;
  for (const auto& l : net.layers)
    if (l.kind == rl::Mlp<float>::Layer::kLinear) {
      first = long(l.W.rows()) * l.W.cols();
      break;
    }
  return 2.0 * batch * double(3 * linear_macs(net) - first);
}

void BM_MlpPass(benchmark::State& state) {
  const int hidden = int(state.range(0)), batch = kRollout * kEnvs;
  const rl::GemmBackend backend = backend_of(state.range(1));
  rl::NetworkConfig nc;
  nc.hidden = hidden;
  std::mt19937_64 rng(1);
  auto actor = rl::Mlp<float>::make(kObs, hidden, nc.blocks, kAct, rl::Activation::kElu, true, 0.01f, rng);
  auto critic = rl::Mlp<float>::make(kState, hidden, nc.blocks, 1, rl::Activation::kElu, true, 1.0f, rng);
  actor.gemm_backend = critic.gemm_backend = backend;
  const Eigen::MatrixXf obs = Eigen::MatrixXf::Random(kObs, batch), st = Eigen::MatrixXf::Random(kState, batch);
  const Eigen::MatrixXf dy_a = Eigen::MatrixXf::Random(kAct, batch), dy_c = Eigen::MatrixXf::Random(1, batch);
  actor.forward(obs);  // the first pass sizes the cached buffers
  actor.backward(dy_a);
  critic.forward(st);
  critic.backward(dy_c);
  for (auto _ : state) {
    actor.forward(obs);
    actor.backward(dy_a);
    critic.forward(st);
    critic.backward(dy_c);
    benchmark::DoNotOptimize(critic.gradients().front().data());
  }
  const double flops = (pass_flops(actor, batch) + pass_flops(critic, batch)) * double(state.iterations());
  state.counters["gflops"] = benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsRate);
  state.counters["fraction_of_peak"] =
      benchmark::Counter(flops * 1e-9 / peak_gflops(backend), benchmark::Counter::kIsRate);
  state.counters["samples_per_s"] = benchmark::Counter(double(batch) * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_MlpPass)->ArgNames({"hidden", "gemm"})->ArgsProduct({{128, 512}, {0, 1, 2}})->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// An env that only has the Hand Over sizes, for filling the buffer without physics.
class SizedEnv : public rl::MultiAgentEnv {
 public:
  SizedEnv() : obs_(size_t(kEnvs) * 2 * kObs), state_(size_t(kEnvs) * kState), reward_(kEnvs), cost_(2 * kEnvs) {}
  int num_envs() const override { return kEnvs; }
  int obs_dim() const override { return kObs; }
  int state_dim() const override { return kState; }
  int act_dim() const override { return kAct; }
  void reset() override { step({}); }
  void step(std::span<const float>) override {
    std::uniform_real_distribution<float> u(-1, 1);
    for (float& x : obs_) x = u(rng_);
    for (float& x : state_) x = u(rng_);
    for (float& x : reward_) x = u(rng_);
    for (float& x : cost_) x = u(rng_) > 0.5f ? 1.0f : 0.0f;
    ++t_;
  }
  const float* obs() const override { return obs_.data(); }
  const float* state() const override { return state_.data(); }
  const float* reward() const override { return reward_.data(); }
  const float* cost() const override { return cost_.data(); }
  bool done(int env) const override { return (t_ + env) % 75 == 0; }
  std::vector<std::uint8_t> snapshot() const override { return {}; }
  void restore(std::span<const std::uint8_t>) override {}

 private:
  std::mt19937 rng_{3};
  std::vector<float> obs_, state_, reward_, cost_;
  long t_ = 0;
};

void BM_Update(benchmark::State& state, const char* algorithm) {
  SizedEnv env;
  rl::TrainConfig c;
  c.algorithm = rl::algorithm_from_name(algorithm);
  c.network.hidden = int(state.range(0));
  c.network.gemm = backend_of(state.range(1));
  rl::Trainer trainer(env, c);
  trainer.iterate();  // the first update sizes every buffer
  double update_seconds = 0;
  for (auto _ : state) update_seconds += trainer.iterate().update_seconds;
  const double samples = double(kRollout) * kEnvs * double(state.iterations());
  // each agent's update is half of the update time
  state.counters["samples_per_s_per_agent"] = samples / (update_seconds / 2);
  state.counters["update_ms"] = 1e3 * update_seconds / double(state.iterations());
}
BENCHMARK_CAPTURE(BM_Update, macpao, "macpao")->ArgNames({"hidden", "gemm"})->ArgsProduct({{128, 512}, {0, 1, 2}})
    ->MinTime(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Update, happo, "happo")->Args({128, 0})->MinTime(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Update, mappo_l, "mappo_l")->Args({128, 0})->MinTime(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Update, macpo, "macpo")->Args({128, 0})->MinTime(2)->UseRealTime()->Unit(benchmark::kMillisecond);

// The process's peak resident size so far, bytes.
double peak_resident_bytes() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return 1024.0 * double(usage.ru_maxrss);  // Linux reports kB
}

void BM_HandOverIteration(benchmark::State& state) {
  const int threads = int(state.range(0)), envs = int(state.range(2));
  const rl::GemmBackend backend = backend_of(state.range(1));
  const int saved = engine_threads();
  set_engine_threads(threads);
  EnvConfig ec;
  ec.num_envs = envs;
  auto env = make_env(Task::kHandOver, ec);
  TaskEnv adapter(*env);
  rl::TrainConfig c;
  c.network.gemm = backend;
  rl::Trainer trainer(adapter, c);
  trainer.iterate();  // the first iteration sizes every buffer
  double rollout = 0, update = 0;
  for (auto _ : state) {
    const rl::IterationStats s = trainer.iterate();
    rollout += s.rollout_seconds;
    update += s.update_seconds;
  }
  // The learner's GEMM work per iteration (MACPAO, rl/macpao.cpp): per agent and epoch a
  // forward and backward of the actor and both critics, then one actor forward to end its turn;
  // on a batch of several passes (network.max_batch) the actor's step passes the batch again.
  const rl::Agent& agent = trainer.agents[0];
  const int batch = kRollout * envs;
  const double actor_forward = 2.0 * batch * double(linear_macs(agent.actor));
  const double repeated = batch > c.network.max_batch ? c.ppo_epochs * actor_forward : 0;
  const double learner_flops = double(trainer.agents.size()) *
      (c.ppo_epochs * (pass_flops(agent.actor, batch) + pass_flops(agent.critic_r, batch) +
                       pass_flops(agent.critic_c, batch)) + actor_forward + repeated);
  const double n = double(state.iterations());
  const double peak = peak_gflops(backend) * 1e9;  // on `threads` threads, like the iteration
  set_engine_threads(saved);
  state.counters["rollout_ms"] = 1e3 * rollout / n;
  state.counters["update_ms"] = 1e3 * update / n;
  state.counters["learner_share"] = update / (rollout + update);
  state.counters["learner_fraction_of_peak"] = learner_flops * n / update / peak;
  // the share the learner would still take if every one of its flops ran at the backend's peak
  state.counters["learner_share_at_peak"] = learner_flops * n / peak / (learner_flops * n / peak + rollout);
  state.counters["env_steps_per_s"] = double(kRollout) * envs * double(state.iterations()) / (rollout + update);
  state.counters["threads"] = threads;
  state.counters["envs"] = envs;
  // what grows with the env count, per env, by part; and the process's peak resident size
  const VecEnv::Footprint e = env->bytes_per_env();
  const rl::Trainer::Footprint l = trainer.bytes();
  state.counters["env_kb_per_env"] = double(e.physics + e.contacts + e.buffers) / 1024;
  state.counters["rollout_kb_per_env"] = double(l.rollout) / envs / 1024;
  state.counters["network_kb_per_env"] = double(l.networks) / envs / 1024;
  state.counters["update_kb_per_env"] = double(l.update) / envs / 1024;
  state.counters["peak_resident_mb"] = peak_resident_bytes() / 1048576;
}
BENCHMARK(BM_HandOverIteration)->ArgNames({"threads", "gemm", "envs"})->ArgsProduct({{1, 2}, {0, 1, 2}, {kEnvs}})
    ->MinTime(3)->UseRealTime()->Unit(benchmark::kMillisecond);
// thousands of envs: the update's batch (65,536 samples) in passes of network.max_batch
BENCHMARK(BM_HandOverIteration)->ArgNames({"threads", "gemm", "envs"})->Args({2, 0, 8192})->MinTime(3)
    ->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace safehands

BENCHMARK_MAIN();
