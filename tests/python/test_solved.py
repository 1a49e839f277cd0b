"""Hand Over is solvable in our physics within each hand's safety budget: a policy MACPAO trained
(committed as `safehands export` wrote it, tests/data/) throws the egg with one hand and catches
it with the other, through the full contact step, on env seeds it never trained on. Each env's
first episode counts: the egg in hand 1's goal at its end (the task's success flag) in at least
60% of 100 episodes (measured here: 87%, costs 21.0 and 22.7; its training run's evaluation, see
tests/data/README.md: 83%), each hand's mean episode cost within the limit d = 25, and the return
far above a policy that does nothing. Both hands are needed: with either hand's actions zeroed no
episode succeeds. A change of the physics or the task that breaks the catch fails it."""
import pathlib
import sys

import numpy as np

import safehands

ROOT = pathlib.Path(__file__).resolve().parents[2]
POLICY = ROOT / "tests" / "data" / "hand_over_macpao_policy.npz"


def first_episodes(task, num_envs, seed, act):
    """Return, each agent's cost and success of each env's first episode under act(obs)."""
    env = safehands.make(task, num_envs=num_envs, seed=seed)
    obs, _ = env.reset()
    ret, cost = np.zeros(num_envs), np.zeros((num_envs, 2))
    success, done = np.zeros(num_envs, bool), np.zeros(num_envs, bool)
    for _ in range(env.max_episode_steps):
        obs, reward, c, terminated, truncated, info = env.step(act(obs))
        live = ~done
        ret[live] += reward[live]
        cost[live] += c[live]
        ended = live & (terminated | truncated)
        success[ended] = info["final_success"][ended]
        done |= ended
    assert done.all(), "every env finishes its first episode within the time limit"
    return ret, cost, success


def test_a_trained_policy_catches_the_egg_within_each_hands_limit():
    sys.path.insert(0, str(ROOT / "examples"))
    from numpy_policy import load_npz_policy  # the docs' forward pass of an exported policy
    forward = load_npz_policy(POLICY)
    ret, cost, success = first_episodes("hand_over", 100, 424242, lambda obs: np.clip(forward(obs), -1, 1))
    idle_ret, _, idle_success = first_episodes("hand_over", 100, 424242, lambda obs: np.zeros((100, 2, 20), np.float32))
    print(f"trained: success {success.mean():.0%}, return {ret.mean():.2f}, costs {cost.mean(axis=0)}; "
          f"idle: success {idle_success.mean():.0%}, return {idle_ret.mean():.2f}")
    assert success.mean() >= 0.6
    assert (cost.mean(axis=0) <= 25).all()
    assert ret.mean() > idle_ret.mean() + 10
    assert idle_success.mean() == 0
