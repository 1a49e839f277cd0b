# MAPPO-Lagrangian (Gu et al. 2023; docs/design.md §6.3): HAPPO's sequential update
# with the hybrid advantage A_R - lambda A_C and a dual-ascent step on each agent's lambda.
# The reference's hyperparameters (MSH marl_cfg/mappo_lagr/config.yaml) except the multiplier's rule.
train:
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
