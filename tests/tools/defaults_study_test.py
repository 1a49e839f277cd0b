#!/usr/bin/python3
"""tools/defaults_study.py on synthetic runs whose answers are known by hand: each variant's
time-to-solve in env-steps and minutes, its update count, the evaluation of its final
checkpoints pooled over seeds, an unsolved variant said so, the report redrawn from its compact
copies to the same table, and the training plan: every variant through tools/compare.py with
its own flags and the same budget, seeds of its own where given."""
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import synthetic_runs  # noqa: E402
from synthetic_runs import check, row, write_evaluation, write_run  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
STUDY = [sys.executable, os.path.join(ROOT, "tools/defaults_study.py")]

with tempfile.TemporaryDirectory() as tmp:
    runs = os.path.join(tmp, "runs")
    # default: 2,048 env-steps and 0.5 s per iteration, 100 iterations, within the limit; seed 1
    # succeeds (90%) from iteration 40 on, so the first window of 20 whose success is >= 50% holds
    # 12 of those (0.9 x 12 / 20 = 0.54) and ends at iteration 51 (106,496 env-steps, 26 s); seed 2
    # from iteration 60 on (71: 147,456 env-steps, 36 s)
    for seed, start in ((1, 40), (2, 60)):
        run = os.path.join(runs, f"default/hand_over/macpao/seed-{seed}")
        write_run(run, [row(i, 10, 1.0, 10.0, 5.0, 0.9 if i >= start else 0.0) for i in range(100)], 100)
        write_evaluation(run, "latest", 99, 0.5 if seed == 1 else 0.7)
    # envs_1024: 8,192 env-steps and 1.5 s per iteration, 25 iterations, successful but over the
    # limit throughout: not solved
    run = os.path.join(runs, "envs_1024/hand_over/macpao/seed-1")
    write_run(run, [row(i, 10, 1.0, 30.0, 5.0, 0.9, 8192, 1.5) for i in range(25)], 25)
    out = os.path.join(tmp, "report")
    args = ["--report-only", "--budget", "204800", "--seeds", "1", "2", "--variants", "default", "envs_1024"]
    r = subprocess.run(STUDY + args + ["--runs", runs, "--out", out], capture_output=True, text=True)
    check("report exits 0", r.returncode == 0, r.stderr[-400:])
    text = open(os.path.join(out, "README.md")).read() if r.returncode == 0 else ""
    cells = lambda start: next(([c.strip() for c in l.split("|")[1:-1]] for l in text.splitlines()  # noqa: E731
                                if l.startswith("| " + start)), [])
    default, envs = cells("CPU default"), cells("1,024 envs")
    check("time-to-solve per seed", len(default) > 5 and
          default[5] == "2/2: 0.106 M / 0.4 min, 0.147 M / 0.6 min", str(default))
    check("updates and seeds", len(default) > 3 and default[2] == "1, 2" and default[3] == "100", str(default))
    # pooled over 200 episodes: 0.6, standard error sqrt(0.6 x 0.4 / 200) = 3.5%
    check("evaluations pooled", len(default) > 11 and default[11] == "60.0% +- 3.5%", str(default))
    check("an unsolved variant", len(envs) > 5 and envs[5] == "0/1: not within budget" and envs[3] == "25", str(envs))
    out2 = os.path.join(tmp, "report2")
    r2 = subprocess.run(STUDY + args + ["--runs", os.path.join(out, "runs"), "--out", out2], capture_output=True, text=True)
    tables = lambda t: [l for l in t.splitlines() if l.startswith("|")]  # noqa: E731
    check("redrawn from the compact copies", r2.returncode == 0 and
          tables(open(os.path.join(out2, "README.md")).read()) == tables(text), r2.stderr[-300:])
    # the training plan: compare.py per variant, its flags passed on, the same budget
    plan = subprocess.run(STUDY + ["--budget", "8192000", "--seeds", "3", "width_512=4,5", "--runs", os.path.join(tmp, "plan"),
                                   "--dry-run", "--safehands", "/bin/true"], capture_output=True, text=True)
    trains = [l for l in plan.stdout.splitlines() if " train " in l]
    preset = os.path.join(ROOT, "configs/presets/reference.yaml")
    expected = {"default": "--iterations 4000 ", "envs_1024": "--iterations 1000 ",
                "width_512": "network.hidden=512", "reference": f"--config {preset}"}
    found = {v: any(f"/plan/{v}/" in l and s in l for l in trains) for v, s in expected.items()}
    check("every variant planned with its flags", plan.returncode == 0 and all(found.values()) and
          any("/plan/envs_1024/" in l and "--num-envs 1024" in l for l in trains) and
          any("/plan/reference/" in l and "env.cost=paper" in l and "--iterations 1000 " in l for l in trains),
          str(found) + plan.stderr[-300:])
    width_seeds = sorted(l.split("--seed ")[1].split()[0] for l in trains if "/plan/width_512/" in l)
    check("a variant's own seeds", width_seeds == ["4", "5"] and
          all("seed-3" in l for l in trains if "/plan/default/" in l), str(width_seeds))
    bad = subprocess.run(STUDY + ["--seeds", "1", "wide=2", "--dry-run"], capture_output=True, text=True)
    check("an unknown variant in --seeds named", bad.returncode != 0 and "unknown variant 'wide'" in bad.stderr and
          "width_512" in bad.stderr, bad.stderr[-300:])
sys.exit(1 if synthetic_runs.failures else 0)
