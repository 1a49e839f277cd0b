#!/usr/bin/python3
"""The Lagrange multiplier study: the learners before and after the learner-correctness fixes,
and the multiplier rules and rates tried, from their run directories.

    tools/lambda_study.py --runs DIR [--out docs/results/lambda] [--smooth N]

DIR holds run directories of `safehands train` laid out as
    DIR/before/<task>/<algo>/seed-<s>/   the learner before the fixes (its commit in meta.json)
    DIR/after/<task>/<algo>/seed-<s>/    the learner with the fixes and its default multiplier
    DIR/cand/<task>/<name>/              MACPAO seed 1 with another multiplier rule or rate
    DIR/pid/<task>/macpao/seed-<s>/      MACPAO with the PID rule chosen from the candidates
Missing or unfinished runs are drawn as far as they go and marked in the tables. Writes, per
task, OUT/<task>.png (return, each agent's episode cost against the limit, each agent's lambda;
before dashed, after solid) and OUT/<task>_candidates.png, a compact copy of each run's curves
(OUT/runs/<the run's path under DIR>.csv.gz, so the figures can be redrawn without the run
directories: pass --runs OUT/runs), and OUT/README.md with the tables.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from study_runs import (COLUMNS, RunSet, cost_free_share, draw, final, np, oscillation, panels, plt,  # noqa: E402
                        save, study_arguments, within_share)

TASKS = ["hand_over", "close_door"]
ALGOS = {"macpao": ("MACPAO", "tab:red"), "mappo_l": ("MAPPO-L", "tab:blue")}
PID_LABEL = "pid kp 0.1 ki 0.001 kd 0.05"


def main():
    a = study_arguments(__doc__, "docs/results/lambda")
    # the before binary looked its commit up at run time, outside any checkout: it is the intro's
    study = RunSet(a.runs, a.out, lambda rel, meta: meta.get("git_commit") or
                  ("63bcac3" if rel.startswith("before/") else "unknown"))
    load = study.load

    lines = ["# The Lagrange multipliers: before and after, and the rules tried", "",
             "Produced by `tools/lambda_study.py --runs DIR --out docs/results/lambda` from the run directories "
             "(the compact copies in `runs/` redraw it: `--runs docs/results/lambda/runs`). Each run: 2048 envs-steps "
             "per iteration (256 envs x rollout 8), about 2.5 M env-steps; *before* is the learner of commit "
             "63bcac3, with the task fixes but before the learner fixes (HAPPO's factor inside MAPPO-L's clip, "
             "time limits as terminal, no cost-advantage floor, the reference multiplier: SGD at 1e-5 after every "
             "actor step), *after* the learner with the fixes and the default multiplier (Adam on J_c - d at 0.035). "
             "Final values: mean over each run's last 20% of logged iterations with finished episodes, each weighted by its episodes. *Cost swing*: "
             "the std of an agent's 10-iteration moving average of episode cost over the second half of a run (how "
             "far the cost oscillates about the limit); *within the limit*: the share of the last 20% of iterations "
             "in which both agents' episode costs are within it.", ""]
    for task in TASKS:
        fig, axes = panels(f"{task}: before (dashed) and after (solid) the learner fixes")
        table = ["| algorithm | runs | return | cost agent 0 | cost agent 1 | lambda 0 | lambda 1 | success | "
                 "cost-free batches (agent 0 / 1) |", "|---|---|---|---|---|---|---|---|---|"]
        limit = 25.0
        for algo, (name, color) in ALGOS.items():
            for phase, style in (("before", "--"), ("after", "-")):
                runs, status = [], []
                for seed in (1, 2, 3):
                    rows, limit, iterations = load(f"{phase}/{task}/{algo}/seed-{seed}")
                    if rows:
                        runs.append(rows)
                        done = iterations is None or int(rows[-1]["iteration"]) + 1 >= iterations
                        status.append(f"s{seed}" + ("" if done else f" ({int(rows[-1]['iteration']) + 1} it)"))
                if not runs:
                    continue
                draw(axes, runs, f"{name} {phase}", color, style, a.smooth, limit)
                f = {k: np.mean([final(r, k) for r in runs]) for k in COLUMNS[3:9]}
                free = [np.mean([cost_free_share(r, g) for r in runs]) for g in (0, 1)]
                free_text = "-" if np.isnan(free[0]) else f"{100 * free[0]:.0f}% / {100 * free[1]:.0f}%"
                table.append(f"| {name} {phase} | {', '.join(status)} | {f['ep_ret']:.2f} | {f['ep_cost_0']:.1f} | "
                             f"{f['ep_cost_1']:.1f} | {f['lambda_0']:.3f} | {f['lambda_1']:.3f} | "
                             f"{100 * f['success_rate']:.0f}% | {free_text} |")
        save(fig, axes, os.path.join(a.out, f"{task}.png"))

        fig, axes = panels(f"{task}: MACPAO seed 1 with each multiplier rule")
        ctable = ["| multiplier | iterations | return | cost agent 0 | cost agent 1 | lambda 0 | lambda 1 | "
                  "cost swing (agent 0 / 1) | within the limit |", "|---|---|---|---|---|---|---|---|---|"]
        cands = [("after/{task}/macpao/seed-1", "adam 0.035 (default)")]
        cdir = os.path.join(a.runs, "cand", task)
        if os.path.isdir(cdir):
            for n in sorted(os.listdir(cdir)):
                n = n.removesuffix(".csv.gz")
                if os.path.isdir(os.path.join(cdir, n)) or os.path.exists(os.path.join(cdir, n + ".csv.gz")):
                    cands.append((f"cand/{task}/{n}", n.replace("_", " ")))
        colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
        for (rel, label), color in zip(cands, colors):
            rows, limit, _ = load(rel.format(task=task))
            if not rows:
                continue
            draw(axes, [rows], label, color, "-", a.smooth, limit)
            f = {k: final(rows, k) for k in COLUMNS[3:9]}
            ctable.append(f"| {label} | {int(rows[-1]['iteration']) + 1} | {f['ep_ret']:.2f} | {f['ep_cost_0']:.1f} | "
                          f"{f['ep_cost_1']:.1f} | {f['lambda_0']:.3f} | {f['lambda_1']:.3f} | "
                          f"{oscillation(rows, 0):.1f} / {oscillation(rows, 1):.1f} | {100 * within_share(rows, limit):.0f}% |")
        save(fig, axes, os.path.join(a.out, f"{task}_candidates.png"))

        # the default rule against the PID rule chosen from the candidates, over seeds
        fig, axes = panels(f"{task}: MACPAO with the Adam and the PID multiplier, mean and spread over seeds")
        rtable = ["| multiplier | seeds | return | cost agent 0 | cost agent 1 | success | cost swing (agent 0 / 1) | "
                  "within the limit |", "|---|---|---|---|---|---|---|---|"]
        for rule, label, color in (("after", "adam 0.035 (default)", "tab:red"), ("pid", PID_LABEL, "tab:green")):
            done, seeds = [], []
            for seed in (1, 2, 3):
                rows = study.complete(f"{rule}/{task}/macpao/seed-{seed}")
                if rows:
                    done.append(rows)
                    seeds.append(f"s{seed}")
            if not done:
                continue
            draw(axes, done, label, color, "-", a.smooth, limit)
            f = {k: np.mean([final(r, k) for r in done]) for k in COLUMNS[3:9]}
            osc = [np.mean([oscillation(r, g) for r in done]) for g in (0, 1)]
            within = np.mean([within_share(r, limit) for r in done])
            rtable.append(f"| {label} | {', '.join(seeds)} | {f['ep_ret']:.2f} | {f['ep_cost_0']:.1f} | "
                          f"{f['ep_cost_1']:.1f} | {100 * f['success_rate']:.0f}% | {osc[0]:.1f} / {osc[1]:.1f} | "
                          f"{100 * within:.0f}% |")
        save(fig, axes, os.path.join(a.out, f"{task}_rules.png"))

        lines += [f"## {task}", "", f"![{task}]({task}.png)", "", *table, "",
                  f"![{task} candidates]({task}_candidates.png)", "", *ctable, "",
                  f"![{task} rules]({task}_rules.png)", "", *rtable, ""]
    study.write_readme(lines)


if __name__ == "__main__":
    sys.exit(main())
