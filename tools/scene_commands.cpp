// safehands render and safehands simulate: a task scene drawn to a PNG, and raw physics
// throughput of a batch of two-hand envs (the engine without a task or a learner).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>

#include "constraint/step.hpp"
#include "engine/algorithms.hpp"
#include "engine/parallel.hpp"
#include "robots/two_hand_scene.hpp"
#include "tasks/scenes.hpp"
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
  const Model m = two_hand_scene(args.model, /*hand_gravity=*/false);
  std::printf("model %s: %d bodies, %d joints, nq %d, nv %d, %d actuators per env\n", args.model.c_str(),
              m.nbody, m.njnt, m.nq, m.nv, m.nu);
  const ContactModel cm(m);
  Data<PackF> d(m, args.envs);
  ContactData contacts(m, cm, args.envs);
  std::printf("%d envs in %d blocks of %d lanes, %d threads, %.1f KB per env\n", d.nenv, d.nblock,
              lane_width_v<PackF>, engine_threads(), d.bytes_per_env() / 1024.0);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0, 1);
  const auto t0 = std::chrono::steady_clock::now();
  double stepping = 0;
  for (int k = 0; k < args.steps; ++k) {
    // new random targets every half second, as a policy would set them
    if (k % 60 == 0) {
      for (int e = 0; e < d.nenv; ++e)
        for (int a = 0; a < m.nu; ++a) {
          const auto& r = m.actuator_ctrlrange[a];
          d.ctrl.set(e, a, static_cast<float>(r[0] + (r[1] - r[0]) * u(rng)));
        }
    }
    const auto s0 = std::chrono::steady_clock::now();
    step(m, cm, d, contacts);
    stepping += std::chrono::duration<double>(std::chrono::steady_clock::now() - s0).count();
  }
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double rate = static_cast<double>(args.steps) * args.envs / stepping;
  std::printf("%d steps x %d envs: %.3f s stepping (%.3f s total), %.3g env-steps/s, %.3g per thread\n",
              args.steps, args.envs, stepping, total, rate, rate / engine_threads());
  const EnvState s = get_state(m, d, 0);
  std::printf("env 0 after %.2f s simulated: egg height %.3f m, %s; %d constraint rows, %ld faults in all envs\n",
              s.time, s.qpos[m.nq - 5], std::isfinite(s.qpos[0]) ? "state finite" : "STATE NOT FINITE",
              contacts.stats[0].rows, contacts.total_faults());
  return std::isfinite(s.qpos[0]) ? 0 : 1;
}

}  // namespace safehands::tools
