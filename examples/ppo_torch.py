#!/usr/bin/python3
"""Independent PPO in PyTorch on safehands' Close the Door, CleanRL style: one file, written to be
read. Each hand is an agent with its own actor and critic on its own observation; the episode
cost is logged, not optimised (use `safehands train` for the safe learners).

    /usr/bin/python3 examples/ppo_torch.py --num-envs 64 --iterations 200
"""
import argparse
import time

import numpy as np
import torch
from torch import nn

import safehands


def mlp(inputs, outputs, hidden=64, out_gain=1.0):
    layers = [nn.Linear(inputs, hidden), nn.Tanh(), nn.Linear(hidden, hidden), nn.Tanh(), nn.Linear(hidden, outputs)]
    for layer in layers:
        if isinstance(layer, nn.Linear):
            nn.init.orthogonal_(layer.weight, np.sqrt(2))
            nn.init.zeros_(layer.bias)
    nn.init.orthogonal_(layers[-1].weight, out_gain)
    return nn.Sequential(*layers)


class Agent(nn.Module):
    def __init__(self, obs_dim, act_dim):
        super().__init__()
        self.critic = mlp(obs_dim, 1)
        self.actor = mlp(obs_dim, act_dim, out_gain=0.01)
        self.log_std = nn.Parameter(torch.full((act_dim,), -0.5))

    def dist(self, obs):
        return torch.distributions.Normal(self.actor(obs), self.log_std.exp())


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--task", default="close_door")
    ap.add_argument("--num-envs", type=int, default=64)
    ap.add_argument("--rollout", type=int, default=32)
    ap.add_argument("--iterations", type=int, default=200)
    ap.add_argument("--epochs", type=int, default=4)
    ap.add_argument("--lr", type=float, default=3e-4)
    ap.add_argument("--gamma", type=float, default=0.99)
    ap.add_argument("--gae-lambda", type=float, default=0.95)
    ap.add_argument("--clip", type=float, default=0.2)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    torch.manual_seed(args.seed)

    env = safehands.make(args.task, num_envs=args.num_envs, seed=args.seed)
    n, (_, obs_dim), (_, act_dim) = env.num_envs, env.single_observation_space.shape, env.single_action_space.shape
    agents = [Agent(obs_dim, act_dim) for _ in range(2)]
    optimizers = [torch.optim.Adam(a.parameters(), lr=args.lr, eps=1e-5) for a in agents]

    T = args.rollout
    obs_buf = torch.zeros(T, n, 2, obs_dim)
    act_buf = torch.zeros(T, n, 2, act_dim)
    logp_buf, val_buf = torch.zeros(T, n, 2), torch.zeros(T, n, 2)
    rew_buf, done_buf = torch.zeros(T, n), torch.zeros(T, n)
    obs, _ = env.reset()
    ep_return, ep_cost, finished = np.zeros(n), np.zeros((n, 2)), []
    start = time.time()
    for iteration in range(1, args.iterations + 1):
        # rollout: both agents act on their own observation
        for t in range(T):
            o = torch.from_numpy(np.array(obs))  # a copy: the env rewrites its buffer next step
            with torch.no_grad():
                dists = [agents[a].dist(o[:, a]) for a in range(2)]
                acts = torch.stack([d.sample() for d in dists], dim=1)
                logp_buf[t] = torch.stack([dists[a].log_prob(acts[:, a]).sum(-1) for a in range(2)], dim=1)
                val_buf[t] = torch.stack([agents[a].critic(o[:, a]).squeeze(-1) for a in range(2)], dim=1)
            obs_buf[t], act_buf[t] = o, acts
            obs, reward, cost, terminated, truncated, _ = env.step(acts.numpy())
            done = terminated | truncated
            rew_buf[t], done_buf[t] = torch.from_numpy(np.array(reward)), torch.from_numpy(done.astype(np.float32))
            ep_return += reward
            ep_cost += cost
            for i in np.flatnonzero(done):
                finished.append((ep_return[i], *ep_cost[i]))
                ep_return[i], ep_cost[i] = 0, 0
        # GAE per agent on the shared reward (episode ends treated as terminal, as CleanRL)
        with torch.no_grad():
            o = torch.from_numpy(np.array(obs))
            next_value = torch.stack([agents[a].critic(o[:, a]).squeeze(-1) for a in range(2)], dim=1)
            adv, last = torch.zeros(T, n, 2), torch.zeros(n, 2)
            for t in reversed(range(T)):
                nv = next_value if t == T - 1 else val_buf[t + 1]
                nonterminal = (1 - done_buf[t]).unsqueeze(-1)
                delta = rew_buf[t].unsqueeze(-1) + args.gamma * nv * nonterminal - val_buf[t]
                last = delta + args.gamma * args.gae_lambda * nonterminal * last
                adv[t] = last
            returns = adv + val_buf
        # PPO epochs, each agent on its own samples
        for a in range(2):
            b_obs, b_act = obs_buf[:, :, a].reshape(T * n, obs_dim), act_buf[:, :, a].reshape(T * n, act_dim)
            b_logp, b_adv, b_ret = logp_buf[:, :, a].reshape(-1), adv[:, :, a].reshape(-1), returns[:, :, a].reshape(-1)
            b_adv = (b_adv - b_adv.mean()) / (b_adv.std() + 1e-8)
            for _ in range(args.epochs):
                d = agents[a].dist(b_obs)
                ratio = (d.log_prob(b_act).sum(-1) - b_logp).exp()
                policy_loss = -torch.min(ratio * b_adv, ratio.clamp(1 - args.clip, 1 + args.clip) * b_adv).mean()
                value_loss = 0.5 * (agents[a].critic(b_obs).squeeze(-1) - b_ret).pow(2).mean()
                optimizers[a].zero_grad()
                (policy_loss + 0.5 * value_loss).backward()
                nn.utils.clip_grad_norm_(agents[a].parameters(), 0.5)
                optimizers[a].step()
        recent = np.array(finished[-50:]) if finished else np.zeros((0, 3))
        summary = (f"return {recent[:, 0].mean():8.3f}  cost {recent[:, 1].mean():6.2f} {recent[:, 2].mean():6.2f}"
                   if len(recent) else "no finished episode yet")
        print(f"iteration {iteration}  env-steps {iteration * T * n}  {iteration * T * n / (time.time() - start):.0f}/s  "
              f"{summary}", flush=True)


if __name__ == "__main__":
    main()
