// The safehands command line (CLI11): one subcommand per job, --help on each. Errors in the
// arguments (an unknown option, a value of the wrong type, an unknown task) are reported by
// CLI11 with the valid choices; errors found later (a bad config key, a missing checkpoint)
// arrive as exceptions whose message names the file or key.
#include <algorithm>
#include <CLI/CLI.hpp>

#include <cstdio>

#include "tools/build_info.hpp"
#include "tools/commands.hpp"

namespace safehands::tools {

int run_cli(int argc, char** argv) {
  CLI::App app{"safehands: batched CPU physics for two Shadow Hands and safe multi-agent RL (MACPAO, HAPPO, "
               "MAPPO-L, MACPO)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", [] {
    const BuildInfo b = build_info();
    return "safehands " + b.version + "\n  commit " + b.commit + "\n  build " + b.build_type + ", " + b.compiler +
           "\n  flags " + b.cxx_flags + "\n  libraries " + b.libraries + "\n  data " + b.data;
  });
  const std::vector<std::string> tasks = {"hand_over", "close_door", "open_pen_cap", "close_pen_cap"};
  const std::vector<std::string> algos = {"macpao", "mappo_l", "macpo", "happo"};

  TrainOptions train;
  std::string command_line;
  for (int i = 0; i < argc; ++i) command_line += (i ? " " : "") + std::string(argv[i]);
  train.command_line = command_line;
  int num_envs = 0, threads = 0, iterations = 0;
  unsigned long long seed = 0;
  CLI::App* t = app.add_subcommand("train", "train two agents on a task; writes a run directory");
  t->add_option("--task", train.task, "the task")->check(CLI::IsMember(tasks))->capture_default_str();
  t->add_option("--algo", train.algo, "the learner")->check(CLI::IsMember(algos))->capture_default_str();
  t->add_option("--num-envs", num_envs, "parallel envs (sets env.num_envs)")->check(CLI::Range(1, 65536));
  t->add_option("--seed", seed, "seed (sets seed)");
  t->add_option("--threads", threads, "threads for physics and learner (0: all cores)")->check(CLI::Range(0, 1024));
  t->add_option("--iterations", iterations, "training iterations (sets iterations)")->check(CLI::Range(1, 1000000000));
  t->add_option("--config", train.config_files, "YAML files of keys, applied after the task and algorithm defaults")
      ->check(CLI::ExistingFile);
  t->add_option("--set", train.sets, "key=value overrides, applied last (see the keys in configs/ or config.yaml)");
  t->add_option("--run-dir", train.run_dir, "the run directory (default runs/<task>/<algo>/seed-<seed>-<time>)");
  t->add_option("--resume", train.resume, "continue the run in this directory from its latest checkpoint");
  t->callback([&] {
    if (t->count("--num-envs")) train.num_envs = num_envs;
    if (t->count("--threads")) train.threads = threads;
    if (t->count("--iterations")) train.iterations = iterations;
    if (t->count("--seed")) train.seed = seed;
  });

  EvalOptions eval;
  int eval_envs = 0;
  CLI::App* e = app.add_subcommand("eval", "evaluate a run's checkpoint with mean actions");
  e->add_option("--run", eval.run_dir, "the run directory")->required();
  e->add_option("--checkpoint", eval.checkpoint, "latest, best or an iteration number")->capture_default_str();
  e->add_option("--episodes", eval.episodes, "episodes to run")->check(CLI::Range(1, 10000000))->capture_default_str();
  e->add_option("--num-envs", eval_envs, "envs to run them on (default: the run's, at most --episodes)")
      ->check(CLI::Range(1, 65536));
  e->callback([&] {
    if (e->count("--num-envs")) eval.num_envs = eval_envs;
  });

  e->add_option("--dump-actions", eval.dump_actions,
                "also write the first step's observations and mean actions to this .npz (tests)");

  ExportOptions exp;
  CLI::App* x = app.add_subcommand("export", "write a run's policy as a NumPy .npz (docs/python.md)");
  x->add_option("--run", exp.run_dir, "the run directory")->required();
  x->add_option("--checkpoint", exp.checkpoint, "latest, best or an iteration number")->capture_default_str();
  x->add_option("--out", exp.out, "the .npz file")->required();

  BenchOptions bench;
  CLI::App* b = app.add_subcommand("bench", "run the benchmark suites and print one summary table");
  b->add_option("--json", bench.json_out, "also write the table to this JSON file");
  b->add_flag("--quick", bench.quick, "short measurements (a smoke test, not figures to quote)");

  std::string model, info_task;
  CLI::App* info = app.add_subcommand("info", "what a task's observation, state and action hold, or what a URDF becomes");
  auto* info_model = info->add_option("--model", model, "a URDF file: its bodies, joints, actuators and geoms");
  info->add_option("--task", info_task, "a task: named slices of its observation, state and action; reward, cost, "
                   "episode end, success")->check(CLI::IsMember(tasks))->excludes(info_model);
  info->require_option(1);
  info->footer("examples:\n  safehands info --task hand_over\n  safehands info --model robots/models/shadow_hand_right.urdf");

  RenderOptions render;
  CLI::App* r = app.add_subcommand("render", "draw a task scene to a PNG, or episodes to an MP4 or GIF video");
  r->add_option("--task", render.task, "the task")->check(CLI::IsMember(tasks));
  r->add_option("--out", render.out, "the PNG file (a still of the scene)");
  r->add_option("--steps", render.steps, "physics steps before drawing the still")->check(CLI::Range(0, 1000000))->capture_default_str();
  r->add_option("--video", render.video, "the video file, .mp4 or .gif (episodes, through ffmpeg)");
  r->add_option("--run", render.run_dir, "for a video: a run directory, its policy's mean actions");
  r->add_option("--checkpoint", render.checkpoint, "latest, best or an iteration number")->capture_default_str();
  r->add_option("--policy", render.policy, "for a video without a run: zero or random actions")
      ->check(CLI::IsMember({"zero", "random"}))->capture_default_str();
  r->add_option("--episodes", render.episodes, "episodes in the video, one after the other")->check(CLI::Range(1, 16))->capture_default_str();
  r->add_option("--every", render.every, "draw every k-th control step")->check(CLI::Range(1, 60))->capture_default_str();
  r->add_option("--seed", render.seed, "the envs' seed (without a run)")->capture_default_str();
  r->add_option("--width", render.width, "pixels (default 960 for a still, 480 for a video)")->check(CLI::Range(16, 8192));
  r->add_option("--height", render.height, "pixels (default 640 for a still, 320 for a video)")->check(CLI::Range(16, 8192));
  r->footer("examples:\n  safehands render --task close_door --out door.png\n"
            "  safehands render --run runs/close_door/macpao/seed-1-20261216-120000 --video door.gif\n"
            "  safehands render --task hand_over --policy random --video hand_over.mp4");

  ReplayOptions rep;
  CLI::App* rp = app.add_subcommand("replay", "record episodes and write a self-contained HTML page that replays them");
  rp->add_option("--run", rep.run_dir, "a run directory: its policy's mean actions");
  rp->add_option("--checkpoint", rep.checkpoint, "latest, best or an iteration number")->capture_default_str();
  rp->add_option("--task", rep.task, "or a task, with --policy")->check(CLI::IsMember(tasks));
  rp->add_option("--policy", rep.policy, "without a run: zero or random actions")->check(CLI::IsMember({"zero", "random"}))
      ->capture_default_str();
  rp->add_option("--episodes", rep.episodes, "episodes to record")->check(CLI::Range(1, 64))->capture_default_str();
  rp->add_option("--seed", rep.seed, "the envs' seed (without a run)")->capture_default_str();
  rp->add_option("--out", rep.out, "the HTML file (default: DIR/replay-<checkpoint>.html or <task>-<policy>.html)");
  rp->footer("examples:\n  safehands replay --run runs/close_door/macpao/seed-1-20261216-120000 --checkpoint best\n"
             "  safehands replay --task hand_over --policy random --episodes 2 --out hand_over.html");

  SimulateOptions sim;
  CLI::App* s = app.add_subcommand("simulate", "step a task's envs with random actions (no learner); print throughput");
  s->add_option("--task", sim.task, "the task")->check(CLI::IsMember(tasks))->capture_default_str();
  s->add_option("--num-envs", sim.num_envs, "parallel envs")->check(CLI::Range(1, 65536))->capture_default_str();
  s->add_option("--steps", sim.steps, "control steps")->check(CLI::Range(1, 100000000))->capture_default_str();
  s->add_option("--threads", sim.threads, "threads (0: all cores)")->check(CLI::Range(0, 1024))->capture_default_str();

  t->footer("examples:\n  safehands train --task hand_over --algo macpao\n"
            "  safehands train --task close_door --algo mappo_l --seed 2 --set train.cost_limit=10\n"
            "  safehands train --resume runs/close_door/mappo_l/seed-2-20261214-233000 --iterations 2000");
  e->footer("example:\n  safehands eval --run runs/close_door/mappo_l/seed-2-20261214-233000 --checkpoint best --episodes 100");
  x->footer("example:\n  safehands export --run runs/hand_over/macpao/seed-1-20261216-120000 --out policy.npz");
  b->footer("example:\n  safehands bench --json bench.json   (on quiet cores: no training or build beside it)");
  s->footer("example:\n  safehands simulate --task hand_over --num-envs 4096 --steps 500");

  // an unknown subcommand is named with the valid ones (CLI11 would only say one is required)
  const std::vector<const CLI::App*> subcommands = {t, e, x, b, info, r, rp, s};
  const auto known = [&](const std::string& name) {
    return std::any_of(subcommands.begin(), subcommands.end(), [&](const CLI::App* c) { return c->get_name() == name; });
  };
  if (argc > 1 && argv[1][0] != '-' && !known(argv[1])) {
    std::string names;
    for (const CLI::App* sub : subcommands) names += (names.empty() ? "" : ", ") + sub->get_name();
    std::fprintf(stderr, "safehands: unknown subcommand '%s'; the subcommands are %s (safehands --help)\n", argv[1],
                 names.c_str());
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& err) {
    return app.exit(err);
  }
  try {
    if (*t) return train_command(train);
    if (*e) return eval_command(eval);
    if (*x) return export_command(exp);
    if (*b) return bench_command(bench);
    if (*info) return info_task.empty() ? info_command(model) : task_info_command(info_task);
    if (*r) return render_command(render);
    if (*rp) return replay_command(rep);
    return simulate_command(sim);
  } catch (const std::exception& ex) {
    std::fprintf(stderr, "safehands: error: %s\n", ex.what());
    return 2;
  }
}

}  // namespace safehands::tools
