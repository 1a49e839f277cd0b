#!/usr/bin/python3
"""Writes docs/performance.md from the benchmark suites' JSON (Google Benchmark's output, as
tools/benchmarks.sh writes it into docs/performance/): one table per suite with the machine,
the date and the command that produced it. Every figure in the page comes from those files, so
re-running the benchmarks and this script updates it.

   tools/perf_report.py [--json-dir docs/performance] [--out docs/performance.md]
"""
import argparse
import json
import pathlib
import re
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent

# Per suite: its title, what it measures, and the columns of its table: (header, function of a
# benchmark record giving the cell, or None to leave it empty).


def rate(b, key="items_per_second", unit=1e3, suffix=" K"):
    v = b.get(key)
    return None if v is None else f"{v / unit:.1f}{suffix}"


def num(key, fmt="{:.2f}", scale=1.0):
    def cell(b):
        v = b.get(key)
        return None if v is None else fmt.format(v * scale)
    return cell


def name_part(i):
    return lambda b: b["name"].split("/")[i] if len(b["name"].split("/")) > i else None


def learner_name(b):
    """The benchmark's name with its GEMM backend argument spelled out (0 oneDNN, 1 Eigen, 2 oneDNN bf16)."""
    name = re.sub(r"/min_time:[0-9.]+|/iterations:1|/real_time", "", b["name"])
    name = re.sub(r"(onednn0_eigen1|gemm):0|(?<=/)0$", "oneDNN", name)
    name = re.sub(r"(onednn0_eigen1|gemm):1|(?<=/)1$", "Eigen", name)
    name = re.sub(r"gemm:2|(?<=/)2$", "oneDNN bf16", name)
    return name.replace("/128/", "/hidden:128/")


def time_ms(b):
    unit = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[b.get("time_unit", "ns")]
    ms = b['real_time'] * unit
    return f"{ms * 1e3:.3g} us" if ms < 1 else f"{ms:.3g} ms"


SUITES = [
    ("engine", "Smooth dynamics (engine_bench)",
     "Two 24-DoF hand trees on fixed bases and a free egg (bench/fixtures), nv = 54, 40 position "
     "drives, contacts off. MuJoCo 2.2.2's mj_step on the same exported model is timed on one core "
     "just before and after each of our runs; the ratio is ours per core over MuJoCo per core.",
     [("benchmark", lambda b: b["name"].split("/real_time")[0]),
      ("env-steps/s", lambda b: rate(b, unit=1e6, suffix=" M")),
      ("threads", num("threads", "{:.0f}")),
      ("MuJoCo steps/s alongside", lambda b: rate(b, "mujoco_steps_per_s")),
      ("per core vs MuJoCo", num("ratio_vs_mujoco", "{:.1f}x")),
      ("KB per env", num("bytes_per_env", "{:.1f}", 1 / 1024))]),
    ("contact", "Full step with contacts (contact_bench)",
     "A palm box with five 3-link capsule fingers (15 PD hinges) closed around a free ball, nv = 21. "
     "MuJoCo 2.2.2 on the same scene exported with its contacts (Newton solver, elliptic cone). Rows, "
     "sweeps and the residual (the solver's largest row velocity error at its final impulses) of env 0.",
     [("benchmark", lambda b: b["name"].split("/real_time")[0]),
      ("env-steps/s", rate),
      ("per core vs MuJoCo", num("ratio_vs_mujoco", "{:.1f}x")),
      ("contacts", num("contacts", "{:.1f}")),
      ("rows", num("rows_env0", "{:.1f}")),
      ("sweeps", num("sweeps_env0", "{:.1f}")),
      ("residual mm/s", num("residual_env0", "{:.2f}", 1e3))]),
    ("env", "Task environments (env_bench)",
     "Random actions at the reference env counts, 60 Hz control (2 physics steps per env-step). "
     "Contacts, solver rows, Gauss-Seidel sweeps and the solver's residual (its largest row velocity "
     "error at the final impulses) per env and physics step. MuJoCo 2.2.2 steps the same task scene "
     "(exported with its contacts; for the floating hands, gravity cancelled by a force and PhysX's link "
     "damping as joint damping, bench/env_bench.cpp) alongside, on one core, one env with random actions; "
     "its contacts, constraint rows (elliptic cones: a contact with friction is 3 rows) and Newton iterations "
     "per physics step (default tolerance 1e-8) beside ours. *Lane-batched PGS useful share*: of the Gauss-Seidel work a solver "
     "batched across envs in SIMD lanes would do (each group of 8 or 16 envs padded to its largest row count and run for "
     "its largest env's sweeps, a sweep costing rows^2), the share our per-env solves need; *by rows*: envs first "
     "ordered by row count. Memory that grows with the "
     "env count, per env: physics state, contact lists, the env's buffers.",
     [("task", name_part(1)), ("envs", name_part(2)), ("threads", name_part(3)),
      ("env-steps/s", rate),
      ("physics share", num("physics_share", "{:.0%}")),
      ("contacts", num("contacts", "{:.1f}")),
      ("rows", num("rows", "{:.1f}")),
      ("sweeps", num("sweeps", "{:.1f}")),
      ("residual mm/s", num("residual", "{:.2f}", 1e3)),
      ("MuJoCo env-steps/s", lambda b: rate(b, "mujoco_steps_per_s")),
      ("MuJoCo contacts / rows / Newton iterations",
       lambda b: None if "mujoco_iterations" not in b else
       "{:.1f} / {:.1f} / {:.1f}".format(b["mujoco_contacts"], b["mujoco_rows"], b["mujoco_iterations"])),
      ("per core vs MuJoCo", num("ratio_vs_mujoco", "{:.1f}x")),
      ("lane-batched PGS useful share: 8 / 16 lanes / 8 by rows",
       lambda b: None if "pgs_lane_share_8" not in b else
       "{:.0%} / {:.0%} / {:.0%}".format(b["pgs_lane_share_8"], b["pgs_lane_share_16"], b["pgs_lane_share_8_by_rows"])),
      ("KB per env: physics / contacts / buffers",
       lambda b: None if "physics_bytes_per_env" not in b else
       "{:.1f} / {:.1f} / {:.1f}".format(*(b[k] / 1024 for k in
                                           ("physics_bytes_per_env", "contact_bytes_per_env", "buffer_bytes_per_env"))))]),
    ("learner", "Learner (learner_bench)",
     "Hand Over sizes (obs 211, state 398, 20 actions), 2,048 samples per agent; an update is the "
     "algorithm's full pass (5 epochs of actor and both critics as the reference). "
     "BM_HandOverIteration: a whole training iteration (256 envs x 8 steps) on 1 and 2 threads, and with 8,192 "
     "envs (65,536 samples per update, run in passes of network.max_batch = 4,096); *learner share "
     "at peak*: the share the update would still take if all its products ran at the backend's BM_GemmPeak rate "
     "(the bound on what faster layers can reach with this rollout). *KB per env*: what grows with the env "
     "count, by part: the env (physics, contacts, its buffers), the rollout buffer, the networks' batch buffers "
     "and the agents' batch arrays, the update's per-sample workspace; *peak resident*: the benchmark "
     "process's high-water mark after the iteration (earlier benchmarks' memory included).",
     [("benchmark", learner_name),
      ("time", time_ms),
      ("GFLOP/s", num("gflops", "{:.0f}")),
      ("share of peak", num("fraction_of_peak", "{:.0%}")),
      ("samples/s per agent", lambda b: rate(b, "samples_per_s_per_agent")),
      ("env-steps/s", lambda b: rate(b, "env_steps_per_s")),
      ("learner share", num("learner_share", "{:.0%}")),
      ("learner share at peak", num("learner_share_at_peak", "{:.0%}")),
      ("rollout ms", num("rollout_ms", "{:.1f}")),
      ("update ms", num("update_ms", "{:.1f}")),
      ("KB per env: env / rollout / networks / update",
       lambda b: None if "env_kb_per_env" not in b else
       "{:.1f} / {:.1f} / {:.1f} / {:.1f}".format(*(b[k] for k in ("env_kb_per_env", "rollout_kb_per_env",
                                                                    "network_kb_per_env", "update_kb_per_env")))),
      ("peak resident MB", num("peak_resident_mb", "{:.0f}"))]),
    ("mpi", "Data-parallel ranks (bench/mpi_bench.py)",
     "One training job (Hand Over, MACPAO, 256 envs x 8 steps per iteration) as one process on one "
     "and on two threads, and as two MPI ranks of 128 envs on one thread each (mpirun --bind-to core), "
     "alternated; env-steps/s with the learner in the loop (the best round's median iteration), and "
     "what the ranks' reductions move and cost per iteration on rank 0.",
     [("setup", lambda b: b["name"]),
      ("env-steps/s", lambda b: rate(b, "env_steps_per_s")),
      ("vs 1 thread", num("over_one_thread", "{:.2f}x")),
      ("reductions per iteration", num("reductions_per_iteration", "{:.0f}")),
      ("MB reduced per iteration", num("reduced_mb_per_iteration", "{:.1f}")),
      ("ms reducing per iteration", num("reduce_ms_per_iteration", "{:.1f}"))]),
    ("python", "Python module (bench/python_bench.py)",
     "A numpy step loop with random actions (pre-drawn) through the safehands module against env_bench's "
     "C++ loop on the same task, env count and threads, alternated in one run.",
     [("task / envs / threads / pair", lambda b: b["name"]),
      ("C++ env-steps/s", lambda b: rate(b, "cpp_env_steps_per_s")),
      ("Python env-steps/s", lambda b: rate(b, "python_env_steps_per_s")),
      ("Python / C++", num("python_over_cpp", "{:.1%}"))]),
]


def table(records, columns):
    rows = []
    for b in records:
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
            continue
        cells = [col(b) for _, col in columns]
        rows.append(["" if c is None else str(c) for c in cells])
    keep = [i for i in range(len(columns)) if any(r[i] for r in rows)]  # drop empty columns
    out = ["| " + " | ".join(columns[i][0] for i in keep) + " |", "|" + "---|" * len(keep)]
    out += ["| " + " | ".join(r[i] for i in keep) + " |" for r in rows]
    return "\n".join(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--json-dir", default=str(ROOT / "docs" / "performance"))
    ap.add_argument("--out", default=str(ROOT / "docs" / "performance.md"))
    args = ap.parse_args()
    jdir = pathlib.Path(args.json_dir)
    parts = ["# Measured performance",
             "",
             "Generated by `tools/perf_report.py` from the benchmarks' JSON in "
             f"`{jdir.relative_to(ROOT) if jdir.is_relative_to(ROOT) else jdir}/`, which "
             "`tools/benchmarks.sh` writes (it builds Release, runs each suite alone on a quiet machine "
             "and then this script). Ratios are measured side by side in one run; figures on the "
             "shared machine these were taken on move by 10-30% from hour to hour.",
             ""]
    found = 0
    for key, title, what, columns in SUITES:
        path = jdir / f"{key}.json"
        if not path.exists():
            continue
        found += 1
        data = json.loads(path.read_text())
        ctx = data.get("context", {})
        command = data.get("safehands_command", ctx.get("executable", "?"))
        cpu = data.get("safehands_cpu", "")
        parts += [f"## {title}", "", what, "",
                  f"Machine: {cpu or ctx.get('host_name', '?')}, {ctx.get('num_cpus', '?')} cores at "
                  f"{ctx.get('mhz_per_cpu', '?')} MHz; {ctx.get('date', '?')}; "
                  f"{data.get('safehands_build', 'build unknown')}; command `{command}`.", "",
                  table(data["benchmarks"], columns), ""]
    if not found:
        sys.exit(f"no benchmark JSON in {jdir} (run tools/benchmarks.sh)")
    pathlib.Path(args.out).write_text("\n".join(parts))
    print(f"wrote {args.out} from {found} suites")


if __name__ == "__main__":
    main()
