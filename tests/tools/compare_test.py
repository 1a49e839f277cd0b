#!/usr/bin/python3
"""tools/compare.py's report on synthetic run directories whose answers are known by hand:
final values weighted by each iteration's episodes, time-to-solve at the end of the first 20
consecutive iterations solved over their episodes (a window holding one very costly iteration is not), the
evaluations pooled, a run without episodes named instead of a traceback, the report redrawn
from its compact copies to the same tables, an earlier report's copies reported beside new
runs (--earlier), and --config / --set passed to the new runs and counted in their iterations."""
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import synthetic_runs  # noqa: E402
from synthetic_runs import check, row, write_evaluation, write_run  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
COMPARE = [sys.executable, os.path.join(ROOT, "tools/compare.py")]


with tempfile.TemporaryDirectory() as tmp:
    runs = os.path.join(tmp, "runs")
    # seed 1: 100 iterations solved from 20 on, but iteration 30's cost (400) puts every window of
    # 20 iterations that holds it over the limit ((19 x 10 + 400) / 20 = 29.5), so the first
    # window within it is 31..50 (env-steps 2048 x 51)
    rows = []
    for i in range(100):
        solved = i >= 20
        rows.append(row(i, 0 if i < 5 else 10, 1.0, 400.0 if i == 30 else 10.0, 5.0, 0.8 if solved else 0.0))
    # the last 20% (rows 80..99 of the 95 with episodes: the last 19): returns 1 with 10 episodes,
    # except row 99 with 30 episodes and return 5: weighted mean (18 x 10 x 1 + 30 x 5) / 210
    rows[99].update(episodes=30, ep_ret=5.0)
    write_run(os.path.join(runs, "hand_over/macpao/seed-1"), rows, 100)
    for checkpoint, success in (("latest", 0.5), ("best", 0.25)):
        write_evaluation(os.path.join(runs, "hand_over/macpao/seed-1"), checkpoint, 99, success)
    # seed 2: a run too short to finish an episode
    write_run(os.path.join(runs, "hand_over/macpao/seed-2"), [row(0, 0, 0, 0, 0, 0)], 1)
    out = os.path.join(tmp, "report")
    args = ["--report-only", "--tasks", "hand_over", "--algos", "macpao", "--budget", str(2048 * 100), "--seeds", "1", "2"]
    r = subprocess.run(COMPARE + args + ["--runs", runs, "--out", out], capture_output=True, text=True)
    check("report exits 0", r.returncode == 0, r.stderr[-400:])
    text = open(os.path.join(out, "README.md")).read() if r.returncode == 0 else ""
    line = next((l for l in text.splitlines() if l.startswith("| MACPAO | 1 |")), "")
    cells = [c.strip() for c in line.split("|")[1:-1]]
    expected_return = (18 * 10 * 1.0 + 30 * 5.0) / 210
    check("episode-weighted final return", len(cells) > 5 and cells[5] == f"{expected_return:.2f}", line)
    check("time-to-solve at the end of the first window within the limit",
          len(cells) > 10 and cells[10] == f"1/1: {2048 * 51 / 1e6:.3g} M / {0.5 * 51 / 60:.1f} min", line)
    check("evaluations reported", "| MACPAO | latest | 1 | 50.0% +- 5.0% | 2.00 | 3.0 | 4.0 |" in text)
    check("the title names the budget", text.startswith("# The paper's comparison at 0.2048 M env-steps per run"),
          text[:80])
    check("the run without episodes is named", "hand_over/macpao/seed-2 finished no episode" in r.stderr and
          "Traceback" not in r.stderr, r.stderr[-300:])
    # redrawn from the compact copies: the same tables
    out2 = os.path.join(tmp, "report2")
    r2 = subprocess.run(COMPARE + args + ["--runs", os.path.join(out, "runs"), "--out", out2], capture_output=True, text=True)
    tables = lambda t: [l for l in t.splitlines() if l.startswith("|")]  # noqa: E731
    check("redrawn from the compact copies", r2.returncode == 0 and
          tables(open(os.path.join(out2, "README.md")).read()) == tables(text), r2.stderr[-300:])
    # an earlier report's compact copies stand in for run directories that are gone: reported
    # beside a new run (seed 3, here seed 1's rows again), with their evaluations and commands,
    # and a run complete there is not trained again
    fresh = os.path.join(tmp, "fresh")
    write_run(os.path.join(fresh, "hand_over/macpao/seed-3"), rows, 100)
    write_evaluation(os.path.join(fresh, "hand_over/macpao/seed-3"), "latest", 99, 0.5, return_mean=4.0)
    out3 = os.path.join(tmp, "report3")
    both = [a for a in args if a not in ("1", "2")] + ["1", "3"]
    r4 = subprocess.run(COMPARE + both + ["--runs", fresh, "--earlier", os.path.join(out, "runs"), "--out", out3],
                        capture_output=True, text=True)
    text3 = open(os.path.join(out3, "README.md")).read() if r4.returncode == 0 else ""
    check("earlier copies reported beside a new run", "| MACPAO | 1, 3 |" in text3 and
          "| MACPAO | latest | 2 | 50.0% +- 3.5% | 3.00 +- 1.41 |" in text3 and
          "| hand_over/macpao/seed-1 |" in text3 and "| hand_over/macpao/seed-3 |" in text3, r4.stderr[-300:])
    plan = subprocess.run(COMPARE + both[1:] + ["5", "--runs", fresh, "--earlier", os.path.join(out, "runs"),
                                                 "--dry-run", "--safehands", "/bin/true"], capture_output=True, text=True)
    check("a run complete in the earlier copies is not trained again", plan.returncode == 0 and
          "--seed 5 " in plan.stdout and "--seed 1 " not in plan.stdout, plan.stdout[-300:] + plan.stderr[-300:])
    # the Hand Over claim compares MACPAO with every algorithm, the unconstrained HAPPO too, and
    # names the best of those within the limit beside it
    claim_runs = os.path.join(tmp, "claims")
    for algo, seeds, ret, cost in (("macpao", (1, 2), (2.0, 2.2), 20.0), ("mappo_l", (1, 2), (1.5, 1.7), 20.0),
                                   ("happo", (1,), (3.0,), 70.0)):
        for seed, r in zip(seeds, ret):
            run = os.path.join(claim_runs, f"hand_over/{algo}/seed-{seed}")
            write_run(run, rows, 100)
            write_evaluation(run, "latest", 99, 0.5, return_mean=r, costs=(cost, cost))
    r5 = subprocess.run(COMPARE + ["--report-only", "--tasks", "hand_over", "--budget", str(2048 * 100), "--seeds", "1",
                                   "2", "--runs", claim_runs, "--out", os.path.join(tmp, "claims_report")],
                        capture_output=True, text=True)
    claim = next((l for l in open(os.path.join(tmp, "claims_report", "README.md")).read().splitlines()
                  if l.startswith("| hand_over | MACPAO at or near zero cost")), "") if r5.returncode == 0 else ""
    text5 = open(os.path.join(tmp, "claims_report", "README.md")).read() if r5.returncode == 0 else ""
    check("planned runs without a run named", "hand_over/macpo/seed-1, hand_over/macpo/seed-2, hand_over/happo/seed-2." in text5,
          text5[text5.find("## Planned"):][:300])
    check("the Hand Over claim against every algorithm", "| not supported |" in claim and
          "best other HAPPO 3.00 (costs 70.0 / 70.0); the best other within the limit MAPPO-L 1.60" in claim,
          claim + r5.stderr[-300:])
    # a variant of the defaults: --config and --set go to the new runs' train command and count
    # for the iterations (a preset with 16 steps of rollout, 1024 envs by --set: 16,384 env-steps
    # per iteration, so 10 of them for 160,000 env-steps)
    preset = os.path.join(tmp, "preset.yaml")
    with open(preset, "w") as f:
        f.write("train:\n  rollout: 16   # a longer rollout\n")
    variant = subprocess.run(COMPARE + ["--tasks", "hand_over", "--algos", "macpao", "--budget", "160000", "--seeds", "7",
                                        "--runs", os.path.join(tmp, "variant"), "--config", preset, "--set",
                                        "env.num_envs=1024", "network.hidden=512", "--dry-run", "--safehands",
                                        "/bin/true"], capture_output=True, text=True)
    train = next((l for l in variant.stdout.splitlines() if " train " in l), "")
    check("--config and --set passed on and counted", variant.returncode == 0 and "--iterations 10 " in train and
          "--set status_seconds=60 env.num_envs=1024 network.hidden=512" in train and f"--config {preset}" in train,
          train + variant.stderr[-300:])
    # a bad budget is a message, not a traceback
    r3 = subprocess.run(COMPARE + ["--budget", "lots", "--report-only"], capture_output=True, text=True)
    check("bad --budget named", r3.returncode != 0 and "--budget: cannot read 'lots'" in r3.stderr and
          "Traceback" not in r3.stderr, r3.stderr[-200:])
sys.exit(1 if synthetic_runs.failures else 0)
