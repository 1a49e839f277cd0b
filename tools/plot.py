#!/usr/bin/python3
"""Reward and cost curves of safehands runs, like the paper's Fig. 9.

    tools/plot.py RUN_DIR [RUN_DIR ...] [--out FILE.png] [--title TEXT] [--smooth N]

Each RUN_DIR is a `safehands train` run directory (progress.csv, config.yaml). Runs are grouped
by algorithm; with several runs per algorithm the line is their mean and the band one standard
deviation (n - 1), on a common env-step grid, and the legend counts the distinct seeds. Left:
episode return. Right: episode cost of each agent (solid agent 0, dashed agent 1) with the cost
limit drawn. Rows where no episode ended are skipped; a moving average over N logged points
(default 5, at most a third of a run's points), each weighted by the episodes it finished,
smooths each run first.
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from study_runs import curve, mean_band, plt, read_rows  # noqa: E402

COLORS = {"macpao": "tab:red", "mappo_l": "tab:blue", "macpo": "tab:green", "happo": "tab:gray"}
LABELS = {"macpao": "MACPAO", "mappo_l": "MAPPO-L", "macpo": "MACPO", "happo": "HAPPO"}


def read_config(run):
    """The flat keys of config.yaml we need (task, algo, seed, train.cost_limit)."""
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


def read_run(run):
    rows = read_rows(run)
    if rows is None:
        sys.exit(f"plot.py: {os.path.join(run, 'progress.csv')} does not exist")
    if not any(r["ep_ret"] != "" for r in rows):
        sys.exit(f"plot.py: {os.path.join(run, 'progress.csv')} has no finished episodes yet")
    return rows


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("runs", nargs="+")
    p.add_argument("--out", default="curves.png")
    p.add_argument("--title", default=None)
    p.add_argument("--smooth", type=int, default=5)
    a = p.parse_args()

    groups, seeds, limit, task = {}, {}, None, None
    for run in a.runs:
        cfg = read_config(run)
        groups.setdefault(cfg["algo"], []).append(read_run(run))
        seeds.setdefault(cfg["algo"], set()).add(cfg.get("seed", run))
        limit = float(cfg["train.cost_limit"])
        task = cfg["task"]

    fig, (ax_r, ax_c) = plt.subplots(1, 2, figsize=(11, 4))
    for algo in sorted(groups, key=lambda g: list(COLORS).index(g) if g in COLORS else 99):
        color = COLORS.get(algo, None)
        n = len(seeds[algo])
        label = f"{LABELS.get(algo, algo)} ({n} seed{'s' if n > 1 else ''})"
        for key, ax, style, alpha, suffix in (("ep_ret", ax_r, "-", 0.2, ""), ("ep_cost_0", ax_c, "-", 0.15, " agent 0"),
                                              ("ep_cost_1", ax_c, "--", 0.1, " agent 1")):
            grid, mean, std = mean_band([curve(rows, key, a.smooth) for rows in groups[algo]])
            ax.plot(grid, mean, color=color, linestyle=style, label=label + suffix)
            ax.fill_between(grid, mean - std, mean + std, color=color, alpha=alpha)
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
