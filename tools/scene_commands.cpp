// safehands render and safehands simulate: a task scene drawn to a PNG or episodes to a video, and
// the throughput of a task's envs stepped with random actions (physics, observations, rewards; no
// learner).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <stdexcept>

#include "constraint/step.hpp"
#include "engine/algorithms.hpp"
#include "engine/parallel.hpp"
#include "tasks/vec_env.hpp"
#include "tools/commands.hpp"
#include "tools/renderer.hpp"
#include "tools/scene_view.hpp"
#include "tools/video.hpp"

namespace safehands::tools {

namespace {

int render_video(const RenderOptions& o) {
  if (!o.out.empty()) throw std::invalid_argument("render: give --out (a still) or --video, not both");
  std::unique_ptr<VecEnv> env;
  const Replay replay = record_episodes({o.run_dir, o.checkpoint, o.task, o.policy, o.seed}, o.episodes, env);
  VideoOptions vo;
  vo.width = o.width > 0 ? o.width : 480;
  vo.height = o.height > 0 ? o.height : 320;
  vo.every = o.every;
  const int frames = write_video(o.video, env->scene().model, replay, vo);
  std::printf("wrote %s: %s, %s, %zu episodes, %d frames at %.0f fps (%.1f s), %.2f MB\n", o.video.c_str(),
              replay.task.c_str(), replay.algorithm.c_str(), replay.episodes.size(), frames, replay.control_hz / vo.every,
              frames * vo.every / replay.control_hz, std::filesystem::file_size(o.video) / 1e6);
  return 0;
}

}  // namespace

int render_command(const RenderOptions& o) {
  if (!o.video.empty()) return render_video(o);
  if (o.out.empty()) throw std::invalid_argument("render: give --out FILE.png (a still) or --video FILE.mp4|.gif");
  if (!o.run_dir.empty()) throw std::invalid_argument("render: --run makes a video; give --video FILE.mp4|.gif");
  if (o.task.empty()) throw std::invalid_argument("render: a still needs --task");
  const Task task = task_from_name(o.task);
  const int width = o.width > 0 ? o.width : 960, height = o.height > 0 ? o.height : 640;
  const Scene scene = build_scene(task);
  const Model& m = scene.model;
  const ContactModel cm(m);
  Data<double> d(m, 1);
  ContactData c(m, cm, 1);
  set_initial_state(scene, d, 0);
  for (int i = 0; i < o.steps; ++i) step(m, cm, d, c);
  forward_kinematics(m, d, 0);
  // a view from the hands' side and above, fitted to the hands and the object
  write_png(o.out, render(m, d, fit_camera(m, d, scene_view_direction(task)), width, height));
  std::printf("wrote %s (%s after %d steps, %zu contacts)\n", o.out.c_str(), task_name(task), o.steps,
              c.contacts(0).size());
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
