// Env-steps per second of the task environments with random actions, for env and thread counts
// given as arguments, with the share of time in physics, observations and resets; and MuJoCo
// 2.2.2 stepping the same task scene (exported with its contacts, the same 2 substeps per control
// step), for ratio_vs_mujoco = ours per core / MuJoCo per core, MuJoCo timed just before and
// after each run (bench/side_by_side.hpp).
//   env_bench --benchmark_format=json
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>
#include <span>
#include <vector>

#include "engine/parallel.hpp"
#include "robots/shadow_hand.hpp"
#include "tasks/floating_hands.hpp"
#include "tasks/vec_env.hpp"
#ifdef SAFEHANDS_WITH_MUJOCO
#include <mujoco/mujoco.h>

#include "bench/side_by_side.hpp"
#include "robots/mujoco_model.hpp"
#endif

namespace safehands {
namespace {

#ifdef SAFEHANDS_WITH_MUJOCO
// MuJoCo's side: the task's scene exported with its contacts, random actions each control step
// as in our loop (finger targets; for the floating hands also the forearm's force and torque by
// our action law), 2 physics steps per control step, back in the reset state at the end of every
// episode. MuJoCo 2.2.2 has neither a per-body gravity switch nor link damping, so the bodies
// without gravity (every task's hands) get gravity on and a constant force m g at their centre of
// mass cancelling it, and PhysX's link damping becomes joint damping at the reset state
// (robots/mujoco_model.hpp).
struct MujocoTask {
  bench::MujocoScene scene;
  std::vector<double> qpos0;                  // the reset state, in MuJoCo's order
  std::vector<int> forearm;                   // per floating hand, its forearm's MuJoCo body
  std::vector<std::pair<int, double>> lifted;  // (MuJoCo body, m g) of bodies without gravity
  double force_scale = 0, torque_scale = 0;
  int episode_steps = 0;
  std::mt19937 rng{1};
  long control_steps = 0;
  // summed over the physics steps timed since the last clear: its solver's iterations, contacts
  // and constraint rows (MuJoCo's Newton solver against our Gauss-Seidel sweeps)
  double physics_steps = 0, solver_iterations = 0, contacts = 0, rows = 0;
  void clear_counts() { physics_steps = solver_iterations = contacts = rows = 0; }
  // back to the reset state
  void reset() const {
    mj_resetData(scene.model, scene.data);
    std::copy(qpos0.begin(), qpos0.end(), scene.data->qpos);
  }
};

// MuJoCo's warnings, counted instead of written to MUJOCO_LOG.TXT: with the pen squeezed by the
// hands' random forces MuJoCo sometimes finds its state unstable, resets it and warns.
long mujoco_warnings = 0;
void count_mujoco_warning(const char*) { ++mujoco_warnings; }

MujocoTask make_mujoco_task(Task task, const VecEnv& env) {
  mju_user_warning = count_mujoco_warning;
  MujocoTask t;
  const Scene& sc = env.scene();
  const Model& m = sc.model;
  std::string error;
  mjModel* mm = load_into_mujoco_with_gravity_forces(m, {.contacts = true}, t.lifted, error);
  if (!mm) {
    std::fprintf(stderr, "MuJoCo could not load the exported %s scene: %s\n", task_name(task), error.c_str());
    return t;
  }
  t.scene = bench::make_mujoco_scene(mm, [](const mjModel*, mjData*) {});
  mjData* md = t.scene.data;
  t.qpos0.assign(mm->qpos0, mm->qpos0 + mm->nq);
  copy_qpos_to_mujoco(m, sc.qpos_initial.data(), mm, t.qpos0.data());
  t.reset();
  mj_forward(mm, md);  // the mass matrix at the reset state, for the damping
  add_link_damping_as_joint_damping(m, mm, md);
  if (auto* floating = dynamic_cast<const FloatingHandsEnv*>(&env)) {
    for (int h = 0; h < 2; ++h)
      t.forearm.push_back(
          mj_name2id(mm, mjOBJ_BODY, m.body_name[sc.hand_mount_body[h] + shadow_hand::kForearmBody].c_str()));
    t.force_scale = floating->base_force_scale();
    t.torque_scale = floating->base_torque_scale();
  }
  t.episode_steps = env.max_episode_steps();
  return t;
}

// MuJoCo control steps per second on one core over ~0.25 s.
double mujoco_control_steps_per_second(MujocoTask& t) {
  if (!t.scene) return 0.0;
  std::uniform_real_distribution<double> u(-1, 1);
  const mjModel* mm = t.scene.model;
  mjData* md = t.scene.data;
  return bench::calls_per_second([&] {
    if (++t.control_steps % t.episode_steps == 0) t.reset();
    for (int a = 0; a < mm->nu; ++a) {
      const double lo = mm->actuator_ctrlrange[2 * a], hi = mm->actuator_ctrlrange[2 * a + 1];
      md->ctrl[a] = lo + (u(t.rng) + 1) / 2 * (hi - lo);
    }
    for (int b : t.forearm)
      for (int k = 0; k < 3; ++k) {
        md->xfrc_applied[6 * b + k] = t.force_scale * u(t.rng);
        md->xfrc_applied[6 * b + 3 + k] = t.torque_scale * u(t.rng);
      }
    for (const auto& [b, weight] : t.lifted) md->xfrc_applied[6 * b + 2] += weight;
    for (int k = 0; k < 2; ++k) {
      mj_step(mm, md);
      t.physics_steps += 1;
      t.solver_iterations += md->solver_iter;
      t.contacts += md->ncon;
      t.rows += md->nefc;
    }
    for (const auto& [b, weight] : t.lifted) md->xfrc_applied[6 * b + 2] -= weight;
  });
}
#endif

// What a solver batched across envs in SIMD lanes would waste on one step's problems (the envs'
// (rows, sweeps)): envs go `lanes` to a group, and a group runs as many rows (padded) and as many
// Gauss-Seidel sweeps as its largest env, a sweep costing rows^2 (each row's update spreads its
// column). Returns the useful share of that work, sum rows^2 sweeps / (lanes x sum over groups of
// max rows^2 x max sweeps). Ordering the envs first by row count (known before the solve) is a
// deterministic bucketing; the caller passes them so ordered for that case.
double lane_useful_share(std::span<const std::pair<int, int>> rows_sweeps, int lanes) {
  double useful = 0, done = 0;
  for (size_t g = 0; g < rows_sweeps.size(); g += lanes) {
    double max_rows = 0, max_sweeps = 0;
    for (size_t e = g; e < std::min(rows_sweeps.size(), g + lanes); ++e) {
      const auto [n, sweeps] = rows_sweeps[e];
      useful += double(n) * n * sweeps;
      max_rows = std::max(max_rows, double(n));
      max_sweeps = std::max(max_sweeps, double(sweeps));
    }
    done += lanes * max_rows * max_rows * max_sweeps;
  }
  return done > 0 ? useful / done : 1.0;
}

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
  static MujocoTask mujoco_task = make_mujoco_task(kTask, *env);  // once per task and process
  bench::SideBySide mujoco;
  const long warnings_before = mujoco_warnings;
  mujoco_task.clear_counts();
  mujoco.before = mujoco_control_steps_per_second(mujoco_task);
#endif
  // per env and physics step, sampled after each step; residual: the solver's final row velocity error, m/s
  double contacts = 0, rows = 0, sweeps = 0, residual = 0;
  // every timed step's (rows, sweeps) per env, for the lane shares computed after the timing
  std::vector<std::pair<int, int>> rows_sweeps;
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : state) {
    for (float& x : a) x = u(rng);
    env->step(a);
    const ContactData& c = env->contacts();
    for (int e = 0; e < nenv; ++e) {
      contacts += static_cast<double>(c.contacts(e).size());
      rows += c.stats[e].rows;
      sweeps += c.stats[e].sweeps;
      residual += c.stats[e].residual;
      rows_sweeps.emplace_back(c.stats[e].rows, c.stats[e].sweeps);
    }
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
#ifdef SAFEHANDS_WITH_MUJOCO
  mujoco.after = mujoco_control_steps_per_second(mujoco_task);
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
  state.counters["residual"] = residual / samples;
  double lane_share[3] = {0, 0, 0};  // 8 lanes, 16 lanes, 8 lanes by row count
  for (size_t first = 0; first < rows_sweeps.size(); first += nenv) {
    const std::span<std::pair<int, int>> step(rows_sweeps.data() + first, nenv);
    lane_share[0] += lane_useful_share(step, 8);
    lane_share[1] += lane_useful_share(step, 16);
    std::stable_sort(step.begin(), step.end(), [](auto x, auto y) { return x.first < y.first; });
    lane_share[2] += lane_useful_share(step, 8);
  }
  const double steps = static_cast<double>(state.iterations());
  state.counters["pgs_lane_share_8"] = lane_share[0] / steps;
  state.counters["pgs_lane_share_16"] = lane_share[1] / steps;
  state.counters["pgs_lane_share_8_by_rows"] = lane_share[2] / steps;
  const VecEnv::Footprint bytes = env->bytes_per_env();
  state.counters["physics_bytes_per_env"] = static_cast<double>(bytes.physics);
  state.counters["contact_bytes_per_env"] = static_cast<double>(bytes.contacts);
  state.counters["buffer_bytes_per_env"] = static_cast<double>(bytes.buffers);
#ifdef SAFEHANDS_WITH_MUJOCO
  if (mujoco_task.scene) {
    const double ours_per_core = static_cast<double>(state.iterations()) * nenv / seconds / threads;
    state.counters["mujoco_steps_per_s"] = mujoco.rate();
    state.counters["ratio_vs_mujoco"] = ours_per_core / mujoco.rate();
    state.counters["mujoco_warnings"] = static_cast<double>(mujoco_warnings - warnings_before);
    const double mujoco_steps = std::max(mujoco_task.physics_steps, 1.0);
    state.counters["mujoco_iterations"] = mujoco_task.solver_iterations / mujoco_steps;
    state.counters["mujoco_contacts"] = mujoco_task.contacts / mujoco_steps;
    state.counters["mujoco_rows"] = mujoco_task.rows / mujoco_steps;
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
