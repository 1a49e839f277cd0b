// The learner's speed. In one run, side by side:
//   BM_EigenPeak        Eigen's float GEMM rate on a large square product: the peak we compare to
//   BM_MlpPass/hidden   forward + backward of the actor and critic shapes of Hand Over (obs 211,
//                       state 398, act 20) over a rollout batch, GEMM GFLOP/s and fraction of peak
//   BM_Update/algo/hidden  one full update of both agents on a filled rollout buffer (T 8 x N 256),
//                       samples per second per agent
//   BM_HandOverIteration   one training iteration (rollout of 256 Hand Over envs + MACPAO update,
//                       default network): the learner's share of the wall time
// The reference network is 3 x 512, the CPU default 3 x 128.
//   learner_bench --benchmark_format=json
#include <benchmark/benchmark.h>

#include <chrono>
#include <random>

#include "engine/parallel.hpp"
#include "rl/trainer.hpp"
#include "tasks/learner_env.hpp"

namespace safehands {
namespace {

constexpr int kObs = 211, kState = 398, kAct = 20, kRollout = 8, kEnvs = 256;

double eigen_peak_gflops() {
  static const double peak = [] {
    const int n = 1024;
    Eigen::MatrixXf a = Eigen::MatrixXf::Random(n, n), b = Eigen::MatrixXf::Random(n, n), c(n, n);
    c.noalias() = a * b;  // warm up
    int reps = 0;
    const auto t0 = std::chrono::steady_clock::now();
    double s = 0;
    while (s < 1.0) {
      c.noalias() = a * b;
      ++reps;
      s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    benchmark::DoNotOptimize(c.data());
    return 2.0 * n * n * n * reps / s * 1e-9;
  }();
  return peak;
}

void BM_EigenPeak(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(eigen_peak_gflops());
  state.counters["gflops"] = eigen_peak_gflops();
}
BENCHMARK(BM_EigenPeak)->Iterations(1)->Unit(benchmark::kMillisecond);

long linear_macs(const rl::Mlp<float>& net) {
  long macs = 0;
  for (const auto& l : net.layers)
    if (l.kind == rl::Mlp<float>::Layer::kLinear) macs += long(l.W.rows()) * l.W.cols();
  return macs;
}

void BM_MlpPass(benchmark::State& state) {
  const int hidden = int(state.range(0)), batch = kRollout * kEnvs;
  rl::NetworkConfig nc;
  nc.hidden = hidden;
  std::mt19937_64 rng(1);
  auto actor = rl::Mlp<float>::make(kObs, hidden, nc.blocks, kAct, rl::Activation::kElu, true, 0.01f, rng);
  auto critic = rl::Mlp<float>::make(kState, hidden, nc.blocks, 1, rl::Activation::kElu, true, 1.0f, rng);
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
  // forward 2 flops per multiply-add, backward twice that (input and weight gradients)
  const double flops = 6.0 * batch * double(linear_macs(actor) + linear_macs(critic)) * double(state.iterations());
  state.counters["gflops"] = benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsRate);
  state.counters["fraction_of_peak"] =
      benchmark::Counter(flops * 1e-9 / eigen_peak_gflops(), benchmark::Counter::kIsRate);
  state.counters["samples_per_s"] = benchmark::Counter(double(batch) * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_MlpPass)->Arg(128)->Arg(512)->UseRealTime()->Unit(benchmark::kMillisecond);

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
  c.algorithm = algorithm;
  c.network.hidden = int(state.range(0));
  rl::Trainer trainer(env, c);
  trainer.iterate();  // the first update sizes every buffer
  double update_seconds = 0;
  for (auto _ : state) update_seconds += trainer.iterate().update_seconds;
  const double samples = double(kRollout) * kEnvs * double(state.iterations());
  // each agent's update is half of the update time
  state.counters["samples_per_s_per_agent"] = samples / (update_seconds / 2);
  state.counters["update_ms"] = 1e3 * update_seconds / double(state.iterations());
}
BENCHMARK_CAPTURE(BM_Update, macpao, "macpao")->Arg(128)->Arg(512)->MinTime(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Update, happo, "happo")->Arg(128)->MinTime(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Update, mappo_l, "mappo_l")->Arg(128)->MinTime(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Update, macpo, "macpo")->Arg(128)->MinTime(2)->UseRealTime()->Unit(benchmark::kMillisecond);

void BM_HandOverIteration(benchmark::State& state) {
  const int threads = int(state.range(0));
  const int saved = engine_threads();
  set_engine_threads(threads);
  EnvConfig ec;
  ec.num_envs = kEnvs;
  auto env = make_env(Task::kHandOver, ec);
  LearnerEnv adapter(*env);
  rl::TrainConfig c;
  rl::Trainer trainer(adapter, c);
  trainer.iterate();  // the first iteration sizes every buffer
  double rollout = 0, update = 0;
  for (auto _ : state) {
    const rl::IterationStats s = trainer.iterate();
    rollout += s.rollout_seconds;
    update += s.update_seconds;
  }
  set_engine_threads(saved);
  state.counters["learner_share"] = update / (rollout + update);
  state.counters["env_steps_per_s"] = double(kRollout) * kEnvs * double(state.iterations()) / (rollout + update);
  state.counters["threads"] = threads;
}
BENCHMARK(BM_HandOverIteration)->Arg(1)->Arg(2)->MinTime(3)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace safehands

BENCHMARK_MAIN();
