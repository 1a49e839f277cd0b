// safehands render and safehands simulate: a task scene drawn to a PNG, and the throughput of a
// task's envs stepped with random actions (physics, observations, rewards; no learner).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>

#include "constraint/step.hpp"
#include "engine/algorithms.hpp"
#include "engine/parallel.hpp"
#include "tasks/vec_env.hpp"
#include "tools/commands.hpp"
#include "tools/renderer.hpp"

namespace safehands::tools {

int render_command(const RenderOptions& o) {
  const Task* task = nullptr;
  static const Task tasks[] = {Task::kHandOver, Task::kCloseDoor, Task::kOpenPenCap, Task::kClosePenCap};
  for (const Task& t : tasks)
    if (o.task == task_name(t)) task = &t;
  if (!task) throw std::invalid_argument("render: --task must be one of hand_over, close_door, open_pen_cap, close_pen_cap");
  const int steps = o.steps, width = o.width, height = o.height;
  const std::string& out = o.out;
  const Scene scene = build_scene(*task);
  const Model& m = scene.model;
  const ContactModel cm(m);
  Data<double> d(m, 1);
  ContactData c(m, cm, 1);
  set_initial_state(scene, d, 0);
  for (int i = 0; i < steps; ++i) step(m, cm, d, c);
  forward_kinematics(m, d, 0);
  // a view from the hands' side and above, fitted to the hands and the object
  const std::array<double, 3> from = *task == Task::kHandOver   ? std::array<double, 3>{1.0, 0.35, 0.75}
                                     : *task == Task::kCloseDoor ? std::array<double, 3>{1.0, -0.55, 0.55}
                                                                 : std::array<double, 3>{0.9, -0.7, 0.8};
  write_png(out, render(m, d, fit_camera(m, d, from), width, height));
  std::printf("wrote %s (%s after %d steps, %zu contacts)\n", out.c_str(), task_name(*task), steps, c.contacts(0).size());
  return 0;
}

int simulate_command(const SimulateOptions& args) {
  if (args.threads > 0) set_engine_threads(args.threads);
  EnvConfig cfg;
  cfg.num_envs = args.num_envs;
  auto env = make_env(task_from_name(args.task), cfg);
  const Model& m = env->scene().model;
  std::printf("%s: %d bodies, %d joints, nq %d, nv %d, %d actuators per env; %d envs, %d threads, %.1f KB of physics "
              "state per env\n",
              args.task.c_str(), m.nbody, m.njnt, m.nq, m.nv, m.nu, env->num_envs(), engine_threads(),
              env->physics().bytes_per_env() / 1024.0);
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<float> actions(size_t(env->num_envs()) * 2 * env->act_dim());
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < args.steps; ++k) {
    for (float& a : actions) a = u(rng);
    env->step(actions);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double rate = double(args.steps) * env->num_envs() / seconds;
  bool finite = true;
  for (float x : env->obs) finite = finite && std::isfinite(x);
  std::printf("%d control steps x %d envs in %.2f s: %.3g env-steps/s (%.3g per thread), physics %.0f%%; %lld physics "
              "faults, observations %s\n",
              args.steps, env->num_envs(), seconds, rate, rate / engine_threads(),
              100 * env->times.physics / (env->times.physics + env->times.observe + env->times.reset),
              static_cast<long long>(env->physics_faults), finite ? "finite" : "NOT FINITE");
  return finite ? 0 : 1;
}

}  // namespace safehands::tools
