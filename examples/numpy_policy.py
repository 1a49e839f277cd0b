"""A policy exported by `safehands export` run with numpy alone: the forward pass of both
actors (input LayerNorm, Linear-ELU-LayerNorm blocks, a Linear head), giving the mean actions
`safehands eval` gives. The .npz layout is in tools/export_command.cpp and docs/python.md.

    forward = load_npz_policy("policy.npz")
    actions = forward(obs)          # obs (n, 2, obs_dim) -> (n, 2, act_dim)
"""
import json

import numpy as np


def load_npz_policy(path):
    p = np.load(path)
    spec = json.loads(bytes(p["spec.json"]).decode())

    def forward(obs):
        out = []
        for a in range(spec["agents"]):
            x = np.asarray(obs, np.float32)[:, a, :]
            for k, layer in enumerate(spec["layers"]):
                key = f"agent{a}.layer{k}."
                if layer["kind"] == "linear":
                    x = x @ p[key + "W"].T + p[key + "b"]
                elif layer["kind"] == "elu":
                    x = np.where(x > 0, x, np.expm1(np.minimum(x, 0)))
                else:  # layernorm over the features of each sample
                    mu = x.mean(axis=1, keepdims=True)
                    var = ((x - mu) ** 2).mean(axis=1, keepdims=True)
                    x = (x - mu) / np.sqrt(var + layer["eps"]) * p[key + "gamma"] + p[key + "beta"]
            out.append(x)
        return np.stack(out, axis=1)

    return forward
