// Env-steps per second of the task environments with random actions, for env and thread counts
// given as arguments, with the share of time in physics, observations and resets; and MuJoCo
// 2.2.2 stepping the same Hand Over scene (hands and egg, contacts on, the same 2 substeps per
// control step), for ratio_vs_mujoco = ours per core / MuJoCo per core, MuJoCo timed just before
// and after each Hand Over run (bench/side_by_side.hpp).
//   env_bench --benchmark_format=json
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <random>

#include "engine/parallel.hpp"
#include "tasks/vec_env.hpp"
#ifdef SAFEHANDS_WITH_MUJOCO
#include <mujoco/mujoco.h>

#include "bench/side_by_side.hpp"
#include "robots/mujoco_model.hpp"
#endif

namespace safehands {
namespace {

#ifdef SAFEHANDS_WITH_MUJOCO
// MuJoCo control steps per second on one core over ~0.25 s: the Hand Over scene with gravity on
// for the hands (MuJoCo 2.2.2 has no per-body switch; the hands are on fixed bases and hold their
// pose), random targets each control step, loaded once per process.
double mujoco_control_steps_per_second() {
  static const bench::MujocoScene scene = [] {
    Model m = build_scene(Task::kHandOver).model;
    for (auto& g : m.body_gravity) g = 1;
    std::string error;
    mjModel* mm = load_into_mujoco(m, {.contacts = true}, error);
    if (!mm) std::fprintf(stderr, "MuJoCo could not load the exported Hand Over scene: %s\n", error.c_str());
    return bench::make_mujoco_scene(mm, [](const mjModel*, mjData*) {});
  }();
  if (!scene) return 0.0;
  static std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0, 1);
  const mjModel* mm = scene.model;
  mjData* md = scene.data;
  return bench::calls_per_second([&] {
    for (int a = 0; a < mm->nu; ++a)
      md->ctrl[a] = mm->actuator_ctrlrange[2 * a] + u(rng) * (mm->actuator_ctrlrange[2 * a + 1] - mm->actuator_ctrlrange[2 * a]);
    mj_step(mm, md);
    mj_step(mm, md);
  });
}
#endif

// One task's env-steps per second; range(0) = envs, range(1) = threads.
template <Task kTask>
void BM_Env(benchmark::State& state) {
  const int nenv = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  const int saved = engine_threads();
  set_engine_threads(threads);
  EnvConfig cfg;
  cfg.num_envs = nenv;
  auto env = make_env(kTask, cfg);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<float> a(static_cast<size_t>(nenv) * 2 * env->act_dim());
  for (int i = 0; i < 3; ++i) {
    for (float& x : a) x = u(rng);
    env->step(a);
  }
  env->times = {};
#ifdef SAFEHANDS_WITH_MUJOCO
  bench::SideBySide mujoco;
  if (kTask == Task::kHandOver) mujoco.before = mujoco_control_steps_per_second();
#endif
  double contacts = 0, rows = 0, sweeps = 0;  // per env and physics step, sampled after each step
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : state) {
    for (float& x : a) x = u(rng);
    env->step(a);
    const ContactData& c = env->contacts();
    for (int e = 0; e < nenv; ++e) {
      contacts += static_cast<double>(c.contacts(e).size());
      rows += c.stats[e].rows;
      sweeps += c.stats[e].sweeps;
    }
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
#ifdef SAFEHANDS_WITH_MUJOCO
  if (kTask == Task::kHandOver) mujoco.after = mujoco_control_steps_per_second();
#endif
  set_engine_threads(saved);
  state.SetItemsProcessed(state.iterations() * nenv);
  const double total = env->times.physics + env->times.observe + env->times.reset;
  state.counters["physics_share"] = env->times.physics / total;
  state.counters["observe_share"] = env->times.observe / total;
  state.counters["reset_share"] = env->times.reset / total;
  state.counters["threads"] = threads;
  state.counters["faults"] = static_cast<double>(env->physics_faults);
  const double samples = static_cast<double>(state.iterations()) * nenv;
  state.counters["contacts"] = contacts / samples;
  state.counters["rows"] = rows / samples;
  state.counters["sweeps"] = sweeps / samples;
#ifdef SAFEHANDS_WITH_MUJOCO
  if (kTask == Task::kHandOver) {
    const double ours_per_core = static_cast<double>(state.iterations()) * nenv / seconds / threads;
    state.counters["mujoco_steps_per_s"] = mujoco.rate();
    state.counters["ratio_vs_mujoco"] = ours_per_core / mujoco.rate();
  }
#else
  (void)seconds;
#endif
}
// the reference env counts (the reference's marl_cfg): 1024, 256, 128, 1024
BENCHMARK(BM_Env<Task::kHandOver>)->Args({1024, 1})->Args({1024, 2})->UseRealTime()->Unit(benchmark::kMillisecond)->Name("BM_Env/hand_over");
BENCHMARK(BM_Env<Task::kCloseDoor>)->Args({256, 1})->Args({256, 2})->UseRealTime()->Unit(benchmark::kMillisecond)->Name("BM_Env/close_door");
BENCHMARK(BM_Env<Task::kOpenPenCap>)->Args({128, 1})->Args({128, 2})->UseRealTime()->Unit(benchmark::kMillisecond)->Name("BM_Env/open_pen_cap");
BENCHMARK(BM_Env<Task::kClosePenCap>)->Args({1024, 1})->Args({1024, 2})->UseRealTime()->Unit(benchmark::kMillisecond)->Name("BM_Env/close_pen_cap");

}  // namespace
}  // namespace safehands

BENCHMARK_MAIN();
