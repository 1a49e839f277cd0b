"""Synthetic run directories for the report tests (tests/tools/*_test.py): a progress.csv of
chosen rows, the config.yaml and meta.json that `safehands train` writes beside it, and a
stored evaluation; with check(), which prints each rule's result and counts the failures."""
import csv
import json
import os

FIELDS = ["iteration", "env_steps", "episodes", "ep_ret", "ep_cost_0", "ep_cost_1", "success_rate", "lambda_0",
          "lambda_1", "rollout_cost_0", "rollout_cost_1", "wall_seconds"]
failures = 0


def check(name, ok, detail=""):
    global failures
    print(f"{name}: {'ok' if ok else 'FAILED'} {detail}")
    failures += not ok


def write_run(path, rows, iterations):
    os.makedirs(os.path.join(path, "eval"), exist_ok=True)
    with open(os.path.join(path, "progress.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS)
        w.writeheader()
        w.writerows(rows)
    with open(os.path.join(path, "config.yaml"), "w") as f:
        f.write(f"task: hand_over\nalgo: macpao\nseed: 1\niterations: {iterations}\ntrain:\n  cost_limit: 25\n")
    with open(os.path.join(path, "meta.json"), "w") as f:
        json.dump({"command": "safehands train (synthetic)", "git_commit": "0" * 40}, f)


def row(i, episodes, ret, c0, c1, success, steps_per_iteration=2048, seconds_per_iteration=0.5):
    return {"iteration": i, "env_steps": steps_per_iteration * (i + 1), "episodes": episodes,
            "ep_ret": ret if episodes else "", "ep_cost_0": c0 if episodes else "", "ep_cost_1": c1 if episodes else "",
            "success_rate": success if episodes else "", "lambda_0": 0, "lambda_1": 0, "rollout_cost_0": 0,
            "rollout_cost_1": 0, "wall_seconds": seconds_per_iteration * (i + 1)}


def write_evaluation(run, checkpoint, iteration, success, return_mean=2.0, costs=(3.0, 4.0)):
    with open(os.path.join(run, "eval", f"{checkpoint}-iteration-{iteration}-100-episodes.json"), "w") as f:
        json.dump({"checkpoint": checkpoint, "iteration": iteration, "episodes": 100, "return_mean": return_mean,
                   "return_std": 1.0, "cost_mean": list(costs), "cost_std": [1.0, 1.0], "success_rate": success}, f)
