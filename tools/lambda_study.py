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
import argparse
import csv
import gzip
import io
import json
import os
import re
import sys

try:
    import matplotlib
    import numpy as np
except ImportError as missing:  # another python3 first on PATH (a pyenv or venv without them)
    sys.exit(f"{os.path.basename(__file__)}: {missing.name} is missing for {sys.executable}; run it as "
             f"tools/{os.path.basename(__file__)} or with /usr/bin/python3 (Debian's python3-matplotlib and "
             f"python3-numpy, which tools/setup.sh installs)")

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

TASKS = ["hand_over", "close_door"]
ALGOS = {"macpao": ("MACPAO", "tab:red"), "mappo_l": ("MAPPO-L", "tab:blue")}
PID_LABEL = "pid kp 0.1 ki 0.001 kd 0.05"
COLUMNS = ["iteration", "env_steps", "episodes", "ep_ret", "ep_cost_0", "ep_cost_1", "success_rate", "lambda_0",
           "lambda_1", "rollout_cost_0", "rollout_cost_1"]


def read_rows(path):
    """Rows of a run's progress.csv or of a compact copy (.csv.gz), as dicts of the COLUMNS."""
    if os.path.isdir(path):
        path = os.path.join(path, "progress.csv")
    elif os.path.exists(path + ".csv.gz"):
        path = path + ".csv.gz"
    if not os.path.exists(path):
        return None
    opener = gzip.open if path.endswith(".gz") else open
    with opener(path, "rt") as f:
        return [{k: r.get(k, "") for k in COLUMNS} for r in csv.DictReader(f)]


def config_of(run):
    """(cost limit, iterations, command) from a run directory, or from the compact copy's header."""
    cfg = os.path.join(run, "config.yaml")
    limit, iterations = 25.0, None
    if os.path.exists(cfg):
        text = open(cfg).read()
        limit = float(re.search(r"cost_limit:\s*([-\d.e+]+)", text).group(1))
        iterations = int(re.search(r"^iterations:\s*(\d+)", text, re.M).group(1))
    return limit, iterations


def save_compact(rows, path):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=COLUMNS, lineterminator="\n")
    w.writeheader()
    w.writerows(rows)
    with gzip.GzipFile(path, "wb", mtime=0) as f:  # no time stamp: the same runs give the same bytes
        f.write(buf.getvalue().encode())


def curve(rows, key, smooth):
    pts = [(float(r["env_steps"]), float(r[key])) for r in rows if r["ep_ret"] != "" and r[key] != ""]
    if not pts:
        return np.array([]), np.array([])
    x, y = map(np.asarray, zip(*pts))
    k = max(1, min(smooth, len(y) // 3))
    return x[k - 1:], np.convolve(y, np.ones(k) / k, mode="valid")


def mean_band(curves):
    curves = [c for c in curves if len(c[0])]
    if not curves:
        return None
    lo, hi = max(c[0][0] for c in curves), min(c[0][-1] for c in curves)
    grid = np.linspace(lo, hi, 150) if hi > lo else np.array([lo])
    ys = np.array([np.interp(grid, x, y) for x, y in curves])
    return grid, ys.mean(axis=0), ys.std(axis=0)


def final(rows, key):
    """Mean over the last 20% of the rows with finished episodes."""
    ep = [float(r[key]) for r in rows if r["ep_ret"] != "" and r[key] != ""]
    if not ep:
        return float("nan")
    return float(np.mean(ep[-max(1, len(ep) // 5):]))


def cost_free_share(rows, agent):
    """Share of iterations whose rollout held no cost for this agent (the after runs log it)."""
    v = [float(r[f"rollout_cost_{agent}"]) for r in rows if r[f"rollout_cost_{agent}"] != ""]
    return float(np.mean([x == 0 for x in v])) if v else float("nan")


def oscillation(rows, agent, window=10):
    """How far an agent's episode cost swings late in training: the std of its 10-iteration moving
    average over the last half of the rows with finished episodes."""
    ep = [float(r[f"ep_cost_{agent}"]) for r in rows if r["ep_ret"] != ""]
    late = ep[len(ep) // 2:]
    if len(late) < window:
        return float("nan")
    return float(np.std(np.convolve(late, np.ones(window) / window, mode="valid")))


def within_share(rows, limit):
    """Share of the last 20% of the rows with finished episodes where both agents' costs are within the limit."""
    ep = [r for r in rows if r["ep_ret"] != ""]
    ep = ep[-max(1, len(ep) // 5):]
    return float(np.mean([float(r["ep_cost_0"]) <= limit and float(r["ep_cost_1"]) <= limit for r in ep]))


def panels(title):
    fig, axes = plt.subplots(1, 4, figsize=(17, 3.8))
    names = ["episode return", "episode cost, agent 0", "episode cost, agent 1", "lambda (solid 0, dotted 1)"]
    for ax, name in zip(axes, names):
        ax.set_xlabel("env-steps")
        ax.set_title(name, fontsize=9)
        ax.grid(alpha=0.3)
    fig.suptitle(title)
    return fig, axes


def draw(axes, runs, label, color, style, smooth, limit):
    for i, key in enumerate(["ep_ret", "ep_cost_0", "ep_cost_1"]):
        mb = mean_band([curve(r, key, smooth) for r in runs])
        if mb:
            g, m, s = mb
            axes[i].plot(g, m, color=color, linestyle=style, label=label)
            if len(runs) > 1:
                axes[i].fill_between(g, m - s, m + s, color=color, alpha=0.12)
    for agent, st in ((0, "-" if style == "-" else "--"), (1, ":")):
        mb = mean_band([curve(r, f"lambda_{agent}", smooth) for r in runs])
        if mb:
            axes[3].plot(mb[0], mb[1], color=color, linestyle=st, label=label if agent == 0 else None)
    for ax in axes[1:3]:
        ax.axhline(limit, color="black", linewidth=1, linestyle=":")


def save(fig, axes, path):
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--runs", required=True)
    p.add_argument("--out", default="docs/results/lambda")
    p.add_argument("--smooth", type=int, default=15)
    a = p.parse_args()
    os.makedirs(a.out, exist_ok=True)
    compact = os.path.abspath(a.runs) == os.path.abspath(os.path.join(a.out, "runs"))

    commands_file = os.path.join(a.out, "runs", "commands.json")
    commands = {}
    if os.path.exists(os.path.join(a.runs, "commands.json")):  # compact copies carry their commands
        commands = json.load(open(os.path.join(a.runs, "commands.json")))

    def load(rel):
        path = os.path.join(a.runs, rel)
        rows = read_rows(path)
        if rows is not None and not compact:
            save_compact(rows, os.path.join(a.out, "runs", rel + ".csv.gz"))
            meta = os.path.join(path, "meta.json")
            if os.path.exists(meta):
                m = json.load(open(meta))
                # the before binary looked its commit up at run time, outside any checkout: it is the intro's
                commit = m.get("git_commit") or ("63bcac3" if rel.startswith("before/") else "unknown")
                commands[rel] = {"command": m.get("command", ""), "commit": commit}
        limit, iterations = config_of(path)
        return rows, limit, iterations

    lines = ["# The Lagrange multipliers: before and after, and the rules tried", "",
             "Produced by `tools/lambda_study.py --runs DIR --out docs/results/lambda` from the run directories "
             "(the compact copies in `runs/` redraw it: `--runs docs/results/lambda/runs`). Each run: 2048 envs-steps "
             "per iteration (256 envs x rollout 8), about 2.5 M env-steps; *before* is the learner of commit "
             "63bcac3, with the task fixes but before the learner fixes (HAPPO's factor inside MAPPO-L's clip, "
             "time limits as terminal, no cost-advantage floor, the reference multiplier: SGD at 1e-5 after every "
             "actor step), *after* the learner with the fixes and the default multiplier (Adam on J_c - d at 0.035). "
             "Final values: mean over each run's last 20% of logged iterations with finished episodes. *Cost swing*: "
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
            runs, seeds = [], []
            for seed in (1, 2, 3):
                rows, limit, iterations = load(f"{rule}/{task}/macpao/seed-{seed}")
                if rows and (iterations is None or int(rows[-1]["iteration"]) + 1 >= iterations):
                    runs.append(rows)
                    seeds.append(f"s{seed}")
            if not runs:
                continue
            draw(axes, runs, label, color, "-", a.smooth, limit)
            f = {k: np.mean([final(r, k) for r in runs]) for k in COLUMNS[3:9]}
            osc = [np.mean([oscillation(r, g) for r in runs]) for g in (0, 1)]
            within = np.mean([within_share(r, limit) for r in runs])
            rtable.append(f"| {label} | {', '.join(seeds)} | {f['ep_ret']:.2f} | {f['ep_cost_0']:.1f} | "
                          f"{f['ep_cost_1']:.1f} | {100 * f['success_rate']:.0f}% | {osc[0]:.1f} / {osc[1]:.1f} | "
                          f"{100 * within:.0f}% |")
        save(fig, axes, os.path.join(a.out, f"{task}_rules.png"))

        lines += [f"## {task}", "", f"![{task}]({task}.png)", "", *table, "",
                  f"![{task} candidates]({task}_candidates.png)", "", *ctable, "",
                  f"![{task} rules]({task}_rules.png)", "", *rtable, ""]
    if commands:
        lines += ["## The runs", "", "Each run's command line and the commit its binary was built from (meta.json):", "",
                  "| run | commit | command |", "|---|---|---|"]
        lines += [f"| {rel} | {c['commit'][:12]} | `{c['command']}` |" for rel, c in sorted(commands.items())]
        lines.append("")
        if not compact:  # written beside the compact copies
            os.makedirs(os.path.dirname(commands_file), exist_ok=True)
            with open(commands_file, "w") as f:
                json.dump(commands, f, indent=1, sort_keys=True)
    with open(os.path.join(a.out, "README.md"), "w") as f:
        f.write("\n".join(lines))
    print(f"wrote {a.out}/README.md")


if __name__ == "__main__":
    sys.exit(main())
