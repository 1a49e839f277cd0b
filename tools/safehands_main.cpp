// safehands: the project's command.
//   safehands [simulate] [--model FILE] [--envs N] [--steps N] [--threads N]
//     load a hand URDF, build the two-hand scene, step a batch of envs with random targets
//     through the full step (contacts, joint limits, couplings), print throughput
//   safehands train [--task hand_over] [--algo macpao] [--envs N] [--iterations N] [--seed S]
//                   [--threads N] [--out DIR]
//     train the learners on a task; prints a line per iteration, writes DIR/progress.csv and
//     DIR/curves.png (return and per-agent cost against env-steps)
//   safehands render --task NAME --out FILE.png [--steps N] [--width W] [--height H]
//     draw a task scene (hand_over, close_door, open_pen_cap, close_pen_cap) at its reset state,
//     after N steps of holding it, to a PNG
#include <algorithm>
#include <chrono>
#include <filesystem>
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
#include "rl/trainer.hpp"
#include "tasks/learner_env.hpp"
#include "tasks/scenes.hpp"
#include "tools/curves.hpp"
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

// safehands train: the learners on a task, with progress.csv and curves.png.
int train_command(int argc, char** argv) {
  using namespace safehands;
  std::string task_arg = "hand_over", out = "runs/latest";
  rl::TrainConfig tc;
  int envs = 256, iterations = 50, threads = 0;
  for (int i = 2; i < argc; ++i) {
    const std::string f = argv[i];
    const char* next = i + 1 < argc ? argv[i + 1] : nullptr;
    if (f == "--help" || f == "-h") {
      std::printf("usage: safehands train [--task hand_over|close_door|open_pen_cap|close_pen_cap] [--algo macpao|mappo_l|happo]\n"
                  "                       [--envs N (256)] [--iterations N (50)] [--seed S (1)] [--threads N] [--out DIR (runs/latest)]\n");
      return 0;
    }
    if (!next) throw std::invalid_argument(f + " needs a value");
    if (f == "--task") task_arg = next;
    else if (f == "--algo") tc.algorithm = next;
    else if (f == "--envs") envs = parse_int(f, next);
    else if (f == "--iterations") iterations = parse_int(f, next);
    else if (f == "--seed") tc.seed = static_cast<std::uint64_t>(parse_int(f, next));
    else if (f == "--threads") threads = parse_int(f, next);
    else if (f == "--out") out = next;
    else throw std::invalid_argument("train: unknown argument '" + f + "' (see train --help)");
    ++i;
  }
  if (threads > 0) set_engine_threads(threads);
  EnvConfig ec;
  ec.num_envs = envs;
  ec.seed = tc.seed;
  auto env = make_env(task_from_name(task_arg), ec);
  LearnerEnv learner_env(*env);
  rl::Trainer trainer(learner_env, tc);
  std::filesystem::create_directories(out);
  std::FILE* csv = std::fopen((out + "/progress.csv").c_str(), "w");
  if (!csv) throw std::runtime_error(out + "/progress.csv: cannot open for writing");
  std::fprintf(csv, "iteration,env_steps,episodes,ep_ret,ep_cost_0,ep_cost_1,lambda_0,lambda_1,value_loss,seconds\n");
  std::vector<CurvePoint> curve;
  std::printf("training %s on %s: %d envs, %d iterations of %d steps, seed %llu, %d threads\n", tc.algorithm.c_str(),
              task_arg.c_str(), envs, iterations, tc.rollout, static_cast<unsigned long long>(tc.seed), engine_threads());
  const auto t0 = std::chrono::steady_clock::now();
  long steps = 0;
  for (int it = 0; it < iterations; ++it) {
    const rl::IterationStats s = trainer.iterate();
    steps += s.env_steps;
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::fprintf(csv, "%d,%ld,%d,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.3f\n", it, steps, s.episodes, s.ep_ret, s.ep_cost[0],
                 s.ep_cost[1], s.lambda[0], s.lambda[1], s.agent[0].value_loss, seconds);
    std::fflush(csv);
    if (s.episodes > 0) curve.push_back({double(steps), s.ep_ret, {s.ep_cost[0], s.ep_cost[1]}});
    if (s.episodes > 0)
      std::printf("iter %4d  steps %9ld  %7.0f steps/s  EpRet %8.3f  EpCost %6.2f %6.2f  lambda %.3f %.3f\n", it, steps,
                  steps / seconds, s.ep_ret, s.ep_cost[0], s.ep_cost[1], s.lambda[0], s.lambda[1]);
    else  // no episode ended in this iteration's rollout
      std::printf("iter %4d  steps %9ld  %7.0f steps/s  EpRet        -  EpCost      -      -  lambda %.3f %.3f\n", it,
                  steps, steps / seconds, s.lambda[0], s.lambda[1]);
  }
  std::fclose(csv);
  write_curves_png(out + "/curves.png", curve, tc.cost_limit);
  std::printf("wrote %s/progress.csv and %s/curves.png\n", out.c_str(), out.c_str());
  return 0;
}

int main(int argc, char** argv) {
  using namespace safehands;
  try {
    if (argc > 1 && std::string(argv[1]) == "render") return render_command(argc, argv);
    if (argc > 1 && std::string(argv[1]) == "train") return train_command(argc, argv);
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
