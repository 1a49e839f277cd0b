// safehands: the project's command. For now one subcommand, `simulate` (the default): load a
// hand URDF, build the two-hand scene, step a batch of envs with random targets through the full
// step (contacts, joint limits, couplings), print throughput.
//   safehands [simulate] [--model FILE] [--envs N] [--steps N] [--threads N]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <stdexcept>
#include <string>

#include "collision/step.hpp"
#include "engine/parallel.hpp"
#include "robots/two_hand_scene.hpp"
#include "robots/urdf_loader.hpp"

namespace {

struct Args {
  std::string model = safehands::models_dir() + "/rough_hand.urdf";
  int envs = 4096, steps = 600, threads = 0;
};

int parse_int(const std::string& flag, const char* value) {
  if (!value) throw std::invalid_argument(flag + " needs a value");
  char* end = nullptr;
  const long v = std::strtol(value, &end, 10);
  if (*end != '\0' || v <= 0) throw std::invalid_argument(flag + " must be a positive integer, got '" + value + "'");
  return static_cast<int>(v);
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
