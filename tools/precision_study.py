#!/usr/bin/python3
"""The bfloat16 quality gate (docs/design.md §6.9): MACPAO trained with `network.gemm: onednn`
(float products) and `onednn_bf16` (bfloat16 operands, float accumulation) on the same seeds,
and whether bfloat16 learns as well as float, from their run directories.

    tools/precision_study.py --runs DIR [--out docs/results/precision] [--smooth N]

DIR holds run directories of `safehands train` laid out as
    DIR/fp32/<task>/macpao/seed-<s>/   network.gemm: onednn (the default)
    DIR/bf16/<task>/macpao/seed-<s>/   network.gemm: onednn_bf16
The rule: bfloat16 passes on a task when the mean over its seeds of each final value (return and
each agent's episode cost; mean over the last 20% of iterations with finished episodes, weighted by their episodes) lies
within the range of the float seeds' final values. Writes OUT/<task>.png (mean and spread over
seeds), OUT/README.md with the tables and the verdict, and a compact copy of each run's curves
under OUT/runs/ (--runs OUT/runs redraws everything from them).
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from study_runs import RunSet, draw, final, np, oscillation, panels, save, study_arguments, within_share  # noqa: E402

TASKS = ["hand_over", "close_door"]
PRECISIONS = {"fp32": ("float (onednn)", "tab:blue"), "bf16": ("bfloat16 (onednn_bf16)", "tab:orange")}
GATED = [("ep_ret", "return"), ("ep_cost_0", "cost agent 0"), ("ep_cost_1", "cost agent 1")]


def main():
    a = study_arguments(__doc__, "docs/results/precision")
    study = RunSet(a.runs, a.out)
    lines = ["# bfloat16 against float: the quality gate", "",
             "Produced by `tools/precision_study.py --runs DIR --out docs/results/precision` from the run directories "
             "(the compact copies in `runs/` redraw it: `--runs docs/results/precision/runs`). MACPAO with the default "
             "config, 1,200 iterations (Hand Over) or 1,220 (Close the Door) of 256 envs x 8 steps, about 2.5 M "
             "env-steps per run; the runs differ only in `network.gemm`. Final values: mean over each run's last 20% "
             "of iterations with finished episodes, each weighted by its episodes; *within the limit*: the share of those iterations in which both "
             "agents' costs are within it; *cost swing*: the std of an agent's 10-iteration moving average of episode "
             "cost over the second half. The gate: bfloat16's mean final return and costs lie within the range of "
             "float's seeds. Speed is measured by the benchmarks (docs/performance.md), not by these runs, which "
             "shared the machine.", ""]
    verdicts = []
    for task in TASKS:
        fig, axes = panels(f"{task}: MACPAO with float and bfloat16 products, mean and spread over seeds")
        table = ["| products | seeds | return | cost agent 0 | cost agent 1 | success | cost swing (agent 0 / 1) | "
                 "within the limit |", "|---|---|---|---|---|---|---|---|"]
        finals, limit = {}, 25.0
        for precision, (label, color) in PRECISIONS.items():
            done, seeds = [], []
            for seed in (1, 2, 3):
                rel = f"{precision}/{task}/macpao/seed-{seed}"
                rows = study.complete(rel)
                if rows:
                    done.append(rows)
                    seeds.append(f"s{seed}")
                    limit = study.load(rel)[1]
            if not done:
                continue
            draw(axes, done, label, color, "-", a.smooth, limit)
            finals[precision] = {k: [final(r, k) for r in done] for k, _ in GATED + [("success_rate", "")]}
            f = {k: np.mean(v) for k, v in finals[precision].items()}
            osc = [np.mean([oscillation(r, g) for r in done]) for g in (0, 1)]
            within = np.mean([within_share(r, limit) for r in done])
            per_seed = {k: " / ".join(f"{x:.1f}" for x in v) for k, v in finals[precision].items()}
            table.append(f"| {label} | {', '.join(seeds)} | {f['ep_ret']:.2f} ({per_seed['ep_ret']}) | "
                         f"{f['ep_cost_0']:.1f} ({per_seed['ep_cost_0']}) | {f['ep_cost_1']:.1f} ({per_seed['ep_cost_1']}) | "
                         f"{100 * f['success_rate']:.0f}% | {osc[0]:.1f} / {osc[1]:.1f} | {100 * within:.0f}% |")
        save(fig, axes, os.path.join(a.out, f"{task}.png"))
        lines += [f"## {task}", "", f"![{task}]({task}.png)", "",
                  "Each value: the mean over the seeds (each seed's in brackets).", "", *table, ""]
        if "fp32" in finals and "bf16" in finals and len(finals["fp32"]["ep_ret"]) > 1:
            checks = []
            for key, name in GATED:
                lo, hi = min(finals["fp32"][key]), max(finals["fp32"][key])
                m = float(np.mean(finals["bf16"][key]))
                checks.append((name, m, lo, hi, lo <= m <= hi))
            passed = all(c[4] for c in checks)
            verdicts.append((task, passed))
            lines += [f"Gate on {task}: " + "; ".join(
                f"{name} {m:.2f} {'within' if ok else 'outside'} float's {lo:.2f} .. {hi:.2f}"
                for name, m, lo, hi, ok in checks) + f": **{'passed' if passed else 'not passed'}**.", ""]
    if verdicts:
        failed = [t for t, ok in verdicts if not ok]
        missing = [t for t in TASKS if t not in dict(verdicts)]
        if not failed and not missing:
            verdict = "bfloat16 passes on every task."
        else:
            verdict = " ".join(part for part in (
                f"bfloat16 does not pass on {', '.join(failed)}." if failed else "",
                f"{', '.join(missing)}: not both sets of runs yet." if missing else "") if part)
        lines += ["## Verdict", "", verdict, ""]
    study.write_readme(lines)


if __name__ == "__main__":
    sys.exit(main())
