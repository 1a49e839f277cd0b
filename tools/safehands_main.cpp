// safehands: the project's command.
//   safehands [simulate] [--model FILE] [--envs N] [--steps N] [--threads N]
//     load a hand URDF, build the two-hand scene, step a batch of envs with random targets
//     through the full step (contacts, joint limits, couplings), print throughput
//   safehands render --task NAME --out FILE.png [--steps N] [--width W] [--height H]
//     draw a task scene (hand_over, close_door, open_pen_cap, close_pen_cap) at its reset state,
//     after N steps of holding it, to a PNG
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <stdexcept>
#include <string>

#include "collision/step.hpp"
#include "engine/algorithms.hpp"
#include "engine/parallel.hpp"
#include "robots/two_hand_scene.hpp"
#include "robots/urdf_loader.hpp"
#include "tasks/scenes.hpp"
#include "tools/renderer.hpp"

namespace {

struct Args {
  std::string model = safehands::models_dir() + "/rough_hand.urdf";
  int envs = 4096, steps = 600, threads = 0;
};

int parse_int(const std::string& flag, const char* value, bool allow_zero = false) {
  if (!value) throw std::invalid_argument(flag + " needs a value");
  char* end = nullptr;
  const long v = std::strtol(value, &end, 10);
  if (*end != '\0' || v < (allow_zero ? 0 : 1))
    throw std::invalid_argument(flag + " must be a " + (allow_zero ? "non-negative" : "positive") + " integer, got '" + value + "'");
  return static_cast<int>(v);
}

// safehands render: a task scene at its reset state to a PNG.
int render_command(int argc, char** argv) {
  using namespace safehands;
  std::string task_arg, out;
  int steps = 60, width = 960, height = 640;
  for (int i = 2; i < argc; ++i) {
    const std::string f = argv[i];
    const char* next = i + 1 < argc ? argv[i + 1] : nullptr;
    if (f == "--help" || f == "-h") {
      std::printf("usage: safehands render --task hand_over|close_door|open_pen_cap|close_pen_cap --out FILE.png\n"
                  "                        [--steps N (60)] [--width W (960)] [--height H (640)]\n");
      return 0;
    }
    if (!next) throw std::invalid_argument(f + " needs a value");
    if (f == "--task") task_arg = next;
    else if (f == "--out") out = next;
    else if (f == "--steps") steps = parse_int(f, next, true);
    else if (f == "--width") width = parse_int(f, next);
    else if (f == "--height") height = parse_int(f, next);
    else throw std::invalid_argument("render: unknown argument '" + f + "' (see render --help)");
    ++i;
  }
  const Task tasks[] = {Task::kHandOver, Task::kCloseDoor, Task::kOpenPenCap, Task::kClosePenCap};
  const Task* task = std::find_if(std::begin(tasks), std::end(tasks), [&](Task t) { return task_arg == task_name(t); });
  if (task == std::end(tasks)) throw std::invalid_argument("render: --task must be one of hand_over, close_door, open_pen_cap, close_pen_cap");
  if (out.empty()) throw std::invalid_argument("render: --out FILE.png is required");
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

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string f = argv[i];
    const char* next = i + 1 < argc ? argv[i + 1] : nullptr;
    if (f == "simulate") continue;
    if (f == "--help" || f == "-h") {
      std::printf("usage: safehands [simulate] [--model FILE] [--envs N] [--steps N] [--threads N]\n"
                  "  Steps N envs of two hands (the URDF twice) and a free egg at 120 Hz with\n"
                  "  random joint targets, and prints physics throughput.\n");
      std::exit(0);
    }
    if (f == "--model") {
      if (!next) throw std::invalid_argument("--model needs a value");
      a.model = next;
    } else if (f == "--envs") {
      a.envs = parse_int(f, next);
    } else if (f == "--steps") {
      a.steps = parse_int(f, next);
    } else if (f == "--threads") {
      a.threads = parse_int(f, next);
    } else {
      throw std::invalid_argument("unknown argument '" + f + "' (see --help)");
    }
    ++i;
  }
  return a;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace safehands;
  try {
    if (argc > 1 && std::string(argv[1]) == "render") return render_command(argc, argv);
    const Args args = parse(argc, argv);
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
  } catch (const std::exception& e) {
    std::fprintf(stderr, "safehands: error: %s\n", e.what());
    return 2;
  }
}
