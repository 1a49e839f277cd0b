"""The Python module: shapes and dtypes, zero-copy read-only views, the same trajectories as the
C++ VecEnv byte for byte, load_policy equal to `safehands eval`'s mean actions, the exported
policy's numpy forward pass, the example, and the errors bad input gets.
Run by CTest with PYTHONPATH, SAFEHANDS_EXE and SAFEHANDS_REFERENCE_ROLLOUT set."""
import json
import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest

import safehands

EXE = os.environ.get("SAFEHANDS_EXE", "safehands")
REFERENCE = os.environ.get("SAFEHANDS_REFERENCE_ROLLOUT", "reference_rollout")
ROOT = pathlib.Path(__file__).resolve().parents[2]
SIZES = {"hand_over": (211, 398, 20), "close_door": (218, 417, 26), "open_pen_cap": (218, 417, 26),
         "close_pen_cap": (218, 417, 26)}


@pytest.mark.parametrize("task", safehands.tasks())
def test_shapes_dtypes_and_read_only_views(task):
    od, sd, ad = SIZES[task]
    env = safehands.make(task, num_envs=4, seed=0)
    obs, info = env.reset()
    assert obs.shape == (4, 2, od) and obs.dtype == np.float32
    assert info["state"].shape == (4, sd)
    assert env.single_action_space.shape == (2, ad) and env.action_space.shape == (4, 2, ad)
    assert env.single_observation_space.shape == (2, od)
    obs, reward, cost, terminated, truncated, info = env.step(np.zeros((4, 2, ad), np.float32))
    assert reward.shape == (4,) and reward.dtype == np.float32
    assert cost.shape == (4, 2)
    assert terminated.dtype == bool and truncated.shape == (4,)
    for name, a in [("obs", obs), ("reward", reward), ("cost", cost), ("state", info["state"])]:
        with pytest.raises(ValueError):
            a[0] = 1  # read-only
        assert not a.flags.writeable, name


def test_views_are_zero_copy_across_steps():
    env = safehands.make("hand_over", num_envs=8, seed=1)
    obs, info = env.reset()
    pointers = (obs.ctypes.data, info["state"].ctypes.data)
    rng = np.random.default_rng(0)
    for _ in range(80):  # through the 75-step time limit and the auto-reset
        obs, _, _, _, truncated, info = env.step(env.action_space.sample(rng))
        assert (obs.ctypes.data, info["state"].ctypes.data) == pointers
    assert info["_final"].dtype == bool


@pytest.mark.parametrize("task", safehands.tasks())
def test_same_trajectory_as_the_cpp_env_byte_for_byte(task, tmp_path):
    n, steps, seed = 6, 200, 3
    od, sd, ad = SIZES[task]
    actions = np.random.default_rng(7).uniform(-1.2, 1.2, (steps, n, 2, ad)).astype(np.float32)
    actions[5, 0, 0, 0] = np.nan  # a NaN entry is counted and replaced by 0 on both sides
    actions.tofile(tmp_path / "actions.bin")
    subprocess.run([REFERENCE, task, str(n), str(seed), str(steps), str(tmp_path / "actions.bin"),
                    str(tmp_path / "cpp.bin")], check=True)
    env = safehands.make(task, num_envs=n, seed=seed)
    env.reset()
    ours = []
    for t in range(steps):
        # a float64, non-contiguous view: converted once, to the same float32 values
        obs, reward, cost, _, _, info = env.step(np.asarray(actions[t], np.float64)[:, :, :])
        # copies: the views show the env's buffers, which the next step rewrites
        ours += [np.array(x).ravel() for x in (obs, info["state"], reward, cost)]
    assert np.concatenate(ours).tobytes() == (tmp_path / "cpp.bin").read_bytes()
    assert info["nan_actions"] == 1


@pytest.fixture(scope="module")
def trained_run(tmp_path_factory):
    run = tmp_path_factory.mktemp("run") / "close_door"
    subprocess.run([EXE, "train", "--task", "close_door", "--num-envs", "4", "--iterations", "2",
                    "--set", "train.rollout=4", "--run-dir", str(run)], check=True, capture_output=True)
    return run


def test_load_policy_equals_eval_mean_actions(trained_run, tmp_path):
    subprocess.run([EXE, "eval", "--run", str(trained_run), "--checkpoint", "latest", "--episodes", "3",
                    "--num-envs", "3", "--dump-actions", str(tmp_path / "dump.npz")], check=True, capture_output=True)
    dump = np.load(tmp_path / "dump.npz")
    policy = safehands.load_policy(trained_run, checkpoint="latest")
    assert policy.task == "close_door" and policy.iteration == 2
    np.testing.assert_array_equal(policy(dump["obs"]), dump["actions"])
    with pytest.raises(ValueError, match=r"\(n, 2, 218\)"):
        policy(np.zeros((3, 2, 10), np.float32))


def test_exported_policy_runs_in_numpy(trained_run, tmp_path):
    out = tmp_path / "policy.npz"
    subprocess.run([EXE, "export", "--run", str(trained_run), "--checkpoint", "latest", "--out", str(out)], check=True,
                   capture_output=True)
    sys.path.insert(0, str(ROOT / "examples"))
    from numpy_policy import load_npz_policy  # the docs' 20-line forward pass
    forward = load_npz_policy(out)
    obs = np.random.default_rng(2).uniform(-1, 1, (5, 2, 218)).astype(np.float32)
    expected = safehands.load_policy(trained_run, checkpoint="latest")(obs)
    np.testing.assert_allclose(forward(obs), expected, rtol=1e-5, atol=1e-6)
    spec = json.loads(bytes(np.load(out)["spec.json"]).decode())
    assert spec["obs_dim"] == 218 and spec["act_dim"] == 26


def test_the_torch_example_trains(tmp_path):
    pytest.importorskip("torch")
    r = subprocess.run([sys.executable, str(ROOT / "examples" / "ppo_torch.py"), "--num-envs", "8", "--rollout", "8",
                        "--iterations", "2"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "iteration 2" in r.stdout


def test_bad_input_is_refused():
    with pytest.raises(ValueError, match="unknown task 'juggle'.*hand_over"):
        safehands.make("juggle", 4)
    with pytest.raises(ValueError, match="unknown config key 'colour'.*reward"):
        safehands.make("hand_over", 4, colour="red")
    with pytest.raises(ValueError):
        safehands.make("hand_over", 4, reward="dense")
    with pytest.raises(ValueError):
        safehands.make("hand_over", 0)
    env = safehands.make("hand_over", 2)
    with pytest.raises(ValueError, match=r"\(2, 2, 20\)"):
        env.step(np.zeros((2, 20), np.float32))
    with pytest.raises(RuntimeError, match="/nonexistent/run"):
        safehands.load_policy("/nonexistent/run")
