#!/usr/bin/python3
"""Reward and cost curves of safehands runs, like the paper's Fig. 9.

    tools/plot.py RUN_DIR [RUN_DIR ...] [--out FILE.png] [--title TEXT] [--smooth N]

Each RUN_DIR is a `safehands train` run directory (progress.csv, config.yaml). Runs are grouped
by algorithm; with several runs (seeds) per algorithm the line is their mean and the band one
standard deviation, on a common env-step grid. Left: episode return. Right: episode cost of each
agent (solid agent 0, dashed agent 1) with the cost limit drawn. Rows where no episode ended are
skipped; a moving average over N logged points (default 5, at most a third of a run's points)
smooths each run first.
"""
import argparse
import csv
import os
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

COLORS = {"macpao": "tab:red", "mappo_l": "tab:blue", "macpo": "tab:green", "happo": "tab:gray"}
LABELS = {"macpao": "MACPAO", "mappo_l": "MAPPO-L", "macpo": "MACPO", "happo": "HAPPO"}


def read_config(run):
    """The flat keys of config.yaml we need (task, algo, train.cost_limit)."""
    path = os.path.join(run, "config.yaml")
    if not os.path.exists(path):
        sys.exit(f"plot.py: {run} is not a run directory (no config.yaml)")
    keys, section = {}, ""
    with open(path) as f:
        for line in f:
            line = line.split("#")[0].rstrip()
            if not line:
                continue
            if not line.startswith(" ") and line.endswith(":"):
                section = line[:-1] + "."
                continue
            name, _, value = line.strip().partition(":")
            keys[(section if line.startswith(" ") else "") + name] = value.strip()
    return keys


def read_curve(run, smooth):
    path = os.path.join(run, "progress.csv")
    if not os.path.exists(path):
        sys.exit(f"plot.py: {path} does not exist")
    steps, ret, c0, c1 = [], [], [], []
    with open(path) as f:
        for row in csv.DictReader(f):
            if row["ep_ret"] == "":
                continue
            steps.append(float(row["env_steps"]))
            ret.append(float(row["ep_ret"]))
            c0.append(float(row["ep_cost_0"]))
            c1.append(float(row["ep_cost_1"]))
    if not steps:
        sys.exit(f"plot.py: {path} has no finished episodes yet")

    def ma(x):
        x = np.asarray(x)
        k = max(1, min(smooth, len(x) // 3))  # short runs (HAPPO's few long rollouts) keep their points
        return np.convolve(x, np.ones(k) / k, mode="valid"), k

    r, k = ma(ret)
    s = np.asarray(steps)[k - 1:]
    return s, r, ma(c0)[0], ma(c1)[0]


def aggregate(curves):
    """Mean and std over runs on the grid of the shortest run."""
    lo = max(c[0][0] for c in curves)
    hi = min(c[0][-1] for c in curves)
    grid = np.linspace(lo, hi, 100) if hi > lo else np.array([lo])
    out = []
    for i in (1, 2, 3):
        ys = np.array([np.interp(grid, c[0], c[i]) for c in curves])
        out.append((ys.mean(axis=0), ys.std(axis=0)))
    return grid, out


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("runs", nargs="+")
    p.add_argument("--out", default="curves.png")
    p.add_argument("--title", default=None)
    p.add_argument("--smooth", type=int, default=5)
    a = p.parse_args()

    groups, limit, task = {}, None, None
    for run in a.runs:
        cfg = read_config(run)
        groups.setdefault(cfg["algo"], []).append(read_curve(run, a.smooth))
        limit = float(cfg["train.cost_limit"])
        task = cfg["task"]

    fig, (ax_r, ax_c) = plt.subplots(1, 2, figsize=(11, 4))
    for algo in sorted(groups, key=lambda g: list(COLORS).index(g) if g in COLORS else 99):
        grid, ((r, rs), (c0, c0s), (c1, c1s)) = aggregate(groups[algo])
        color = COLORS.get(algo, None)
        n = len(groups[algo])
        label = f"{LABELS.get(algo, algo)} ({n} seed{'s' if n > 1 else ''})"
        ax_r.plot(grid, r, color=color, label=label)
        ax_r.fill_between(grid, r - rs, r + rs, color=color, alpha=0.2)
        ax_c.plot(grid, c0, color=color, label=label + " agent 0")
        ax_c.fill_between(grid, c0 - c0s, c0 + c0s, color=color, alpha=0.15)
        ax_c.plot(grid, c1, color=color, linestyle="--", label=label + " agent 1")
        ax_c.fill_between(grid, c1 - c1s, c1 + c1s, color=color, alpha=0.1)
    ax_c.axhline(limit, color="black", linewidth=1, linestyle=":", label=f"cost limit {limit:g}")
    for ax, name in ((ax_r, "episode return"), (ax_c, "episode cost")):
        ax.set_xlabel("env-steps")
        ax.set_ylabel(name)
        ax.grid(alpha=0.3)
    ax_r.legend(fontsize=8)
    ax_c.legend(fontsize=7)
    fig.suptitle(a.title or task)
    fig.tight_layout()
    fig.savefig(a.out, dpi=110)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
