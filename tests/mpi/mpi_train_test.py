#!/usr/bin/python3
"""safehands train under mpirun with two ranks: a resumed run continues bit for bit, one process
cannot resume it, a rank's error ends the job with its rank named, and a killed rank ends the
job within a bounded time.

Usage: mpi_train_test.py SAFEHANDS MPIRUN (as root, with OpenMPI's allow-run-as-root variables set)."""
import csv, os, signal, subprocess, sys, tempfile, time

exe, mpirun = sys.argv[1], sys.argv[2]
ranks = [mpirun, "--oversubscribe", "-np", "2"]
small = ["--task", "hand_over", "--algo", "mappo_l", "--num-envs", "8", "--threads", "1",
         "--set", "status_seconds=0", "--set", "network.hidden=16", "--set", "network.blocks=1"]
# columns that measure time, not what was computed
timing = {"rollout_seconds", "update_seconds", "env_steps_per_s", "wall_seconds"}
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def run(args, timeout=300):
    return subprocess.run(args, capture_output=True, text=True, timeout=timeout)


def records(run_dir):
    with open(os.path.join(run_dir, "progress.csv")) as f:
        return [{k: v for k, v in row.items() if k not in timing} for row in csv.DictReader(f)]


with tempfile.TemporaryDirectory() as tmp:
    straight, resumed = os.path.join(tmp, "straight"), os.path.join(tmp, "resumed")
    r = run(ranks + [exe, "train"] + small + ["--iterations", "16", "--run-dir", straight])
    check(r.returncode == 0, "two ranks train 16 iterations: " + r.stderr[-300:])
    check("2 ranks of 8 envs each" in r.stdout, "rank 0 reports the ranks")
    r = run(ranks + [exe, "train"] + small + ["--iterations", "10", "--run-dir", resumed])
    check(r.returncode == 0, "two ranks train 10 iterations")
    r = run(ranks + [exe, "train", "--resume", resumed, "--iterations", "16"])
    check(r.returncode == 0, "two ranks resume to 16: " + r.stderr[-300:])
    a, b = records(straight), records(resumed)
    check(len(a) == 16 and a == b, f"the resumed run's records equal the straight run's ({len(a)} and {len(b)} rows)")
    check(int(a[-1]["env_steps"]) == 16 * 8 * 8 * 2, "env-steps count both ranks' envs")

    r = run([exe, "train", "--resume", resumed, "--iterations", "20"])
    check(r.returncode != 0 and "2 rank(s), this one has 1 (resume it with mpirun -np 2)" in r.stderr,
          "one process refuses to resume a run of two ranks: " + r.stderr.strip()[-200:])

    t0 = time.time()
    r = run(ranks + [exe, "train"] + small + ["--set", "train.no_such_key=1", "--run-dir", os.path.join(tmp, "bad")], 60)
    check(r.returncode != 0 and "rank 0 of 2" in r.stderr and "no_such_key" in r.stderr,
          f"a rank's error ends the job, naming the rank, in {time.time() - t0:.1f} s: " + r.stderr.strip()[:200])

    killed = os.path.join(tmp, "killed")
    job = subprocess.Popen(ranks + [exe, "train"] + small + ["--iterations", "1000000", "--run-dir", killed],
                           stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 60
    while time.time() < deadline and not os.path.exists(os.path.join(killed, "checkpoints", "latest.ckpt")):
        time.sleep(0.2)
    children = subprocess.run(["pgrep", "-P", str(job.pid)], capture_output=True, text=True).stdout.split()
    check(len(children) == 2, f"mpirun runs two ranks ({children})")
    if children:
        os.kill(int(max(children, key=int)), signal.SIGKILL)
        t0 = time.time()
        try:
            code = job.wait(timeout=60)
        except subprocess.TimeoutExpired:
            job.kill()
            code = None
        check(code is not None and code != 0, f"killing a rank ends the job (exit {code}) in {time.time() - t0:.1f} s")
    else:
        job.kill()

sys.exit(1 if failures else 0)
