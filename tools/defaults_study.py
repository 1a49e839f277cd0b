#!/usr/bin/python3
"""The CPU defaults against the reference's settings: time-to-solve of MACPAO with the default
config and with each setting the reference runs differently, trained, evaluated and reported.

    tools/defaults_study.py [--runs runs/defaults] [--out RUNS/report] [--task hand_over]
                            [--budget 8000000] [--seeds 1 2 [VARIANT=S,S,...]] [--variants V ...]
                            [--threads N]
                            [--report-only] [--dry-run] [--safehands build/tools/safehands]

Each variant is a set of `safehands train` flags (VARIANTS below): the CPU default (256 envs x 8
steps, 3 x 128 networks), the reference's env count, the reference's width, and the reference
preset (configs/presets/reference.yaml: its width, its multiplier rule and every other learner
behaviour it keeps; the costs stay the paper's, as in the other variants) at the reference's env
count. `--seeds width_512=1` gives a variant seeds of its own (the expensive ones fewer).
`tools/compare.py` trains and evaluates each variant's
runs under RUNS/<variant>/ (resumable, bit for bit; a finished run is kept) with the same
env-step budget, so a variant with a larger batch makes fewer updates. The report, into OUT:
OUT/<task>.png and OUT/<task>_wall.png (return, success rate and each agent's cost against
env-steps and against wall-clock minutes, mean and spread over seeds), OUT/README.md (the command,
per variant its updates, wall-clock, time-to-solve, final training values and the evaluation of
its final checkpoints), and compact copies in OUT/runs/ from which `--runs OUT/runs --report-only`
redraws everything. Wall-clock minutes compare only when the runs had the machine to themselves.
"""
import argparse
import os
import shlex
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from study_runs import (SOLVE_SUCCESS, SOLVE_WINDOW, TASKS, RunSet, final, outcome_figure, per_name,  # noqa: E402
                        pooled_success, seed_list, spread, time_to_solve, within_share)

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# name: (what it is, the train flags that make it, colour)
VARIANTS = {
    "default": ("CPU default: 256 envs, width 128", [], "tab:red"),
    "envs_1024": ("1,024 envs (the reference's), width 128", ["--num-envs", "1024"], "tab:blue"),
    "width_512": ("256 envs, width 512 (the reference's)", ["--set", "network.hidden=512"], "tab:green"),
    # the preset's learner and network settings; the costs stay the paper's, which the other
    # variants and time-to-solve's limit are measured in (the preset's own are the code's)
    "reference": ("reference preset (costs as the paper), 1,024 envs",
                  ["--config", os.path.join(ROOT, "configs/presets/reference.yaml"), "--set", "env.cost=paper",
                   "--num-envs", "1024"], "tab:gray"),
}
ALGO = "macpao"
EVAL_EPISODES = 100  # per final checkpoint, passed to compare.py and looked up by it


def train(a, variant):
    cmd = [sys.executable, os.path.join(ROOT, "tools/compare.py"), "--runs", os.path.join(a.runs, variant), "--tasks",
           a.task, "--algos", ALGO, "--budget", str(a.budget), "--seeds", *map(str, a.seeds(variant)),
           "--safehands", a.safehands,
           "--eval-episodes", str(EVAL_EPISODES), *VARIANTS[variant][1]]
    if a.threads is not None:
        cmd += ["--threads", str(a.threads)]
    if a.dry_run:
        cmd.append("--dry-run")
    print(shlex.join(cmd), flush=True)
    subprocess.run(cmd, check=True)


def report(a, study):
    lines = ["# The CPU defaults against the reference's settings", "",
             "Produced by (the compact copies in `runs/` redraw it: add `--runs OUT/runs --report-only`):", "",
             "```", "tools/defaults_study.py " + shlex.join(sys.argv[1:]), "```", "",
             f"MACPAO on {a.task}, {a.budget / 1e6:g} M env-steps per run, every variant the same budget; each variant "
             "changes only the flags in its row. *Time-to-solve*: env-steps and wall-clock minutes at the end of the "
             f"first {SOLVE_WINDOW} consecutive iterations over whose episodes the success rate is >= "
             f"{SOLVE_SUCCESS:.0%} and each agent's mean episode cost within the limit (as tools/compare.py). Training "
             "values: each run's mean over the episodes of its last 20% of logged iterations; *within the limit*: the "
             "share of those iterations with both agents' costs within it. Evaluation: the final checkpoint, "
             f"{EVAL_EPISODES} episodes with mean actions on env seeds apart from training, success pooled over seeds "
             "with its standard error. Wall-clock is this machine's (two cores), with whatever else ran beside the runs.", "",
             f"![{a.task}]({a.task}.png)", "", f"![{a.task} against wall-clock]({a.task}_wall.png)", "",
             "| variant | flags | seeds | updates | wall-clock min | time-to-solve | return | success | cost agent 0 | "
             "cost agent 1 | within the limit | evaluation: success | evaluation: costs |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    runs_of, styles, limit = {}, {}, 25.0
    for variant in a.variants:
        label, flags, color = VARIANTS[variant]
        done, seeds, solves, evals, updates = [], [], [], [], set()
        for seed in a.seeds(variant):
            rel = f"{variant}/{a.task}/{ALGO}/seed-{seed}"
            rows, limit, iterations = study.load(rel)
            if not rows or not any(r["ep_ret"] != "" for r in rows):
                continue
            done.append(rows)
            finished = iterations is None or int(rows[-1]["iteration"]) + 1 >= iterations
            seeds.append(str(seed) if finished else f"{seed} (at {float(rows[-1]['env_steps']) / 1e6:.1f} M)")
            updates.add(len(rows))
            solves.append(time_to_solve(rows, limit))
            e = study.evaluation(rel, "latest", EVAL_EPISODES)
            if e:
                evals.append(e)
        if not done:
            continue
        runs_of[variant], styles[variant] = done, (label, color)
        solved = [s for s in solves if s]
        solve_cell = ", ".join(f"{s[0] / 1e6:.3g} M / {s[1] / 60:.1f} min" if s else "not within budget"
                               for s in solves)
        walls = [float(r[-1]["wall_seconds"]) / 60 for r in done if r[-1]["wall_seconds"] != ""]
        fin = {k: [final(r, k) for r in done] for k in ("ep_ret", "success_rate", "ep_cost_0", "ep_cost_1")}
        eval_cells = ["-", "-"]
        if evals:
            p, se, _ = pooled_success(evals)
            eval_cells = [f"{100 * p:.1f}% +- {100 * se:.1f}%",
                          f"{spread([e['cost_mean'][0] for e in evals], '{:.1f}')} / "
                          f"{spread([e['cost_mean'][1] for e in evals], '{:.1f}')}"]
        shown_flags = " ".join(os.path.relpath(f, ROOT) if os.path.isabs(f) else f for f in flags) or "(none)"
        lines.append(
            f"| {label} | `{shown_flags}` | {', '.join(seeds)} | {'/'.join(map(str, sorted(updates)))} | "
            f"{spread(walls, '{:.0f}')} | {len(solved)}/{len(solves)}: {solve_cell} | {spread(fin['ep_ret'], '{:.2f}')} | "
            f"{spread([100 * x for x in fin['success_rate']], '{:.0f}%')} | {spread(fin['ep_cost_0'], '{:.1f}')} | "
            f"{spread(fin['ep_cost_1'], '{:.1f}')} | {spread([100 * within_share(r, limit) for r in done], '{:.0f}%')} | "
            f"{eval_cells[0]} | {eval_cells[1]} |")
    lines.append("")
    if runs_of:
        outcome_figure(runs_of, styles, limit, "env_steps", "million env-steps", 1e-6,
                       os.path.join(a.out, f"{a.task}.png"), f"{a.task}: MACPAO with the CPU defaults and the reference's "
                       "settings, mean and spread over seeds")
        outcome_figure(runs_of, styles, limit, "wall_seconds", "wall-clock minutes", 1 / 60,
                       os.path.join(a.out, f"{a.task}_wall.png"), f"{a.task}: against wall-clock on this machine")
    study.write_readme(lines)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--runs", default=os.path.join(ROOT, "runs/defaults"))
    p.add_argument("--out", default=None, help="the report's folder (default RUNS/report)")
    p.add_argument("--task", default="hand_over", choices=TASKS)
    p.add_argument("--budget", type=int, default=8_000_000, help="env-steps per run")
    p.add_argument("--seeds", nargs="+", default=["1", "2"],
                   help="seeds, and VARIANT=S,S,... for a variant of its own")
    p.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    p.add_argument("--threads", type=int, default=None, help="threads per run (default: all cores)")
    p.add_argument("--report-only", action="store_true", help="report the runs as they are, without training")
    p.add_argument("--dry-run", action="store_true", help="print the commands that would run")
    p.add_argument("--safehands", default=os.path.join(ROOT, "build/tools/safehands"))
    a = p.parse_args()
    a.out = a.out or os.path.join(a.runs, "report")
    try:
        a.seeds = per_name(a.seeds, seed_list, "--seeds", list(VARIANTS), "variant")
    except ValueError as e:
        sys.exit(f"defaults_study.py: {e}")
    if a.budget < 1:
        sys.exit("defaults_study.py: --budget needs a positive number of env-steps")
    study = RunSet(a.runs, a.out)
    if not a.report_only:
        if study.compact:
            sys.exit("defaults_study.py: --runs is the report's compact copies: add --report-only")
        for variant in a.variants:
            train(a, variant)
        if a.dry_run:
            return
    os.makedirs(a.out, exist_ok=True)
    report(a, study)


if __name__ == "__main__":
    main()
