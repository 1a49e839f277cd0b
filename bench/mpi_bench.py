#!/usr/bin/python3
"""Training throughput of data-parallel ranks against threads, on this machine.

One global batch (Hand Over, MACPAO, 256 envs x 8 steps per iteration) trained three ways,
alternated over the rounds: one process on one thread, one process on two threads, and two
MPI ranks of 128 envs on one thread each. Reports env-steps/s (median over the iterations after
the first 5) and, for the ranks, what their reductions move and cost per iteration.

    /usr/bin/python3 bench/mpi_bench.py [--exe build/tools/safehands] [--iterations 40]
                                        [--rounds 2] [--json FILE]
--json writes the results in Google Benchmark's layout, for tools/perf_report.py."""
import argparse, csv, datetime, json, os, re, shutil, statistics, subprocess, sys, tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def train(exe, ranks, threads, envs, iterations, run_dir):
    cmd = [exe, "train", "--task", "hand_over", "--algo", "macpao", "--num-envs", str(envs),
           "--threads", str(threads), "--iterations", str(iterations), "--set", "status_seconds=0",
           "--set", "checkpoint_every=0", "--run-dir", run_dir]
    env = dict(os.environ)
    if ranks > 1:
        cmd = [shutil.which("mpirun"), "--oversubscribe", "--bind-to", "core", "-np", str(ranks)] + cmd
        env.update(OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    out = subprocess.run(cmd, check=True, capture_output=True, text=True, env=env).stdout
    with open(os.path.join(run_dir, "progress.csv")) as f:
        rates = [float(r["env_steps_per_s"]) for r in csv.DictReader(f)][5:]
    m = re.search(r"ranks: ([\d.]+) reductions, ([\d.]+) MB reduced and ([\d.]+) ms", out)
    return statistics.median(rates), (tuple(float(x) for x in m.groups()) if m else None)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--exe", default=os.path.join(ROOT, "build", "tools", "safehands"))
    ap.add_argument("--iterations", type=int, default=40)
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--json")
    a = ap.parse_args()
    setups = [("1 rank x 1 thread", 1, 1, 256), ("1 rank x 2 threads", 1, 2, 256), ("2 ranks x 1 thread", 2, 1, 128)]
    results = {s[0]: [] for s in setups}
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(a.rounds):
            for name, ranks, threads, envs in setups:
                d = os.path.join(tmp, f"{r}-{ranks}-{threads}")
                results[name].append(train(a.exe, ranks, threads, envs, a.iterations, d))
                print(f"round {r + 1}: {name}: {results[name][-1][0]:.0f} env-steps/s", file=sys.stderr)
    base = max(x[0] for x in results["1 rank x 1 thread"])
    benchmarks = []
    for name, ranks, threads, envs in setups:
        best = max(results[name], key=lambda x: x[0])
        b = {"name": name, "run_type": "iteration", "ranks": ranks, "threads": threads, "envs_per_rank": envs,
             "env_steps_per_s": best[0], "over_one_thread": best[0] / base}
        if best[1]:
            b.update(reductions_per_iteration=best[1][0], reduced_mb_per_iteration=best[1][1],
                     reduce_ms_per_iteration=best[1][2])
        benchmarks.append(b)
        print(f"{name}: {best[0]:.0f} env-steps/s ({best[0] / base:.2f}x one thread)"
              + (f", {best[1][1]:.1f} MB and {best[1][2]:.1f} ms of reductions per iteration" if best[1] else ""))
    if a.json:
        ctx = {"date": datetime.datetime.now().astimezone().isoformat(timespec="seconds"), "num_cpus": os.cpu_count()}
        json.dump({"context": ctx, "benchmarks": benchmarks}, open(a.json, "w"), indent=1)


if __name__ == "__main__":
    main()
