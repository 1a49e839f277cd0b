"""safehands: batched CPU simulation of two Shadow Hands on four safe bimanual tasks (Hand Over,
Close the Door, Open Pen Cap, Close Pen Cap), and the policies safehands trains.

    import safehands
    env = safehands.make("close_door", num_envs=256, seed=0)
    obs, info = env.reset()
    obs, reward, cost, terminated, truncated, info = env.step(actions)   # actions (N, 2, act_dim)
    policy = safehands.load_policy("runs/close_door/macpao/seed-1-...", checkpoint="best")
    actions = policy(obs)                                                  # mean actions

The arrays returned are read-only numpy views of the C++ env's own buffers: no copy per step,
and their data stay put across steps (step() rewrites them in place). docs/python.md.
"""
from dataclasses import dataclass

import numpy as np

from . import _core

__all__ = ["make", "load_policy", "tasks", "VecEnv", "Box", "ConfigError"]

ConfigError = _core.ConfigError


def tasks():
    """The task names make() accepts."""
    return _core.tasks()


@dataclass(frozen=True)
class Box:
    """A box of values, as a Gymnasium Box space describes one: shape, bounds, dtype."""

    shape: tuple
    low: float
    high: float
    dtype: type = np.float32

    def sample(self, rng=None):
        rng = np.random.default_rng() if rng is None else rng
        return rng.uniform(self.low, self.high, self.shape).astype(self.dtype)


class VecEnv:
    """N environments of one task stepped together (Isaac Gym's layout, Safety-Gymnasium's step
    order). Agents are the two hands: obs (N, 2, obs_dim), state (N, state_dim), reward (N,),
    cost (N, 2), terminated and truncated (N,) bool. An env whose episode ended in a step is
    reset within it: its obs already holds the next episode's first observation and
    info["final_obs"], info["final_state"] and info["final_success"] hold the last one's (valid
    where info["_final"] is True). Actions are clamped to [-1, 1]; NaN entries become 0 and are
    counted in info["nan_actions"]."""

    def __init__(self, core):
        self._core = core
        n, od, sd, ad = core.num_envs, core.obs_dim, core.state_dim, core.act_dim
        self.num_envs = n
        self.single_observation_space = Box((2, od), -5.0, 5.0)
        self.observation_space = Box((n, 2, od), -5.0, 5.0)
        self.single_state_space = Box((sd,), -5.0, 5.0)
        self.state_space = Box((n, sd), -5.0, 5.0)
        self.single_action_space = Box((2, ad), -1.0, 1.0)
        self.action_space = Box((n, 2, ad), -1.0, 1.0)
        self.max_episode_steps = core.max_episode_steps

    @property
    def task(self):
        return self._core.task

    def _info(self):
        c = self._core
        done = c.terminated | c.truncated
        return {"state": c.state, "final_obs": c.final_obs, "final_state": c.final_state, "_final": done,
                "success": c.success, "final_success": c.final_success, "nan_actions": c.nan_actions,
                "physics_faults": c.physics_faults}

    def reset(self, seed=None):
        """Resets every env; seed=None keeps the current seed. Returns (obs, info)."""
        self._core.reset(seed)
        return self._core.obs, self._info()

    def step(self, actions):
        """actions (N, 2, act_dim), any float array (C-contiguous float32 is used in place).
        Returns (obs, reward, cost, terminated, truncated, info)."""
        self._core.step(actions)
        c = self._core
        return c.obs, c.reward, c.cost, c.terminated, c.truncated, self._info()


def make(task, num_envs, seed=0, threads=None, **config):
    """N envs of a task (one of tasks()). threads: the OpenMP threads of the physics (None: every
    core). config: the run config's env keys, reward="reference"|"paper",
    cost="paper"|"reference", substeps=2|6. Unknown tasks or keys raise ValueError."""
    return VecEnv(_core.VecEnv(task, int(num_envs), int(seed), 0 if threads is None else int(threads), dict(config)))


def load_policy(run_dir, checkpoint="best"):
    """A trained run's two actors as a callable: observations (n, 2, obs_dim) -> mean actions
    (n, 2, act_dim), exactly what `safehands eval` feeds the env (before its clamp to [-1, 1]).
    checkpoint: "best", "latest" or an iteration number."""
    return _core.load_policy(str(run_dir), str(checkpoint))
