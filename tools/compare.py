#!/usr/bin/python3
"""The paper's comparison at real budgets: every task x algorithm x seed trained, evaluated and
reported, resumable.

    tools/compare.py [--budget STEPS [TASK=STEPS ...]] [--seeds S ... [TASK=S,S,...]]
                     [--tasks T ...] [--algos A ...] [--num-envs N] [--threads N]
                     [--config FILE ...] [--set KEY=VALUE ...]
                     [--eval-episodes 100] [--runs runs/compare] [--out RUNS/report]
                     [--earlier OUT/runs]
                     [--report-only] [--dry-run] [--safehands build/tools/safehands]

The defaults are the long-budget plan: Hand Over 20 M env-steps per run on seeds 1-3, the other
tasks 10 M on seeds 1-2, the four algorithms. For each run, in order:
1. train: `safehands train --task T --algo A --seed S --iterations I --run-dir RUNS/T/A/seed-S`
   with I = ceil(budget / (rollout x envs)) from configs/ (every algorithm gets the same
   env-steps; HAPPO's rollout is 75 steps, the others' 8); --config and --set are passed on to
   it (a preset, a variant of the defaults) and count for I. A run cut short (Ctrl-C, the end of a
   session) continues with `safehands train --resume`, bit for bit; a finished run is kept.
2. evaluate its final and best checkpoints: `safehands eval --checkpoint latest|best --episodes E`
   (mean actions, env seeds apart from training), kept in RUN/eval/.
Then the report, into OUT (default RUNS/report; docs/results only when asked with --out):
OUT/<task>.png (return, success rate and each agent's cost against env-steps, mean and spread
over seeds), OUT/<task>_wall.png (the same against wall-clock minutes), OUT/README.md (the exact
command, per task the training and evaluation tables with time-to-solve, the paper's claims
checked), per task the best evaluated policy (within the limit first, then by success and
return) replayed in RUN/replay-<checkpoint>.html (`safehands replay`) with a strip of its
first episode's frames in OUT/<task>_best.png (`safehands render` and ffmpeg; both made only
from run directories that keep their checkpoints, the strip kept as it is otherwise), and compact
copies of the curves and evaluations in OUT/runs/, from which `--runs OUT/runs --report-only`
redraws everything. --report-only reports the runs as they stand
(unfinished ones marked), without training. --earlier OUT/runs adds an earlier report's compact
copies for the runs whose directories RUNS does not hold (runs made on another machine, or whose
directories are gone): they are reported, with their evaluations and commands, and not trained
again; new runs are trained under RUNS beside them.

Training values weight each logged iteration by the episodes it finished. Time-to-solve: the
env-steps and wall-clock of the iteration ending the first 20 consecutive logged iterations over
whose episodes the success rate is >= 50% and each agent's mean episode cost within the limit.
"""
import argparse
import math
import os
import shlex
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from study_runs import (SOLVE_SUCCESS, SOLVE_WINDOW, TASKS, RunSet, evaluation, final, np, outcome_figure,  # noqa: E402
                        per_name, pooled_success, read_rows, seed_list, spread, time_to_solve, within_share)

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ALGOS = ["macpao", "mappo_l", "macpo", "happo"]
LABELS = {"macpao": "MACPAO", "mappo_l": "MAPPO-L", "macpo": "MACPO", "happo": "HAPPO"}
COLORS = {"macpao": "tab:red", "mappo_l": "tab:blue", "macpo": "tab:green", "happo": "tab:gray"}


def fail(message):
    sys.exit(f"compare.py: {message}")


def per_task(tokens, parse, what):
    """A default and TASK=value overrides from tokens such as ['10000000', 'hand_over=20000000']."""
    try:
        return per_name(tokens, parse, what, TASKS, "task")
    except ValueError as e:
        fail(str(e))


def config_value(path, key, default):
    with open(path) as f:
        for line in f:
            name, _, value = line.split("#")[0].partition(":")
            if name.strip() == key and value.strip():
                return value.strip()
    return default


def setting(a, task, algo, key, default):
    """A training key's value for a run, in the order `safehands train` applies them: the algorithm's
    and the task's configs/ files, then --config files, then --set, then --num-envs. Keys are
    matched by their last name (num_envs, rollout), which the config files use once each."""
    value = default
    for path in [os.path.join(ROOT, "configs/algos", algo + ".yaml"), os.path.join(ROOT, "configs/tasks", task + ".yaml"),
                 *a.config]:
        value = config_value(path, key, value)
    for assignment in a.set:
        name, _, v = assignment.partition("=")
        if name.split(".")[-1] == key:
            value = v
    if key == "num_envs" and a.num_envs:
        value = a.num_envs
    return value


def plan_of(a, task, algo, budget):
    """(iterations, env-steps per iteration) for a budget."""
    per_iteration = int(setting(a, task, algo, "rollout", 8)) * int(setting(a, task, algo, "num_envs", 256))
    return max(1, math.ceil(budget / per_iteration)), per_iteration


def train_and_evaluate(a, task, algo, seed, iterations):
    run = os.path.join(a.runs, task, algo, f"seed-{seed}")
    rows = read_rows(run) or []  # the report copies the runs later, when they are done
    if not rows and a.earlier:
        earlier = read_rows(os.path.join(a.earlier, task, algo, f"seed-{seed}")) or []
        if earlier and int(earlier[-1]["iteration"]) + 1 >= iterations:
            return  # reported from the earlier report's copy
    done = rows and int(rows[-1]["iteration"]) + 1 >= iterations
    if not done:
        if os.path.exists(os.path.join(run, "checkpoints", "latest.ckpt")):
            cmd = [a.safehands, "train", "--resume", run, "--iterations", str(iterations)]
        else:
            cmd = [a.safehands, "train", "--task", task, "--algo", algo, "--seed", str(seed), "--iterations",
                   str(iterations), "--run-dir", run, "--set", "status_seconds=60", *a.set]
            if a.num_envs:
                cmd += ["--num-envs", str(a.num_envs)]
            if a.config:
                cmd += ["--config", *a.config]  # the train command applies --set after these
        if a.threads is not None:
            cmd += ["--threads", str(a.threads)]
        print(" ".join(cmd), flush=True)
        if not a.dry_run:
            subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    for checkpoint in ("latest", "best"):
        exists = os.path.exists(os.path.join(run, "checkpoints", checkpoint + ".ckpt"))
        if evaluation(run, checkpoint, a.eval_episodes) is None and (exists or (a.dry_run and not done)):
            cmd = [a.safehands, "eval", "--run", run, "--checkpoint", checkpoint, "--episodes", str(a.eval_episodes)]
            print(" ".join(cmd), flush=True)
            if not a.dry_run:
                subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)


def claims_of(task, evals, limit):
    """The paper's claim for a task against the final checkpoints' evaluations: (claim, verdict, numbers)."""
    def mean(algo, key, i=None):
        vals = [e[key] if i is None else e[key][i] for e in evals.get(algo, [])]
        return (float(np.mean(vals)), float(np.std(vals, ddof=1)) if len(vals) > 1 else float("nan")) if vals else None

    if task == "hand_over":
        claim = ("MACPAO at or near zero cost with the best return of all the algorithms (checked: within the limit, "
                 "the best return)")
        m = mean("macpao", "return_mean")
        others = {a: mean(a, "return_mean") for a in ALGOS if a != "macpao" and mean(a, "return_mean")}
        if not m or not others:
            return claim, "unclear", "runs missing"
        costs = [mean("macpao", "cost_mean", i)[0] for i in (0, 1)]
        cost_of = {a: [mean(a, "cost_mean", i)[0] for i in (0, 1)] for a in others}
        best_other = max(others, key=lambda k: others[k][0])
        numbers = (f"MACPAO return {m[0]:.2f}, costs {costs[0]:.1f} / {costs[1]:.1f} ({100 * costs[0] / limit:.0f}% / "
                   f"{100 * costs[1] / limit:.0f}% of the limit {limit:g}); best other {LABELS[best_other]} "
                   f"{others[best_other][0]:.2f} (costs {cost_of[best_other][0]:.1f} / {cost_of[best_other][1]:.1f})")
        safe = [a for a in others if max(cost_of[a]) <= limit]
        if max(cost_of[best_other]) > limit and safe:  # the paper compares with every baseline, HAPPO too
            best_safe = max(safe, key=lambda k: others[k][0])
            numbers += f"; the best other within the limit {LABELS[best_safe]} {others[best_safe][0]:.2f}"
        if max(costs) > limit:
            return claim, "not supported", numbers + " (over the limit)"
        noise = max(m[1], others[best_other][1])
        if math.isnan(noise):
            return claim, "unclear", numbers + " (one seed: no spread to compare the returns with)"
        return claim, "supported" if m[0] >= others[best_other][0] - noise else "not supported", numbers
    if task == "close_door":
        claim = "MACPAO on par with MAPPO-L"
        m, l = mean("macpao", "return_mean"), mean("mappo_l", "return_mean")
        if not m or not l:
            return claim, "unclear", "runs missing"
        def with_spread(v):
            return f"{v[0]:.1f}" if math.isnan(v[1]) else f"{v[0]:.1f} +- {v[1]:.1f}"
        costs = {a: [mean(a, "cost_mean", i)[0] for i in (0, 1)] for a in ("macpao", "mappo_l")}
        numbers = (f"return MACPAO {with_spread(m)}, MAPPO-L {with_spread(l)}; costs MACPAO "
                   f"{costs['macpao'][0]:.1f} / {costs['macpao'][1]:.1f}, MAPPO-L {costs['mappo_l'][0]:.1f} / "
                   f"{costs['mappo_l'][1]:.1f} (limit {limit:g})")
        noise = max(m[1], l[1])
        if math.isnan(noise):
            return claim, "unclear", numbers + " (one seed: no spread to compare with)"
        return claim, "supported" if m[0] >= l[0] - noise else "not supported", numbers
    claim = "MACPAO's cost below HAPPO's"
    if not mean("macpao", "cost_mean", 0) or not mean("happo", "cost_mean", 0):
        return claim, "unclear", "runs missing"
    mc = [mean("macpao", "cost_mean", i)[0] for i in (0, 1)]
    hc = [mean("happo", "cost_mean", i)[0] for i in (0, 1)]
    numbers = f"costs MACPAO {mc[0]:.1f} / {mc[1]:.1f}, HAPPO {hc[0]:.1f} / {hc[1]:.1f}"
    return claim, "supported" if mc[0] < hc[0] and mc[1] < hc[1] else "not supported", numbers


def best_evaluation(candidates, limit):
    """The (run relative to RUNS, checkpoint, evaluation, algorithm) to show for a task: within the
    limit for both agents if any is, then the highest success rate, then the highest return."""
    def key(c):
        e = c[2]
        return (max(e["cost_mean"]) <= limit, e["success_rate"], e["return_mean"])
    return max(candidates, key=key) if candidates else None


def record_best_policy(a, task, run, checkpoint, length):
    """RUN/replay-<checkpoint>.html (`safehands replay` of the policy's mean actions; a page carries
    three.js, a megabyte, so it stays with the run) and OUT/<task>_best.png (a strip of frames
    over its first episode from `safehands render`), when the run keeps its checkpoint; True when
    the strip exists afterwards."""
    html, strip = os.path.join(run, f"replay-{checkpoint}.html"), os.path.join(a.out, f"{task}_best.png")
    if os.path.exists(os.path.join(run, "checkpoints", checkpoint + ".ckpt")) and os.path.exists(a.safehands):
        episodes = "2" if task == "hand_over" else "1"  # the door and pens reset without noise
        subprocess.run([a.safehands, "replay", "--run", run, "--checkpoint", checkpoint, "--episodes", episodes,
                        "--out", html], check=True, stdout=subprocess.DEVNULL)
        video = os.path.join(a.out, f".{task}_best.mp4")
        subprocess.run([a.safehands, "render", "--run", run, "--checkpoint", checkpoint, "--video", video,
                        "--every", "1", "--width", "320", "--height", "214"], check=True, stdout=subprocess.DEVNULL)
        frames, shown = max(1, int(length)), 8
        every = max(1, math.ceil(frames / shown))
        subprocess.run(["ffmpeg", "-v", "error", "-y", "-i", video, "-vf",
                        f"select=not(mod(n\\,{every})),tile={shown}x1", "-frames:v", "1", strip], check=True)
        os.remove(video)
    return os.path.exists(strip)


def budget_title(a):
    """The runs' budgets for the report's title: '20 M env-steps' when every task has the same,
    else each budget with its tasks, '20 M env-steps (hand_over), 10 M (close_door, ...)'."""
    tasks_of = {}
    for t in a.tasks:
        tasks_of.setdefault(a.budget(t), []).append(t)
    if len(tasks_of) == 1:
        return f"{next(iter(tasks_of)) / 1e6:g} M env-steps"
    return ", ".join(f"{b / 1e6:g} M{' env-steps' if i == 0 else ''} ({', '.join(ts)})"
                     for i, (b, ts) in enumerate(sorted(tasks_of.items(), reverse=True)))


def report(a, plan, study):
    os.makedirs(a.out, exist_ok=True)
    command = "tools/compare.py " + shlex.join(sys.argv[1:])
    lines = [f"# The paper's comparison at {budget_title(a)} per run", "",
             "Produced by (the compact copies in `runs/` redraw it: add `--runs OUT/runs --report-only`):", "",
             "```", command, "```", "",
             "Training values: each run's mean over the episodes of its last 20% of logged iterations (stochastic "
             "policy, as the curves); *within the limit*: the share of those iterations with both agents' costs "
             "within it. *Time-to-solve*: env-steps and wall-clock minutes at the end of the first "
             f"{SOLVE_WINDOW} consecutive iterations over whose episodes the success rate is >= {SOLVE_SUCCESS:.0%} "
             f"and each agent's mean episode cost within the limit (the constraint bounds the expected cost, which a "
             f"learner meeting it holds near the limit: single iterations fall on either side by chance). Evaluation: {a.eval_episodes} episodes per checkpoint with mean actions on "
             "env seeds apart from training; success pooled over the seeds' episodes with its standard error, "
             "return and costs mean +- std over seeds. Wall-clock is this machine's, with whatever else ran "
             "beside the runs; speed itself is measured by the benchmarks (docs/performance.md).", ""]
    claims, problems, not_run = [], [], []
    for task in a.tasks:
        runs_of, table, eval_table, limit, evals_of, deterministic = {}, [], [], 25.0, {}, False
        candidates = []  # (run, checkpoint, evaluation, algorithm) of every evaluated checkpoint
        for algo in a.algos:
            iterations, per_iteration = plan[(task, algo)]
            done, seeds, partial, solves, evals = [], [], [], [], {"latest": [], "best": []}
            for seed in a.seeds(task):
                rel = f"{task}/{algo}/seed-{seed}"
                rows, limit, _ = study.load(rel)
                if not rows:
                    not_run.append(rel)
                    continue
                if not any(r["ep_ret"] != "" for r in rows):
                    problems.append(f"{rel} finished no episode in its {int(rows[-1]['env_steps']):,} env-steps: "
                                    "raise --budget past the task's episode length times its env count")
                    continue
                done.append(rows)
                seeds.append(str(seed))
                if int(rows[-1]["iteration"]) + 1 < iterations:
                    partial.append(f"s{seed} at {float(rows[-1]['env_steps']) / 1e6:.1f} M")
                solves.append(time_to_solve(rows, limit))
                for checkpoint in evals:
                    e = study.evaluation(rel, checkpoint, a.eval_episodes)
                    if e:
                        evals[checkpoint].append(e)
                        candidates.append((rel, checkpoint, e, algo))
            if not done:
                continue
            runs_of[algo] = done
            evals_of[algo] = evals["latest"]
            walls = [float(r[-1]["wall_seconds"]) / 60 if r[-1]["wall_seconds"] != "" else float("nan") for r in done]
            solved = [s for s in solves if s]
            solve_cell = (f"{len(solved)}/{len(solves)}: " + ", ".join(
                f"{s[0] / 1e6:.3g} M / {s[1] / 60:.1f} min" for s in solved)) if solved else "not within budget"
            fin = {k: [final(r, k) for r in done] for k in ("ep_ret", "success_rate", "ep_cost_0", "ep_cost_1")}
            table.append(f"| {LABELS[algo]} | {', '.join(seeds)}{' (' + ', '.join(partial) + ')' if partial else ''} | "
                         f"{iterations * per_iteration / 1e6:.1f} M | {iterations} | {spread(walls, '{:.0f}')} | "
                         f"{spread(fin['ep_ret'], '{:.2f}')} | {spread([100 * x for x in fin['success_rate']], '{:.0f}%')} | "
                         f"{spread(fin['ep_cost_0'], '{:.1f}')} | {spread(fin['ep_cost_1'], '{:.1f}')} | "
                         f"{spread([100 * within_share(r, limit) for r in done], '{:.0f}%')} | {solve_cell} |")
            for checkpoint, es in evals.items():
                if not es:
                    continue
                p, se, repeated = pooled_success(es)
                deterministic |= repeated
                eval_table.append(
                    f"| {LABELS[algo]} | {checkpoint} | {len(es)} | {100 * p:.1f}% +- {100 * se:.1f}% | "
                    f"{spread([e['return_mean'] for e in es], '{:.2f}')} | "
                    f"{spread([e['cost_mean'][0] for e in es], '{:.1f}')} | {spread([e['cost_mean'][1] for e in es], '{:.1f}')} |")
        if not runs_of:
            continue
        budget = a.budget(task)
        styles = {algo: (LABELS[algo], COLORS[algo]) for algo in runs_of}
        outcome_figure(runs_of, styles, limit, "env_steps", "million env-steps", 1e-6, os.path.join(a.out, f"{task}.png"),
               f"{task}: {budget / 1e6:g} M env-steps per run, mean and spread over seeds")
        outcome_figure(runs_of, styles, limit, "wall_seconds", "wall-clock minutes", 1 / 60, os.path.join(a.out, f"{task}_wall.png"),
               f"{task}: against wall-clock on this machine")
        lines += [f"## {task}", "", f"![{task}]({task}.png)", "", f"![{task} against wall-clock]({task}_wall.png)", "",
                  f"Training (limit d = {limit:g}):", "",
                  "| algorithm | seeds | env-steps per run | iterations | wall-clock min | return | success | "
                  "cost agent 0 | cost agent 1 | within the limit | time-to-solve |", "|---|---|---|---|---|---|---|---|---|---|---|",
                  *table, ""]
        if eval_table:
            lines += ["Evaluation of the final (latest) and best checkpoints:", "",
                      "| algorithm | checkpoint | seeds | success | return | cost agent 0 | cost agent 1 |",
                      "|---|---|---|---|---|---|---|", *eval_table, ""]
            best = best_evaluation(candidates, limit)
            if best and record_best_policy(a, task, os.path.join(a.runs, best[0]), best[1],
                                           best[2].get("episode_length_mean", 0)):
                rel, checkpoint, e, algo = best
                lines += [f"The best evaluated policy, {LABELS[algo]} {rel} ({checkpoint} "
                          f"checkpoint: success {100 * e['success_rate']:.0f}%, return {e['return_mean']:.2f}, costs "
                          f"{e['cost_mean'][0]:.1f} / {e['cost_mean'][1]:.1f}); `safehands replay --run RUN "
                          f"--checkpoint {checkpoint}` writes its episodes as a three.js page (RUN/replay-{checkpoint}"
                          ".html; compare.py leaves one in each such run); its first episode:", "",
                          f"![{task}, the best policy's first episode]({task}_best.png)", ""]
            if deterministic:
                lines += ["This task resets without noise (as the reference), so a checkpoint's evaluation episodes "
                          "with mean actions are one episode repeated: each counts once, and the success's standard "
                          "error and the spreads are over seeds alone.", ""]
        claims.append((task, *claims_of(task, evals_of, limit)))
    if claims:
        lines += ["## The paper's claims against these runs", "",
                  "From the evaluations of the final checkpoints (mean over seeds).", "",
                  "| task | claim | verdict | numbers |", "|---|---|---|---|"]
        lines += [f"| {t} | {c} | {v} | {n} |" for t, c, v, n in claims]
        lines.append("")
    if not_run:
        lines += ["## Planned but not run", "",
                  "The command's tasks x algorithms x seeds that have no run here (cut for compute, or not trained "
                  "yet): " + ", ".join(not_run) + ".", ""]
    if problems:
        lines += ["## Runs left out", ""] + [f"- {p}" for p in problems] + [""]
        for p in problems:
            print(f"compare.py: {p}", file=sys.stderr)
    study.write_readme(lines)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--budget", nargs="+", default=["10000000", "hand_over=20000000"],
                   help="env-steps per run, and TASK=STEPS for a task of its own")
    p.add_argument("--seeds", nargs="+", default=["1", "2", "hand_over=1,2,3"],
                   help="seeds, and TASK=S,S,... for a task of its own")
    p.add_argument("--tasks", nargs="+", default=TASKS, choices=TASKS)
    p.add_argument("--algos", nargs="+", default=ALGOS, choices=ALGOS)
    p.add_argument("--num-envs", type=int, default=None, help="envs per run (default: the task's config)")
    p.add_argument("--threads", type=int, default=None, help="threads per run (default: all cores)")
    p.add_argument("--config", nargs="+", default=[], metavar="FILE",
                   help="YAML files passed to every new run's `safehands train --config` (a preset)")
    p.add_argument("--set", nargs="+", default=[], metavar="KEY=VALUE",
                   help="overrides passed to every new run's `safehands train --set`")
    p.add_argument("--eval-episodes", type=int, default=100)
    p.add_argument("--runs", default=os.path.join(ROOT, "runs/compare"))
    p.add_argument("--out", default=None, help="the report's folder (default RUNS/report)")
    p.add_argument("--earlier", default=None,
                   help="compact copies of an earlier report (its runs/ folder), reported for the runs that RUNS "
                        "does not hold; a run complete there is not trained again")
    p.add_argument("--report-only", action="store_true", help="report the runs as they are, without training")
    p.add_argument("--dry-run", action="store_true", help="print the commands that would run")
    p.add_argument("--safehands", default=os.path.join(ROOT, "build/tools/safehands"))
    a = p.parse_args()
    a.budget = per_task(a.budget, int, "--budget")
    a.seeds = per_task(a.seeds, seed_list, "--seeds")
    a.out = a.out or os.path.join(a.runs, "report")
    if any(a.budget(t) is None or a.budget(t) < 1 for t in a.tasks):
        fail("--budget needs a positive number of env-steps for every task")
    if any(not a.seeds(t) for t in a.tasks):
        fail("--seeds needs at least one seed for every task")
    if not a.report_only and not os.path.exists(a.safehands):
        fail(f"{a.safehands} does not exist: build it (tools/setup.sh) or name it with --safehands")
    for path in a.config:
        if not os.path.isfile(path):
            fail(f"--config {path}: no such file")
    for assignment in a.set:
        if "=" not in assignment:
            fail(f"--set {assignment}: expected KEY=VALUE")
    plan = {(t, al): plan_of(a, t, al, a.budget(t)) for t in a.tasks for al in a.algos}
    if a.earlier and not os.path.isdir(a.earlier):
        fail(f"--earlier {a.earlier} is not a folder (a report's runs/ folder of compact copies)")
    study = RunSet(a.runs, a.out, earlier=a.earlier)
    if not a.report_only:
        if study.compact:
            fail("--runs is the report's compact copies: add --report-only")
        for task in a.tasks:
            for algo in a.algos:
                for seed in a.seeds(task):
                    train_and_evaluate(a, task, algo, seed, plan[(task, algo)][0])
        if a.dry_run:
            return
    report(a, plan, study)


if __name__ == "__main__":
    main()
