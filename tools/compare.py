#!/usr/bin/python3
"""The paper's comparison: every task x algorithm x seed at one env-step budget.

    tools/compare.py [--budget STEPS] [--seeds 1 2 3] [--tasks ...] [--algos ...]
                     [--runs runs/compare] [--out docs/results] [--safehands build/tools/safehands]

Each run is `safehands train --task T --algo A --seed S --iterations I --run-dir RUNS/T/A/seed-S`
with I = ceil(budget / (rollout x num_envs)) from configs/ (so every algorithm gets the same
env-steps; HAPPO's rollout is 75 steps, the others' 8). Finished runs are kept and skipped when
the script is run again. Then, per task, tools/plot.py draws OUT/<task>.png, and OUT/README.md
gets the commands, the budget, the wall time, a table of the final return, per-agent cost and success rate
(mean and std over seeds of each run's last 20% of logged episodes) and, per task, whether the
runs support the paper's claims: MACPAO at or under the cost limit; MACPAO's return above
MAPPO-L's and MACPO's; HAPPO over the limit.
"""
import argparse
import csv
import math
import os
import re
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TASKS = ["hand_over", "close_door", "open_pen_cap", "close_pen_cap"]
ALGOS = ["macpao", "mappo_l", "macpo", "happo"]
# Debian's interpreter, which has python3-matplotlib (tools/setup.sh installs it)
PYTHON = "/usr/bin/python3" if os.path.exists("/usr/bin/python3") else sys.executable
LABELS = {"macpao": "MACPAO", "mappo_l": "MAPPO-L", "macpo": "MACPO", "happo": "HAPPO"}


def config_value(path, key, default):
    with open(path) as f:
        for line in f:
            m = re.match(rf"\s*{key}:\s*([^#\s]+)", line)
            if m:
                return m.group(1)
    return default


def iterations_for(task, algo, budget):
    rollout = int(config_value(os.path.join(ROOT, "configs/algos", algo + ".yaml"), "rollout", 8))
    envs = int(config_value(os.path.join(ROOT, "configs/tasks", task + ".yaml"), "num_envs", 256))
    return max(1, math.ceil(budget / (rollout * envs))), rollout * envs


def rows(run):
    path = os.path.join(run, "progress.csv")
    if not os.path.exists(path):
        return []
    with open(path) as f:
        return list(csv.DictReader(f))


def final_window(run):
    """Mean return, per-agent cost and success rate over the last 20% of the rows with finished episodes."""
    ep = [r for r in rows(run) if r["ep_ret"] != ""]
    if not ep:
        return None
    tail = ep[-max(1, len(ep) // 5):]
    mean = lambda k: sum(float(r[k]) for r in tail) / len(tail)  # noqa: E731
    return mean("ep_ret"), mean("ep_cost_0"), mean("ep_cost_1"), mean("success_rate")


def mean_std(xs):
    m = sum(xs) / len(xs)
    return m, math.sqrt(sum((x - m) ** 2 for x in xs) / len(xs))


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--budget", type=int, default=100_000, help="env-steps per run")
    p.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    p.add_argument("--tasks", nargs="+", default=TASKS)
    p.add_argument("--algos", nargs="+", default=ALGOS)
    p.add_argument("--runs", default=os.path.join(ROOT, "runs/compare"))
    p.add_argument("--out", default=os.path.join(ROOT, "docs/results"))
    p.add_argument("--safehands", default=os.path.join(ROOT, "build/tools/safehands"))
    a = p.parse_args()
    os.makedirs(a.out, exist_ok=True)

    commands, wall = [], {}
    for task in a.tasks:
        for algo in a.algos:
            iters, per_iter = iterations_for(task, algo, a.budget)
            for seed in a.seeds:
                run = os.path.join(a.runs, task, algo, f"seed-{seed}")
                cmd = [a.safehands, "train", "--task", task, "--algo", algo, "--seed", str(seed),
                       "--iterations", str(iters), "--run-dir", run, "--set", "status_seconds=60"]
                commands.append(" ".join(os.path.relpath(c, ROOT) if c.startswith(ROOT) else c for c in cmd))
                if len(rows(run)) >= iters:
                    continue
                if os.path.exists(run):
                    cmd = [a.safehands, "train", "--resume", run, "--iterations", str(iters)]
                t0 = time.time()
                print(f"{task} {algo} seed {seed}: {iters} iterations of {per_iter} env-steps", flush=True)
                subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
                wall[(task, algo, seed)] = time.time() - t0

    total_wall = 0.0
    for task in a.tasks:
        for algo in a.algos:
            for seed in a.seeds:
                r = rows(os.path.join(a.runs, task, algo, f"seed-{seed}"))
                if r:
                    total_wall += float(r[-1]["wall_seconds"])

    lines = ["# The paper's comparison at a small CPU budget", "",
             f"Budget: {a.budget:,} env-steps per run (the paper: 1e8, {1e8 / a.budget:,.0f} times more), "
             f"seeds {' '.join(map(str, a.seeds))}, the default configs (configs/), CPU default network 3 x 128. "
             f"Training wall time of all runs together: {total_wall / 60:.1f} min on this machine "
             f"({os.cpu_count()} cores). Produced by:", "", "```",
             f"tools/compare.py --budget {a.budget} --seeds {' '.join(map(str, a.seeds))}", "```", "",
             "which ran, for each task, algorithm and seed:", "", "```"] + commands[:4] + ["...", "```", "",
             "Final values: each run's mean over its last 20% of logged iterations with finished episodes "
             "(stochastic policy, as the training curves), then mean +- std over seeds.", ""]
    claims = []
    for task in a.tasks:
        runs = [os.path.join(a.runs, task, algo, f"seed-{s}") for algo in a.algos for s in a.seeds]
        subprocess.run([PYTHON, os.path.join(ROOT, "tools/plot.py"), *runs, "--out",
                        os.path.join(a.out, task + ".png"), "--title", f"{task} ({a.budget:,} env-steps per run)"],
                       check=True, stdout=subprocess.DEVNULL)
        limit = float(config_value(os.path.join(ROOT, "configs/algos/macpao.yaml"), "cost_limit", 25))
        lines += [f"## {task}", "", f"![{task}]({task}.png)", "",
                  "| algorithm | return | cost agent 0 | cost agent 1 | both within d = %g | success |" % limit,
                  "|---|---|---|---|---|---|"]
        summary = {}
        for algo in a.algos:
            finals = [final_window(os.path.join(a.runs, task, algo, f"seed-{s}")) for s in a.seeds]
            finals = [f for f in finals if f]
            if not finals:
                continue
            ret, c0, c1, success = (mean_std([f[i] for f in finals]) for i in range(4))
            summary[algo] = (ret[0], c0[0], c1[0])
            ok = "yes" if c0[0] <= limit and c1[0] <= limit else "no"
            lines.append(f"| {LABELS[algo]} | {ret[0]:.3f} +- {ret[1]:.3f} | {c0[0]:.2f} +- {c0[1]:.2f} | "
                         f"{c1[0]:.2f} +- {c1[1]:.2f} | {ok} | {100 * success[0]:.0f}% +- {100 * success[1]:.0f}% |")
        lines.append("")
        if all(k in summary for k in ALGOS):
            m = summary["macpao"]
            claims.append((task, m[1] <= limit and m[2] <= limit,
                           m[0] > summary["mappo_l"][0] and m[0] > summary["macpo"][0],
                           summary["happo"][1] > limit or summary["happo"][2] > limit))
    yn = lambda b: "supported" if b else "not supported"  # noqa: E731
    lines += ["## The paper's claims against these runs", "",
              "| task | MACPAO at or under the limit | MACPAO return above MAPPO-L and MACPO | HAPPO violates |",
              "|---|---|---|---|"]
    lines += [f"| {t} | {yn(a1)} | {yn(a2)} | {yn(a3)} |" for t, a1, a2, a3 in claims]
    lines += ["", "At this budget the runs test the pipeline and the early phase of learning, not the paper's "
              "asymptotic results; a claim marked supported here is weak evidence, one marked not supported "
              "is not a refutation. Where every algorithm is over the limit (Hand Over starts at about 74 "
              "cost-steps of 75, docs/design.md §5.5), \"HAPPO violates\" says nothing about HAPPO; where every "
              "algorithm is under it, the constraint is not yet binding. Longer runs: the README's main job "
              "(MACPAO on Hand Over, 2.46 M env-steps, [figure](" +
              os.path.relpath(os.path.join(ROOT, "docs/results/main_job_hand_over_macpao.png"), a.out) +
              ")) and the runs of [the multiplier study](" +
              os.path.relpath(os.path.join(ROOT, "docs/results/lambda/README.md"), a.out) +
              ") (MACPAO and MAPPO-L on Hand Over and Close the Door, 2.5 M env-steps each).", ""]
    with open(os.path.join(a.out, "README.md"), "w") as f:
        f.write("\n".join(lines))
    print(f"wrote {a.out}/README.md and the figures")


if __name__ == "__main__":
    main()
