// Smooth-dynamics throughput of the batched engine on a two-hand-sized scene (two 24-DoF hand
// trees + one free body), per stage and end to end, for env and thread counts given as
// arguments; and MuJoCo 2.2.2's mj_step on the same model (contacts and constraints disabled),
// timed just before and after each of our runs (bench/side_by_side.hpp), for the counter
// ratio_vs_mujoco = ours per core / MuJoCo per core.
//   engine_bench --benchmark_format=json   (or --benchmark_out=FILE --benchmark_out_format=json)
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <random>
#include <vector>

#include "bench/stage_timer.hpp"
#include "engine/algorithms.hpp"
#include "engine/parallel.hpp"
#include "constraint/step.hpp"
#include "bench/fixtures/two_hand_scene.hpp"
#ifdef SAFEHANDS_WITH_MUJOCO
#include <mujoco/mujoco.h>

#include "bench/side_by_side.hpp"

#include "robots/mujoco_model.hpp"
#endif

namespace safehands {
namespace {

const Model& scene() {
  // gravity on everywhere so MuJoCo simulates exactly the same system
  static const Model m = two_hand_scene(bench_fixtures_dir() + "/rough_hand.urdf", true);
  return m;
}

// A moving, typical state: random joint positions within limits, velocities, targets.
template <class T>
void randomize(const Model& m, Data<T>& d) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(0, 1);
  using S = lane_scalar_t<T>;
  for (int e = 0; e < d.nenv; ++e) {
    for (int j = 0; j < m.njnt; ++j) {
      if (m.jnt_type[j] == JointType::kFree) continue;
      const auto& r = m.jnt_range[j];
      d.qpos.set(e, m.jnt_qposadr[j], static_cast<S>(r[0] + (r[1] - r[0]) * u(rng)));
      d.qvel.set(e, m.jnt_dofadr[j], static_cast<S>(u(rng) - 0.5));
    }
    for (int a = 0; a < m.nu; ++a) {
      const auto& r = m.actuator_ctrlrange[a];
      d.ctrl.set(e, a, static_cast<S>(r[0] + (r[1] - r[0]) * u(rng)));
    }
  }
}

#ifdef SAFEHANDS_WITH_MUJOCO
// The scene as a MuJoCo model (caller owns it), or null with the error in `err`.
mjModel* load_mujoco_scene(char* err, int err_size) {
  std::string error;
  mjModel* mm = load_into_mujoco(scene(), {}, error);
  std::snprintf(err, err_size, "%s", error.c_str());
  return mm;
}

// mj_step rate on one core over ~0.25 s, from the scene loaded once per process.
double mujoco_steps_per_second() {
  static const bench::MujocoScene scene = [] {
    char err[1000] = "";
    return bench::make_mujoco_scene(load_mujoco_scene(err, sizeof(err)), [](const mjModel* mm, mjData* md) {
      for (int i = 0; i < mm->nu; ++i) md->ctrl[i] = 0.3;
      for (int i = 0; i < 200; ++i) mj_step(mm, md);
    });
  }();
  if (!scene) return 0.0;
  return bench::calls_per_second([&] { mj_step(scene.model, scene.data); });
}

void BM_MujocoStep(benchmark::State& state) {
  char err[1000] = "";
  mjModel* mm = load_mujoco_scene(err, sizeof(err));
  if (!mm) {
    state.SkipWithError(err);
    return;
  }
  mjData* md = mj_makeData(mm);
  for (int i = 0; i < mm->nu; ++i) md->ctrl[i] = 0.3;
  for (auto _ : state) mj_step(mm, md);
  state.SetItemsProcessed(state.iterations());
  state.counters["nv"] = mm->nv;
  mj_deleteData(md);
  mj_deleteModel(mm);
}
BENCHMARK(BM_MujocoStep);
#endif

// End to end: step() over all envs; items_per_second = env-steps/s.
template <class T>
void BM_Step(benchmark::State& state) {
  const Model& m = scene();
  const int nenv = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  Data<T> d(m, nenv);
  randomize(m, d);
  const int saved = engine_threads();
  set_engine_threads(threads);
  for (int i = 0; i < 5; ++i) step(m, d);
#ifdef SAFEHANDS_WITH_MUJOCO
  bench::SideBySide mujoco;
  mujoco.before = mujoco_steps_per_second();
#endif
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : state) {
    step(m, d);
    benchmark::ClobberMemory();
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
#ifdef SAFEHANDS_WITH_MUJOCO
  mujoco.after = mujoco_steps_per_second();
#endif
  set_engine_threads(saved);
  state.SetItemsProcessed(state.iterations() * nenv);
  state.counters["bytes_per_env"] = static_cast<double>(d.bytes_per_env());
  state.counters["scratch_bytes_per_thread"] = static_cast<double>(d.scratch_bytes_per_thread());
  state.counters["threads"] = threads;
#ifdef SAFEHANDS_WITH_MUJOCO
  // ours per core over MuJoCo per core (MuJoCo on one core, just before and after our loop)
  const double ours_per_core = static_cast<double>(state.iterations()) * nenv / seconds / threads;
  state.counters["mujoco_steps_per_s"] = mujoco.rate();
  state.counters["ratio_vs_mujoco"] = ours_per_core / mujoco.rate();
#endif
}

// One stage, timed inside the step's block pipeline on one thread: every block runs all stages
// in order, as step() does (later stages read the work arrays earlier ones leave in the thread's
// scratch), and only the chosen stage's laps count. kStage 3 is ABA on the block's qfrc_smooth,
// after its smooth dynamics (not part of step(); its qacc goes to a buffer of its own).
// items = env-steps.
template <class T, int kStage>
void BM_Stage(benchmark::State& state) {
  const Model& m = scene();
  const int nenv = static_cast<int>(state.range(0));
  Data<T> d(m, nenv);
  randomize(m, d);
  const int saved = engine_threads();
  set_engine_threads(1);
  enable_flush_to_zero();
  std::vector<T> aba_qacc(static_cast<size_t>(m.nv));
  bench::StageTimer timer(kStage);
  for (auto _ : state) {
    for (int b = 0; b < d.nblock; ++b) {
      timer.start();
      forward_kinematics(m, d, b);
      timer.lap(0);
      bias_forces(m, d, b);
      mass_matrix(m, d, b);
      smooth_dynamics(m, d, b);
      timer.lap(1);
      if (kStage == 3) {
        aba(m, d, b, d.scratch(d.qfrc_smooth), static_cast<const T*>(nullptr), aba_qacc.data());
        timer.lap(3);
      }
      integrate(m, d, b);
      timer.lap(2);
    }
    benchmark::ClobberMemory();
    state.SetIterationTime(timer.take_seconds());
  }
  set_engine_threads(saved);
  state.SetItemsProcessed(state.iterations() * nenv);
}

void step_args(benchmark::internal::Benchmark* b) {
  for (int nenv : {1, 64, 1024, 8192})
    for (int threads : {1, 2}) b->Args({nenv, threads});
  b->UseRealTime();
}

BENCHMARK(BM_Step<PackF>)->Apply(step_args)->Name("BM_Step/simd_float");
BENCHMARK(BM_Step<float>)->Args({1024, 1})->UseRealTime()->Name("BM_Step/scalar_float");
BENCHMARK(BM_Step<PackD>)->Args({1024, 1})->UseRealTime()->Name("BM_Step/simd_double");
BENCHMARK(BM_Stage<PackF, 0>)->Arg(1024)->Arg(8192)->UseManualTime()->Name("BM_Stage/kinematics");
BENCHMARK(BM_Stage<PackF, 1>)->Arg(1024)->Arg(8192)->UseManualTime()->Name("BM_Stage/dynamics_crba_ltdl");
BENCHMARK(BM_Stage<PackF, 2>)->Arg(1024)->Arg(8192)->UseManualTime()->Name("BM_Stage/integrate");
BENCHMARK(BM_Stage<PackF, 3>)->Arg(1024)->Arg(8192)->UseManualTime()->Name("BM_Stage/aba");

}  // namespace
}  // namespace safehands

BENCHMARK_MAIN();
