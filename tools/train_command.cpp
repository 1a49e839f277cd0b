// safehands train: resolve the config, prepare (or reopen) the run directory, train, and keep
// the run's records: progress.csv, TensorBoard scalars, checkpoints, curves.png and a status
// line. Ctrl-C finishes the current iteration, writes the latest checkpoint and exits (130);
// a second Ctrl-C kills at once.
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <tuple>

#include "engine/parallel.hpp"
#include "rl/checkpoint.hpp"
#include "rl/communicator.hpp"
#ifdef SAFEHANDS_HAVE_MPI
#include "rl/mpi_communicator.hpp"
#endif
#include "rl/finite_check.hpp"
#include "rl/task_env.hpp"
#include "tools/commands.hpp"
#include "tools/curves.hpp"
#include "tools/progress.hpp"
#include "tools/run_config.hpp"
#include "tools/run_dir.hpp"
#include "tools/tensorboard.hpp"

namespace safehands::tools {

namespace {

namespace fs = std::filesystem;

volatile std::sig_atomic_t g_interrupted = 0;
extern "C" void on_interrupt(int) {
  g_interrupted = 1;
  std::signal(SIGINT, SIG_DFL);  // a second Ctrl-C ends the process at once
}

constexpr int kLatestEvery = 10;    // iterations between rewrites of checkpoints/latest.ckpt
constexpr size_t kBestWindow = 20;  // "best" judges the mean of the last 20 iterations with episodes

RunConfig resolve(const TrainOptions& o, std::string& dir, bool& resuming) {
  RunConfig cfg;
  resuming = !o.resume.empty();
  if (resuming) {
    dir = o.resume;
    check_run_dir(dir);
    if (!o.config_files.empty() || !o.sets.empty() || o.num_envs || o.seed)
      throw std::invalid_argument("--resume continues " + dir +
                                  " with its own config.yaml; only --iterations and --threads may change");
    apply_yaml_file(cfg, dir + "/config.yaml");
  } else {
    cfg = default_config(o.task, o.algo);
    // a flag and a --set of the same key would leave one of them silently unused
    for (const auto& [flag, key, given] : {std::tuple{"--num-envs", "env.num_envs", bool(o.num_envs)},
                                           std::tuple{"--seed", "seed", bool(o.seed)},
                                           std::tuple{"--iterations", "iterations", bool(o.iterations)},
                                           std::tuple{"--threads", "threads", bool(o.threads)}})
      for (const std::string& s : o.sets)
        if (given && s.rfind(std::string(key) + "=", 0) == 0)
          throw std::invalid_argument(std::string("give ") + flag + " or --set " + key + ", not both");
    for (const std::string& f : o.config_files) apply_yaml_file(cfg, f);
    for (const std::string& s : o.sets) apply_override(cfg, s);
    if (o.num_envs) set_key(cfg, "env.num_envs", std::to_string(*o.num_envs), "--num-envs");
    if (o.seed) set_key(cfg, "seed", std::to_string(*o.seed), "--seed");
    if (cfg.task != o.task || cfg.algo != o.algo)
      throw std::invalid_argument("the task and algorithm are chosen with --task and --algo, not in a config file or --set");
  }
  if (o.iterations) set_key(cfg, "iterations", std::to_string(*o.iterations), "--iterations");
  if (o.threads) set_key(cfg, "threads", std::to_string(*o.threads), "--threads");
  if (!resuming) {
    dir = o.run_dir.empty() ? default_run_dir(o.runs_root, cfg.task, cfg.algo, cfg.seed) : o.run_dir;
    check_new_run_dir(dir);  // created once the config is known to fit (train_command)
  }
  return cfg;
}

// Settings a resumed run may change: they alter how long it runs and what it prints, not what
// it computes.
bool may_change_on_resume(const std::string& key) {
  return key == "iterations" || key == "threads" || key == "status_seconds" || key == "checkpoint_every";
}

// The run section of a checkpoint: what the training command itself needs to continue its
// records exactly (rl/checkpoint.hpp stores it unread).
struct RunSection {
  std::string config;   // the resolved config the run trained with (to_yaml)
  double wall_seconds = 0;  // training time before this checkpoint, over all sessions
};

std::vector<std::uint8_t> run_section(const RunSection& r, const BestTracker& best) {
  ArchiveWriter w;
  w.string(r.config);
  w.value(r.wall_seconds);
  best.save_state(w);
  return w.bytes;
}

RunSection load_run_section(const rl::Checkpoint& c, const std::string& path, BestTracker& best) {
  ArchiveReader in(c.run, "checkpoint " + path + " (run section)");
  RunSection r;
  r.config = in.string("config");
  r.wall_seconds = in.value<double>("wall seconds");
  best.load_state(in);
  if (in.remaining() != 0) in.fail("trailing bytes");
  return r;
}

// A resumed run must compute what the interrupted one would have: every other key as trained.
void check_unchanged(const RunConfig& now, const std::string& trained_yaml, const std::string& dir) {
  RunConfig trained;
  apply_yaml_text(trained, trained_yaml, "the config stored in the checkpoint");
  std::string changed;
  for (const ConfigKey& k : config_keys())
    if (!may_change_on_resume(k.name) && k.get(now) != k.get(trained))
      changed += "\n  " + k.name + ": " + k.get(now) + " in config.yaml, " + k.get(trained) + " in the checkpoint";
  if (!changed.empty())
    throw std::invalid_argument(dir + "/config.yaml differs from the config the run was trained with:" + changed +
                                "\na resumed run continues exactly; only iterations, threads, status_seconds and "
                                "checkpoint_every may change (start a new run to change the others)");
}

// A config whose learner would not fit in the memory available is refused before any of it is
// allocated or a run directory is made.
void check_memory(const TaskEnv& env, const RunConfig& cfg) {
  const double need = rl::estimated_learner_bytes(env.num_envs(), env.obs_dim(), env.state_dim(), env.act_dim(),
                                                  cfg.train_config());
  const double available = available_memory_bytes();
  if (available > 0 && need > available) {
    char b[512];
    std::snprintf(b, sizeof(b),
                  "the learner would need about %.1f GiB for train.rollout %d x env.num_envs %d with "
                  "network.hidden %d x network.blocks %d; this machine has %.1f GiB available: lower one of them",
                  need / 1073741824.0, cfg.train.rollout, cfg.env.num_envs, cfg.train.network.hidden,
                  cfg.train.network.blocks, available / 1073741824.0);
    throw std::invalid_argument(b);
  }
}

// The config and run directory rank 0 resolved, on every rank: the other ranks read no file,
// so a data-parallel run needs no shared file system for its config.
void share_config(const rl::Communicator& comm, RunConfig& cfg, std::string& text, std::string& dir, bool& resuming) {
  if (comm.size() == 1) return;
  ArchiveWriter w;
  if (comm.rank() == 0) w.string(text), w.string(dir), w.value<std::uint8_t>(resuming);
  comm.broadcast(w.bytes, 0);
  if (comm.rank() == 0) return;
  ArchiveReader in(w.bytes, "the config broadcast by rank 0");
  text = in.string("config");
  dir = in.string("run directory");
  resuming = in.value<std::uint8_t>("resuming") != 0;
  cfg = RunConfig{};
  apply_yaml_text(cfg, text, "rank 0's resolved config");
}

// The checkpoint a resume continues from: rank 0 picks it, reads and verifies it, and sends its
// bytes to the other ranks, which verify them in turn (and take their own sections).
rl::Checkpoint read_resume_checkpoint(const rl::Communicator& comm, const std::string& dir, std::string& path) {
  const auto parse = [](const std::string& bytes, const std::string& file) {
    return rl::parse_checkpoint(std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()), file);
  };
  std::string bytes;
  rl::Checkpoint ckpt;
  if (comm.rank() == 0) {
    const std::string latest = (fs::path(dir) / "checkpoints" / "latest.ckpt").string();
    // latest is read once: it is what a resume continues from unless a numbered one is newer
    long latest_iteration = -1;
    if (fs::exists(latest)) {
      bytes = rl::read_checkpoint_bytes(latest);
      ckpt = parse(bytes, latest);
      latest_iteration = ckpt.info.iteration;
    }
    path = resume_checkpoint_path(dir, latest_iteration);
    if (path != latest) {
      std::printf("%s is newer than checkpoints/latest.ckpt (%s): resuming from it\n", path.c_str(),
                  latest_iteration >= 0 ? ("iteration " + std::to_string(latest_iteration)).c_str() : "missing");
      bytes = rl::read_checkpoint_bytes(path);
      ckpt = parse(bytes, path);
    }
  }
  if (comm.size() == 1) return ckpt;
  ArchiveWriter w;
  if (comm.rank() == 0) w.string(path), w.string(bytes);
  comm.broadcast(w.bytes, 0);
  if (comm.rank() == 0) return ckpt;
  ArchiveReader in(w.bytes, "the checkpoint broadcast by rank 0");
  path = in.string("checkpoint path");
  return parse(in.string("checkpoint"), path);
}

std::unique_ptr<rl::Communicator> make_communicator() {
#ifdef SAFEHANDS_HAVE_MPI
  if (rl::launched_by_mpi()) return std::make_unique<rl::MpiCommunicator>();
#else
  if (rl::launched_by_mpi())
    throw std::runtime_error("started by mpirun, but this build has no MPI (install libopenmpi-dev and rebuild)");
#endif
  return std::make_unique<rl::Communicator>();
}

// What the ranks' reductions cost, per iteration, on rank 0 (nothing for one process).
void print_reduction_cost(const rl::Communicator& comm, long iterations) {
#ifdef SAFEHANDS_HAVE_MPI
  const auto* mpi = dynamic_cast<const rl::MpiCommunicator*>(&comm);
  if (!mpi || comm.size() == 1 || comm.rank() != 0 || iterations <= 0) return;
  std::printf("%d ranks: %.0f reductions, %.2f MB reduced and %.1f ms spent reducing per iteration (rank 0)\n",
              comm.size(), double(mpi->reductions) / iterations, mpi->reduced_bytes / iterations / 1e6,
              1e3 * mpi->reduce_seconds / iterations);
#else
  (void)comm, (void)iterations;
#endif
}

int train(const TrainOptions& o, const rl::Communicator& comm) {
  const bool root = comm.rank() == 0;  // rank 0 reads and writes the run directory
  std::string dir, config_text;
  bool resuming = false;
  RunConfig cfg;
  if (root) {
    cfg = resolve(o, dir, resuming);
    config_text = to_yaml(cfg);
  }
  share_config(comm, cfg, config_text, dir, resuming);
  if (cfg.threads > 0) set_engine_threads(cfg.threads);
  if (root) {
    std::printf("%s run %s\n", resuming ? "resuming" : "new", dir.c_str());
    if (comm.size() > 1) std::printf("%d ranks of %d envs each, %d thread(s) per rank\n", comm.size(), cfg.env.num_envs, engine_threads());
    std::printf("resolved config:\n%s", config_text.c_str());
  }

  EnvConfig env_config = cfg.env_config();
  env_config.first_env = std::uint64_t(comm.rank()) * env_config.num_envs;
  auto env = make_env(task_from_name(cfg.task), env_config);
  TaskEnv adapter(*env);
  check_memory(adapter, cfg);
  if (root && !resuming) create_run_dir(dir);
  std::optional<RunLock> lock;
  if (root) lock.emplace(dir);
  rl::Trainer trainer(adapter, cfg.train_config(), comm);
  BestTracker best(kBestWindow, cfg.train.cost_limit);  // on every rank: the ranks write best.ckpt together
  RunSection run{config_text, 0};
  if (resuming) {
    std::string path;
    const rl::Checkpoint ckpt = read_resume_checkpoint(comm, dir, path);
    const RunSection trained = load_run_section(ckpt, path, best);
    check_unchanged(cfg, trained.config, dir);
    rl::restore_trainer(ckpt, path, trainer, cfg.task);
    run.config = trained.config;
    run.wall_seconds = trained.wall_seconds;
    if (root) {
      if (const int n = remove_stale_temporaries(dir))
        std::printf("removed %d unfinished checkpoint file(s) (*.tmp) of an earlier process\n", n);
      record_resume(dir, o.command_line, trainer.iteration());
      std::printf("resumed from %s at iteration %ld\n", path.c_str(), trainer.iteration());
    }
  } else if (root) {
    write_file_atomically(dir + "/config.yaml", config_text);
    write_meta(dir, engine_threads(), comm.size(), o.command_line);
  }
  const long steps_per_iteration = long(cfg.train.rollout) * cfg.env.num_envs * comm.size();
  std::optional<ProgressCsv> csv;
  std::optional<EventWriter> events;
  std::optional<StatusLine> status;
  if (root) {
    csv.emplace(dir + "/progress.csv", trainer.iteration());
    events.emplace(dir, resuming ? (trainer.iteration() + 1) * steps_per_iteration : -1);
    const rl::Algorithm algorithm = cfg.train_config().algorithm;
    status.emplace(cfg.status_seconds, cfg.iterations, trainer.iteration(),
                   algorithm == rl::Algorithm::kMappoL || algorithm == rl::Algorithm::kMacpao);
  }
  const auto write_checkpoint_as = [&](const std::string& stem) {  // every rank: rank 0 gathers and writes
    rl::write_checkpoint(dir + "/checkpoints/" + stem + ".ckpt", trainer, cfg.task, run_section(run, best));
  };

  g_interrupted = 0;
  std::signal(SIGINT, on_interrupt);
  const auto t0 = std::chrono::steady_clock::now();
  const double wall_before = run.wall_seconds;
  const long first_iteration = trainer.iteration();
  bool interrupted = false;
  long last_checkpoint = trainer.iteration();
  while (trainer.iteration() < cfg.iterations) {
    rl::IterationStats s;
    try {
      s = trainer.iterate();
    } catch (const rl::NonFiniteError& e) {
      // nothing of the broken iteration is written: progress.csv and the checkpoints end before it
      throw std::runtime_error(dir + ": training stopped: " + e.what() +
                               (last_checkpoint > 0 ? "; checkpoints/latest.ckpt (iteration " + std::to_string(last_checkpoint) +
                                                          ") is the last good state"
                                                    : "; no checkpoint was written"));
    }
    const long done = trainer.iteration(), env_steps = done * steps_per_iteration;
    run.wall_seconds = wall_before + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (comm.size() > 1) run.wall_seconds = comm.average(run.wall_seconds);  // the same run section on every rank
    if (root) {
      csv->append(s, env_steps, run.wall_seconds);
      events->scalars(env_steps, tensorboard_scalars(s));
      status->update(s, done, env_steps);
    }
    best.add(s);
    double stop = g_interrupted != 0 ? 1 : 0;  // the ranks stop together: any rank's Ctrl-C stops all
    comm.sum(&stop, 1);
    interrupted = stop > 0;
    // best is judged every kLatestEvery iterations, never at an interruption or a run's
    // end between them, so an interrupted and resumed run judges where a straight one does
    const bool judge = done % kLatestEvery == 0;
    if (judge) trainer.check_ranks_agree();
    if (judge || done == cfg.iterations || interrupted) {
      if (judge && best.improved()) {  // best first: a crash between the two leaves latest behind it
        write_checkpoint_as("best");
        if (root) best.save(dir + "/checkpoints/best.json", done);
      }
      write_checkpoint_as("latest");
      last_checkpoint = done;
    }
    if (cfg.checkpoint_every > 0 && done % cfg.checkpoint_every == 0) write_checkpoint_as(iteration_stem(done));
    if (interrupted) break;
  }
  std::signal(SIGINT, SIG_DFL);
  if (!root) return interrupted ? 130 : 0;
  status->finish();
  print_reduction_cost(comm, trainer.iteration() - first_iteration);
  write_curves_png(dir + "/curves.png", read_curve(dir + "/progress.csv"), cfg.train.cost_limit);
  if (interrupted) {
    std::printf("interrupted at iteration %ld: wrote %s/checkpoints/latest.ckpt; continue with\n"
                "  %ssafehands train --resume %s\n",
                trainer.iteration(), dir.c_str(),
                comm.size() > 1 ? ("mpirun -np " + std::to_string(comm.size()) + " ").c_str() : "", dir.c_str());
    return 130;
  }
  std::printf("done: %ld iterations, %ld env-steps; wrote %s/{progress.csv,checkpoints/,events.out.*}\n"
              "curves: %s/curves.png\n",
              trainer.iteration(), trainer.iteration() * steps_per_iteration, dir.c_str(), dir.c_str());
  return 0;
}

}  // namespace

// Under mpirun every rank runs this: a rank that fails prints its error with its rank and ends
// the whole job (the others may be waiting for it in a reduction), never a hang.
int train_command(const TrainOptions& o) {
  const std::unique_ptr<rl::Communicator> comm = make_communicator();
  if (comm->size() == 1) return train(o, *comm);
  try {
    const int code = train(o, *comm);
    std::fflush(stdout);
    return code;
  } catch (const std::exception& e) {
    std::fflush(stdout);
    std::fprintf(stderr, "error: rank %d of %d: %s\n", comm->rank(), comm->size(), e.what());
    std::fflush(stderr);
    comm->abort(1);
  }
  return 1;  // not reached: abort ends the process
}

}  // namespace safehands::tools
