# MACPAO (the seed paper, Sec. IV-B; docs/design.md §6.4): sequential per-agent
# clipped updates, agents in the order of their mean reward advantage, the clipped ratio of the
# agents already updated (paper mode, eqs. 5-6), a clipped cost surrogate, a Lagrange multiplier
# per agent. The reference's hyperparameters (MSH marl_cfg/macpao/config.yaml).
train:
  macpao_mode: paper   # docs/design.md §6.4: the paper's eqs. 5-6; "code" reproduces the reference's MAPPO-L variant
  rollout: 8
  ppo_epochs: 5
  gamma: 0.96
  gae_lambda: 0.95
  clip: 0.2
  entropy_coef: 0
  cost_limit: 25
  lambda_init: 0.78
  # Adam on J_c - d once per iteration at OmniSafe's rate (docs/design.md §6.6); the reference's
  # rule and rate: configs/presets/reference.yaml
  lambda_rule: adam
  lambda_lr: 0.035
network:
  actor_lr: 5.0e-4
  critic_lr: 5.0e-3
  max_grad_norm: 10
  huber_delta: 10
  value_clip: 0.2
