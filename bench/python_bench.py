#!/usr/bin/python3
"""The Python module's step loop against the C++ env, side by side in one run: Hand Over at 1024
envs with random actions (a pool of pre-drawn arrays, so numpy's RNG is not timed), env-steps per
second from Python, and env_bench's BM_Env for the same task, env count and threads, alternated
twice. The goal: Python at 95% of C++ or better.

    /usr/bin/python3 bench/python_bench.py [--env-bench build/bench/env_bench] [--threads 2] [--json FILE]

--json writes the pairs in Google Benchmark's layout, for tools/perf_report.py.
"""
import argparse
import datetime
import json
import os
import pathlib
import subprocess
import time

import numpy as np

import safehands

ROOT = pathlib.Path(__file__).resolve().parent.parent


def python_rate(task, n, threads, seconds):
    env = safehands.make(task, num_envs=n, seed=1, threads=threads)
    env.reset()
    rng = np.random.default_rng(0)
    pool = [env.action_space.sample(rng) for _ in range(16)]
    for a in pool[:4]:
        env.step(a)  # warm-up
    steps, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        env.step(pool[steps % len(pool)])
        steps += 1
    return steps * n / (time.perf_counter() - start)


def cpp_rate(exe, task, n, threads, seconds):
    out = subprocess.run([exe, f"--benchmark_filter=BM_Env/{task}/{n}/{threads}/", f"--benchmark_min_time={seconds}",
                          "--benchmark_format=json"], check=True, capture_output=True, text=True).stdout
    return json.loads(out)["benchmarks"][0]["items_per_second"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--env-bench", default=str(ROOT / "build" / "bench" / "env_bench"))
    ap.add_argument("--task", default="hand_over")
    ap.add_argument("--num-envs", type=int, default=1024)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--seconds", type=float, default=3)
    ap.add_argument("--json", help="write the measurements here")
    args = ap.parse_args()
    ratios, records = [], []
    for k in range(2):
        c = cpp_rate(args.env_bench, args.task, args.num_envs, args.threads, args.seconds)
        p = python_rate(args.task, args.num_envs, args.threads, args.seconds)
        ratios.append(p / c)
        records.append({"name": f"{args.task}/{args.num_envs}/{args.threads}/pair:{k + 1}", "run_type": "iteration",
                        "cpp_env_steps_per_s": c, "python_env_steps_per_s": p, "python_over_cpp": p / c})
        print(f"{args.task} {args.num_envs} envs, {args.threads} threads: C++ {c / 1e3:.1f} K env-steps/s, "
              f"Python {p / 1e3:.1f} K ({100 * p / c:.1f}%)", flush=True)
    print(f"Python / C++: {100 * min(ratios):.1f}% to {100 * max(ratios):.1f}% (goal: 95% or more)")
    if args.json:
        context = {"date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
                   "num_cpus": os.cpu_count(), "host_name": os.uname().nodename}
        with open(args.json, "w") as f:
            json.dump({"context": context, "benchmarks": records}, f, indent=1)


if __name__ == "__main__":
    main()
