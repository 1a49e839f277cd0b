"""Shared by the tools that compare training runs (tools/compare.py, tools/plot.py,
tools/lambda_study.py, tools/precision_study.py, tools/defaults_study.py): reading a run's
progress.csv or its compact copy, curves and final values weighted by the episodes each logged
iteration finished, the oscillation measures, time-to-solve, a checkpoint's stored evaluation,
the figures, and RunSet, which loads runs from a directory of
run directories, keeps a compact copy of each beside the study's output and records each run's
command and commit.

A logged iteration's episode statistics are means over the episodes it finished, so averages
over iterations weight each by its episode count: an iteration that finished 40 short episodes
counts 40 times one that finished one.
"""
import argparse
import csv
import gzip
import io
import json
import math
import os
import re
import sys

try:
    import matplotlib
    import numpy as np
except ImportError as missing:  # another python3 first on PATH (a pyenv or venv without them)
    sys.exit(f"{os.path.basename(sys.argv[0])}: {missing.name} is missing for {sys.executable}; run it as "
             f"tools/{os.path.basename(sys.argv[0])} or with /usr/bin/python3 (Debian's python3-matplotlib and "
             f"python3-numpy, which tools/setup.sh installs)")

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

COLUMNS = ["iteration", "env_steps", "episodes", "ep_ret", "ep_cost_0", "ep_cost_1", "success_rate", "lambda_0",
           "lambda_1", "rollout_cost_0", "rollout_cost_1", "wall_seconds"]
EPISODE_KEYS = {"ep_ret", "ep_cost_0", "ep_cost_1", "success_rate"}  # means over an iteration's episodes
SOLVE_WINDOW, SOLVE_SUCCESS = 20, 0.5  # time-to-solve: iterations in a row, and their success rate
TASKS = ["hand_over", "close_door", "open_pen_cap", "close_pen_cap"]  # `safehands train --task` values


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


def study_arguments(doc, default_out):
    """The arguments every study takes (--runs DIR, --out, --smooth), parsed; OUT is created."""
    p = argparse.ArgumentParser(description=doc, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--runs", required=True)
    p.add_argument("--out", default=default_out)
    p.add_argument("--smooth", type=int, default=15)
    a = p.parse_args()
    os.makedirs(a.out, exist_ok=True)
    return a


def save_compact(rows, path):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=COLUMNS, lineterminator="\n")
    w.writeheader()
    w.writerows(rows)
    with gzip.GzipFile(path, "wb", mtime=0) as f:  # no time stamp: the same runs give the same bytes
        f.write(buf.getvalue().encode())


def episodes_of(row):
    """The episodes a logged iteration finished (1 for a row of a log without the column)."""
    return float(row["episodes"]) if row.get("episodes", "") != "" else 1.0


def curve(rows, key, smooth, x="env_steps"):
    """(x, y) of a per-iteration value against `x` (env_steps or wall_seconds), over the rows with
    finished episodes, smoothed by a moving average of `smooth` rows (at most a third of them),
    weighted by their episodes for an episode statistic."""
    pts = [(float(r[x]), float(r[key]), episodes_of(r) if key in EPISODE_KEYS else 1.0) for r in rows
           if r["ep_ret"] != "" and r[key] != "" and r[x] != ""]
    if not pts:
        return np.array([]), np.array([])
    xs, y, w = map(np.asarray, zip(*pts))
    k = max(1, min(smooth, len(y) // 3))
    window = np.ones(k)
    return xs[k - 1:], np.convolve(y * w, window, mode="valid") / np.convolve(w, window, mode="valid")


def mean_band(curves):
    """Mean and standard deviation (n - 1) over runs on a common grid of their overlap."""
    curves = [c for c in curves if len(c[0])]
    if not curves:
        return None
    lo, hi = max(c[0][0] for c in curves), min(c[0][-1] for c in curves)
    grid = np.linspace(lo, hi, 150) if hi > lo else np.array([lo])
    ys = np.array([np.interp(grid, x, y) for x, y in curves])
    return grid, ys.mean(axis=0), ys.std(axis=0, ddof=1) if len(ys) > 1 else np.zeros(len(grid))


def last_fifth(rows):
    """The last 20% of the rows with finished episodes."""
    ep = [r for r in rows if r["ep_ret"] != ""]
    return ep[-max(1, len(ep) // 5):]


def final(rows, key):
    """Mean over the last 20% of the rows with finished episodes, weighted by their episodes for
    an episode statistic (EPISODE_KEYS)."""
    tail = [r for r in last_fifth(rows) if r[key] != ""]
    if not tail:
        return float("nan")
    weights = [episodes_of(r) if key in EPISODE_KEYS else 1.0 for r in tail]
    return float(np.average([float(r[key]) for r in tail], weights=weights))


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
    return float(np.mean([float(r["ep_cost_0"]) <= limit and float(r["ep_cost_1"]) <= limit for r in last_fifth(rows)]))


def evaluation(run, checkpoint, episodes):
    """The newest evaluation of a run's checkpoint over `episodes` episodes (RUN/eval/*.json), or None."""
    folder = os.path.join(run, "eval")
    if not os.path.isdir(folder):
        return None
    found = [json.load(open(os.path.join(folder, f))) for f in os.listdir(folder)
             if f.startswith(checkpoint + "-iteration-") and f.endswith(f"-{episodes}-episodes.json")]
    return max(found, key=lambda j: j["iteration"]) if found else None


def time_to_solve(rows, limit):
    """(env-steps, wall seconds) at the end of the first SOLVE_WINDOW consecutive rows with
    episodes over whose episodes the success rate is >= SOLVE_SUCCESS and each agent's mean
    episode cost within the limit, or None. Over the window's episodes, not row by row: the
    constraint bounds the expected episode cost, which a learner that meets it holds at about the
    limit, so single iterations (8 to 30 episodes) fall on either side of it by chance."""
    ep = [r for r in rows if r["ep_ret"] != "" and r["success_rate"] != ""]
    for end in range(SOLVE_WINDOW, len(ep) + 1):
        window = ep[end - SOLVE_WINDOW:end]
        w = np.array([episodes_of(r) for r in window])
        mean = lambda k: float(np.dot(w, [float(r[k]) for r in window]) / w.sum())  # noqa: E731
        if mean("success_rate") >= SOLVE_SUCCESS and mean("ep_cost_0") <= limit and mean("ep_cost_1") <= limit:
            last = window[-1]
            wall = float(last["wall_seconds"]) if last["wall_seconds"] != "" else float("nan")
            return float(last["env_steps"]), wall
    return None


def spread(xs, fmt):
    """mean +- std (n - 1) over seeds, or the one value."""
    xs = [x for x in xs if not math.isnan(x)]
    if not xs:
        return "-"
    if len(xs) == 1:
        return fmt.format(xs[0])
    return f"{fmt.format(np.mean(xs))} +- {fmt.format(np.std(xs, ddof=1))}"


def outcome_figure(runs_of, styles, limit, x, xlabel, scale, path, title):
    """Return, success rate and each agent's cost against `x` (env_steps or wall_seconds, times
    `scale` on the axis), mean and spread over the runs of each key of runs_of, drawn with
    styles[key] = (label, colour)."""
    fig, axes = plt.subplots(1, 4, figsize=(18, 3.9))
    for ax, name in zip(axes, ["episode return", "success rate", "episode cost, agent 0", "episode cost, agent 1"]):
        ax.set_title(name, fontsize=9)
        ax.set_xlabel(xlabel)
        ax.grid(alpha=0.3)
    for key_of_runs, runs in runs_of.items():
        label, color = styles[key_of_runs]
        for ax, key in zip(axes, ["ep_ret", "success_rate", "ep_cost_0", "ep_cost_1"]):
            band = mean_band([curve(rows, key, 15, x) for rows in runs])
            if band is None:
                continue
            g, m, s = band
            ax.plot(g * scale, m, color=color, label=f"{label} ({len(runs)} seed{'s' * (len(runs) > 1)})")
            ax.fill_between(g * scale, m - s, m + s, color=color, alpha=0.15)
    for ax in axes[2:]:
        ax.axhline(limit, color="black", linewidth=1, linestyle=":", label=f"limit {limit:g}")
    axes[0].legend(fontsize=7)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def pooled_success(evaluations):
    """(success rate, its standard error, repeated) over the episodes of several checkpoints'
    evaluations. A checkpoint whose episodes are all one episode (a task reset without noise,
    mean actions) counts as one episode, so its standard error is over seeds; `repeated` says
    that every checkpoint was such."""
    repeated = [e.get("return_std", 1) == 0 and max(e.get("cost_std", [1])) == 0 for e in evaluations]
    weights = [1 if same else e["episodes"] for e, same in zip(evaluations, repeated)]
    n = sum(weights)
    p = sum(e["success_rate"] * w for e, w in zip(evaluations, weights)) / n
    return p, math.sqrt(p * (1 - p) / n), all(repeated)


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


def per_name(tokens, parse, what, names, kind="name"):
    """A default and NAME=value overrides from tokens such as ['10000000', 'hand_over=20000000']:
    a function of the name giving its value. Raises ValueError naming the token it cannot read."""
    default, overrides = None, {}
    for t in tokens:
        name, sep, value = t.partition("=")
        if sep and name not in names:
            raise ValueError(f"{what}: unknown {kind} '{name}' in '{t}' ({kind}s: {', '.join(names)})")
        try:
            parsed = parse(value if sep else t)
        except ValueError:
            raise ValueError(f"{what}: cannot read '{t}'") from None
        if sep:
            overrides[name] = parsed
        elif default is None:
            default = parsed
        elif isinstance(default, list):
            default = default + parsed
        else:
            raise ValueError(f"{what}: two defaults ('{default}' and '{t}')")
    return lambda name: overrides.get(name, default)


def seed_list(text):
    """Seeds from '1,2,3' (a --seeds token's value)."""
    return [int(s) for s in text.split(",")]


def json_beside(folder, name):
    """A JSON file kept beside a folder of compact copies (commands.json, evaluations.json), or {}."""
    path = os.path.join(folder, name)
    return json.load(open(path)) if os.path.exists(path) else {}


class RunSet:
    """Runs under `runs` by relative path. Unless `runs` is OUT/runs itself (redrawing from the
    compact copies), each loaded run is copied compactly to OUT/runs/<path>.csv.gz and its
    command and commit (meta.json) kept for write_commands(). `earlier`, a folder of compact
    copies from an earlier report (its runs/), stands in for runs that `runs` does not hold: a
    run directory that is gone (another machine, a cleaned disk) is still reported from its copy,
    with the command and commit recorded beside it."""

    def __init__(self, runs, out, commit_of=None, earlier=None):
        self.runs, self.out, self.earlier = runs, out, earlier
        self.compact = os.path.abspath(runs) == os.path.abspath(os.path.join(out, "runs"))
        self.commit_of = commit_of or (lambda rel, meta: meta.get("git_commit") or "unknown")
        self.commands = json_beside(runs, "commands.json")  # compact copies carry their commands
        self.earlier_commands = json_beside(earlier, "commands.json") if earlier else {}
        # evaluations kept beside compact copies: the earlier report's, then runs' own
        self.stored_evaluations = {**(json_beside(earlier, "evaluations.json") if earlier else {}),
                                   **json_beside(runs, "evaluations.json")}
        self.evaluations = {}  # rel -> checkpoint -> evaluation, of the runs reported

    def load(self, rel):
        """(rows or None, cost limit, iterations) of the run at `rel`."""
        path = os.path.join(self.runs, rel)
        rows = read_rows(path)
        if rows is None and self.earlier:
            path = os.path.join(self.earlier, rel)
            rows = read_rows(path)
            if rows is not None:
                if rel in self.earlier_commands:
                    self.commands[rel] = self.earlier_commands[rel]
                copy = os.path.join(self.out, "runs", rel + ".csv.gz")
                if not self.compact and os.path.abspath(copy) != os.path.abspath(path + ".csv.gz"):
                    save_compact(rows, copy)
        elif rows is not None and not self.compact:
            save_compact(rows, os.path.join(self.out, "runs", rel + ".csv.gz"))
            meta = os.path.join(path, "meta.json")
            if os.path.exists(meta):
                m = json.load(open(meta))
                self.commands[rel] = {"command": m.get("command", ""), "commit": self.commit_of(rel, m)}
        limit, iterations = config_of(path)
        return rows, limit, iterations

    def complete(self, rel):
        """The run's rows if it ran all its iterations, else None."""
        rows, _, iterations = self.load(rel)
        if rows and (iterations is None or int(rows[-1]["iteration"]) + 1 >= iterations):
            return rows
        return None

    def evaluation(self, rel, checkpoint, episodes):
        """The newest evaluation of the run's checkpoint over `episodes` episodes, from its run
        directory or else from the evaluations kept beside compact copies, or None; kept for
        OUT/runs/evaluations.json."""
        e = evaluation(os.path.join(self.runs, rel), checkpoint, episodes) or \
            self.stored_evaluations.get(rel, {}).get(checkpoint)
        if e:
            self.evaluations.setdefault(rel, {})[checkpoint] = e
        return e

    def write_readme(self, lines):
        """OUT/README.md: `lines`, then the table of every loaded run's command and commit (and
        commands.json, and evaluations.json of the evaluations reported, beside the compact
        copies)."""
        with open(os.path.join(self.out, "README.md"), "w") as f:
            f.write("\n".join(lines + self.command_lines()))
        if self.evaluations and not self.compact:
            os.makedirs(os.path.join(self.out, "runs"), exist_ok=True)
            with open(os.path.join(self.out, "runs", "evaluations.json"), "w") as f:
                json.dump(self.evaluations, f, indent=1, sort_keys=True)
        print(f"wrote {self.out}/README.md")

    def command_lines(self):
        if not self.commands:
            return []
        lines = ["## The runs", "", "Each run's command line and the commit its binary was built from (meta.json):", "",
                 "| run | commit | command |", "|---|---|---|"]
        lines += [f"| {rel} | {c['commit'][:12]} | `{c['command']}` |" for rel, c in sorted(self.commands.items())]
        lines.append("")
        if not self.compact:
            path = os.path.join(self.out, "runs", "commands.json")
            os.makedirs(os.path.dirname(path), exist_ok=True)
            with open(path, "w") as f:
                json.dump(self.commands, f, indent=1, sort_keys=True)
        return lines
